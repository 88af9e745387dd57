"""Stage 4b, nonlinear problems: laws, operating points, linearization, simulation.

Reads a :class:`~symdyn.model.problem.Problem` with a nonlinear ``law`` or dry
friction on an element; writes a :class:`~symdyn.nonlinear.solve.NonlinearSolution`:
the nonlinear state equations x' = f(x, u) from the linear graph and its normal
tree (:mod:`.equations`), every equilibrium with its stability
(:mod:`.operating`), the Jacobians about the operating point and the linear
incremental problem they make, solved by the linear stages
(:mod:`.linearize`), and the simulation of the nonlinear equations with
scipy's ``solve_ivp``, exact at every stick and slip of dry friction
(:mod:`.simulate`). It sits above the solution stage, whose linear pipeline
it calls for the linearized model.
"""
