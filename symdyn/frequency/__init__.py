"""Stage 4, the frequency response: Bode factors, asymptotes, peaks, bandwidth.

Takes the transfer functions a :class:`~symdyn.solution.solve.Solution`
holds (or any G(s) given as the coefficients of its two sides) and returns
plain records (:mod:`.records`): G(jw), |G(jw)| and its phase as formulas,
the factors of G with their corners and slope changes (:mod:`.factors`), the
straight-line magnitude and phase (:mod:`.asymptotes`), the peaks and the
-3 dB bandwidth solved exactly (:mod:`.peaks`), the sinusoidal steady state
(:mod:`.steady`) and the model handed to python-control or scipy.signal
(:mod:`.interop`). Nothing here formats text.
"""
