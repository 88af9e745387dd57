"""Stage 3, the solution: responses for t > 0, verified.

Takes an :class:`~symdyn.derivation.analysis.Analysis`; returns a
:class:`~symdyn.solution.solve.Solution`: the state at 0-
(:mod:`.prestate`), the values at 0+ (:mod:`.initial`), each output's
response (:mod:`.response`), its key figures (:mod:`.keyfigures`) and the
checks it passed (:mod:`.verify`). Nothing here formats text.
"""
