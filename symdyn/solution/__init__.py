"""Stage 3, the solution: responses for t > 0, verified.

Takes an :class:`~symdyn.derivation.analysis.Analysis`; returns a
:class:`~symdyn.solution.solve.Solution`: the state at 0-
(:mod:`.prestate`), the values at 0+ (:mod:`.initial`), each output's
response (:mod:`.response`), its key figures (:mod:`.keyfigures`), the
checks it passed (:mod:`.verify`), its working step by step for the sheet
(:mod:`.steps`, records in :mod:`.steprecords`) and, with
``method="dsolve"``, sympy's dsolve as a second route (:mod:`.dsolve_route`).
The frequency response (G(jω), Bode asymptotes, resonance, bandwidth)
goes beside the key figures. Nonlinear problems have a stage of their own,
``symdyn/nonlinear`` (laws, operating points, linearization, simulation),
whose linear model comes back here. Nothing here formats text.
"""
