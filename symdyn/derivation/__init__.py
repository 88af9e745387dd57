"""Stage 2, the derivation: from the model to the equations of motion.

Takes a :class:`~symdyn.model.problem.Problem`; returns an
:class:`~symdyn.derivation.analysis.Analysis`: the linear graph and its
normal tree (:mod:`.graph`), the elemental, continuity and compatibility
equations (:mod:`.equations`), the operator system and one input-output
ODE per output (:mod:`.ode`), the state equations (:mod:`.statespace`) and
the equivalent elements a sheet mentions (:mod:`.equivalents`).
The elimination's routes (:mod:`.routes`) are the graph route's; the
energy (Lagrange) route and impedances by inspection go beside them here, as
modules of their own, each ending in the same I/O ODE.
"""
