"""The routes to the input-output equations beside the linear graph's.

Reads a :class:`~symdyn.model.problem.Problem` and its linear graph or
:class:`~symdyn.derivation.analysis.Analysis`; writes each route's records,
every one checked against the graph route's: the energy method
(``energy``: each element's energy, the coordinates and constraints;
``lagrange``: Lagrange's equations and each output's ODE), impedances by
inspection (``impedance``: node equations, Cramer's rule) and equivalent
elements reduced first (``reduce``).
"""
