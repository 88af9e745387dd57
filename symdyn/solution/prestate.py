"""The state at t = 0-, from ``[initial]`` and the physics before t = 0.

Rules (the README's "Initial conditions" section says the same):

1. Before t = 0 a ``constant`` source has its amplitude; every other input
   is zero.
2. A value given in ``[initial]`` holds at 0-: the value of a state, of
   dependent storage (then a condition on the states), or a displacement.
3. Storage not fixed by ``[initial]`` takes its value in the steady state
   of the inputs before t = 0 (at rest when they are all zero).
4. Displacements are measured from the configuration at 0- (all zero then)
   unless ``[initial]`` gives one. Then they are measured from the
   unstretched configuration: every spring's force at 0- is ``K`` times its
   deflection, a transformer between mechanical ports relates its ports'
   displacements as it relates their velocities, and the nodes not fixed so
   take displacement zero (the nearest configuration to it) - so a node
   without mass or damper sits where the spring forces on it balance.
5. Values that cannot all hold are an error naming them.

Where rules 3 and 4 leave a choice (a free mass's velocity, two nodes
joined by a damper only), the state nearest to the steady state and the
displacements nearest to zero are taken (least squares), which does not
depend on the order of the elements in the file.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from ..errors import ProblemError
from ..model.domains import Role, is_ground

__all__ = ["PreState", "prestate", "column"]


@dataclass(frozen=True)
class PreState:
    """The state at 0- and where it came from.

    ``values`` maps every state variable and every displacement name
    (``x_M``, ``theta_J``) to its value at 0-; ``nodes`` the node
    displacements (displacement mode only); ``steady`` names the states
    set from the steady state of constant inputs, ``balanced`` the nodes
    placed by the balance of spring forces; ``measured_from`` is ``"0-"``
    or ``"unstretched"``.
    """

    values: dict
    nodes: dict
    inputs_before: dict
    measured_from: str
    steady: tuple = ()
    balanced: tuple = ()
    #: True when the ``[initial]`` values hold together only with the
    #: parameters' values (a two-port's modulus in symbols relating them):
    #: the state at 0- is then in numbers, and no response is given in the symbols
    values_only: bool = False

    def value(self, analysis, name):
        """The value at 0- of any branch variable (``F_k2``, ``v_b``...)."""
        if name in self.values:
            return self.values[name]
        return _variable(analysis, name, self._state_vector(analysis),
                         self._input_vector(analysis))

    def _state_vector(self, analysis):
        return column([self.values[x] for x in analysis.state_space.states])

    def _input_vector(self, analysis):
        return column([self.inputs_before[u] for u in analysis.state_space.inputs])


def column(items):
    """A column vector, (0, 1) when empty."""
    return sympy.Matrix(len(items), 1, list(items))


def _variable(analysis, name, x, u0):
    """C x + D u0 for a branch variable (inputs are constant before 0)."""
    ss = analysis.state_space
    states = list(ss.states)
    if name in states:
        return x[states.index(name)]
    oe = ss.output(name, analysis.equations.variable_form(analysis.graph, name))
    val = sympy.Integer(0)
    if states:
        val += (oe.C * x)[0]
    if ss.inputs:
        val += (oe.D * u0)[0]
    return val


def _displacement_branches(lg):
    """``{"x_M": branch}`` for every one-port with a displacement."""
    out = {}
    for b in lg.branches:
        d = b.domain.displacement
        if d and not b.element.is_two_port:
            out[f"{d}_{b.element.name}"] = b
    return out


def prestate(analysis):
    """The :class:`PreState` of an analysed problem.

    Raises
    ------
    ProblemError
        when the ``[initial]`` values cannot all hold, or when a constant
        input has no steady state and the storage it would fix is not given.
    """
    problem, lg, ss = analysis.problem, analysis.graph, analysis.state_space
    given = dict(problem.initial)
    states = list(ss.states)
    sources = {src.name: src for src in problem.sources}
    inputs_before = {u: sources[u].input.value_before() for u in ss.inputs}
    u0 = column([inputs_before[u] for u in ss.inputs])
    xs = [sympy.Dummy(f"x{i}") for i in range(len(states))]
    x = column(xs)
    disp = _displacement_branches(lg)
    measured = "unstretched" if any(k in disp for k in given) else "0-"
    nodes, held = _mechanical_nodes(lg)
    X = {n: sympy.Dummy(f"X_{n}") for n in nodes}
    unknowns = xs + [X[n] for n in nodes]
    index = {u: i for i, u in enumerate(unknowns)}
    laws = _geometry(analysis, x, u0, X)
    spring_states = {i for i, name in enumerate(states)
                     if _branch_of(lg, name).category == Role.T and
                     _branch_of(lg, name).domain.displacement}

    def drop(b):
        return X.get(b.tail, 0) - X.get(b.head, 0)

    # hard conditions, each tagged with the [initial] key it comes from
    hard = []
    for var, val in given.items():
        if var in disp:
            b = disp[var]
            hard.append((var, b.sign * drop(b) - val))
        else:
            hard.append((var, _variable(analysis, var, x, u0) - val))
    geometry = laws if measured == "unstretched" else []
    family = _solve_affine([e for _, e in hard] + geometry, unknowns)
    subs = problem.substitutions
    values_only = False
    if family is None and subs:
        # values that hold only with the parameters' values (Omega_J2 = -(n1/n2)
        # Omega_J1 given as 2 and -1 with n1 = 20, n2 = 40): the state at 0- in numbers
        params = set(problem.symbols.values())
        hard_v = [(var, e.xreplace(subs)) for var, e in hard]
        geometry_v = [e.xreplace(subs) for e in geometry]
        conditions = [e for _, e in hard_v] + geometry_v
        if not any(e.free_symbols & params for e in conditions):
            family = _solve_affine(conditions, unknowns)
            if family is not None:
                values_only = True
                hard, geometry = hard_v, geometry_v
                laws = [e.xreplace(subs) for e in laws]
    if family is None:
        _report_conflict(problem, hard, geometry, unknowns)
    zp, N = family
    moving = [i for i in range(len(unknowns)) if any(N[i, j] != 0 for j in range(N.cols))]

    # the targets: the steady state for the states (but for springs whose
    # force the displacements fix), zero for the displacements of the nodes
    # that hold a mass, a damper or a source, then zero for the others
    steady = _steady_state(ss, xs, u0, unknowns, laws, nodes, held, X)
    if values_only and steady is not None:
        steady = [sympy.expand(v.xreplace(subs)) for v in steady]
    first, second = {}, {}
    for i in range(len(xs)):
        if measured == "unstretched" and i in spring_states:
            continue
        if steady is None:
            if i in moving:
                names = [s for s, v in inputs_before.items() if v != 0]
                raise ProblemError(
                    f"the constant input{'s' if len(names) > 1 else ''} {', '.join(names)} "
                    "hold no steady state before t = 0, so the value of "
                    f"{states[i]} at 0- does not follow: give it in [initial]",
                    file=problem.file, key="initial",
                    hint=f"[initial] {states[i]} = ...")
            continue
        first[i] = steady[i]
    for n in nodes:
        (first if n in held else second)[index[X[n]]] = sympy.Integer(0)
    z = _nearest(zp, N, [first, second])

    values = {name: z[i] for i, name in enumerate(states)}
    node_values = {n: z[index[X[n]]] for n in nodes} if measured == "unstretched" else {}
    for var, b in disp.items():
        d = b.sign * (node_values.get(b.tail, 0) - node_values.get(b.head, 0))
        values[var] = sympy.expand(d)
    from_steady = tuple(states[i] for i in first if i < len(xs) and (
        i in moving or not any(var == states[i] for var, _ in hard))) \
        if any(v != 0 for v in inputs_before.values()) else ()
    balanced = ()
    if measured == "unstretched":
        fixed = {n for n in nodes if _touched(given, disp, n)}
        balanced = tuple(n for n in nodes if n not in fixed and n not in held and
                         node_values[n] != 0)
    return PreState(values, node_values, inputs_before, measured, from_steady, balanced,
                    values_only)


def _mechanical_nodes(lg):
    """The nodes with displacements, in graph order, and those of them that
    hold a mass, a damper or an across source (the others are held by
    springs, through sources and two-ports alone)."""
    nodes, held = [], set()
    for b in lg.branches:
        if not b.domain.displacement:
            continue
        for n in (b.tail, b.head):
            if is_ground(n):
                continue
            if n not in nodes:
                nodes.append(n)
            if b.category in (Role.A, Role.D, Role.ACROSS_SOURCE):
                held.add(n)
    return nodes, held


def _geometry(analysis, x, u0, X):
    """The laws that tie spring forces to node displacements measured from
    the unstretched configuration: ``F = K (X_a - X_b)`` for every spring,
    and ``x2 = n x1`` for every transformer between mechanical ports."""
    lg = analysis.graph

    def drop(b):
        return X.get(b.tail, 0) - X.get(b.head, 0)

    laws = []
    for b in lg.branches:
        if b.category == Role.T and b.domain.displacement:
            laws.append(_variable(analysis, b.through, x, u0) - b.element.value * drop(b))
    for el, p1, p2 in lg.two_ports():
        if el.law.relates_displacements and p1.domain.displacement and p2.domain.displacement:
            laws.append(drop(p2) - el.modulus * drop(p1))
    return laws


def _touched(given, disp, node):
    """True when an [initial] displacement names an element on ``node``."""
    return any(var in disp and node in (disp[var].tail, disp[var].head) for var in given)


def _branch_of(lg, variable):
    for b in lg.branches:
        if variable in (b.through, b.across):
            return b
    raise KeyError(variable)


def _solve_affine(eqs, unknowns):
    """``(z_p, N)`` with every solution ``z_p + N c``, or None if there is none."""
    if not unknowns:
        ok = all(sympy.cancel(e) == 0 for e in eqs)
        return (sympy.zeros(0, 1), sympy.zeros(0, 0)) if ok else None
    eqs = [e for e in (sympy.expand(e) for e in eqs) if e != 0]
    if not eqs:
        return sympy.zeros(len(unknowns), 1), sympy.eye(len(unknowns))
    A, b = sympy.linear_eq_to_matrix(eqs, unknowns)
    try:
        sol, params = A.gauss_jordan_solve(b)
    except ValueError:
        return None
    sol = sol.applyfunc(sympy.cancel)
    free = list(params)
    zp = sol.xreplace({p: 0 for p in free})
    N = sympy.Matrix([[sympy.diff(v, p) for p in free] for v in sol]) if free else \
        sympy.zeros(len(unknowns), 0)
    return zp, N


def _nearest(zp, N, targets):
    """The point of ``z_p + N c`` nearest to the targets, taken in turn: each
    a ``{coordinate: value}`` met by least squares within what the ones
    before left free."""
    for target in targets:
        if N.cols == 0:
            break
        rows = sorted(target)
        if not rows:
            continue
        W = N.extract(rows, list(range(N.cols)))
        if all(v == 0 for v in W):
            continue
        r = sympy.Matrix([target[i] - zp[i] for i in rows])
        G = (W.T * W).applyfunc(sympy.cancel)
        rhs = (W.T * r).applyfunc(sympy.cancel)
        c, params = G.gauss_jordan_solve(rhs)      # a Gram system: always solvable
        params = list(params)
        K = sympy.Matrix([[sympy.diff(v, p) for p in params] for v in c]) if params else \
            sympy.zeros(N.cols, 0)
        zp = (zp + N * c.xreplace({p: 0 for p in params})).applyfunc(sympy.cancel)
        N = (N * K).applyfunc(sympy.cancel)
    return [sympy.cancel(v) for v in zp]


def _steady_state(ss, xs, u0, unknowns, laws, nodes, held, X):
    """The states with every derivative zero under the inputs ``u0``, the
    spring forces consistent with one configuration of the nodes (so like
    springs in parallel share a load by their stiffness), nearest to rest
    where that leaves a choice; None if no steady state exists."""
    n = len(xs)
    if all(v == 0 for v in u0) or n == 0:
        return [sympy.Integer(0)] * n
    rates = list(ss.A * column(xs) + ss.B * u0)
    family = _solve_affine(rates + laws, unknowns)
    if family is None:
        family = _solve_affine(rates, unknowns)    # springs preloaded apart from the nodes
        if family is None:
            return None
    zp, N = family
    index = {u: i for i, u in enumerate(unknowns)}
    first = {i: sympy.Integer(0) for i in range(n)}
    first.update({index[X[m]]: sympy.Integer(0) for m in nodes if m in held})
    second = {index[X[m]]: sympy.Integer(0) for m in nodes}
    return _nearest(zp, N, [first, second])[:n]


def _report_conflict(problem, hard, laws, unknowns):
    """Name the [initial] values that cannot hold together."""
    culprits = []
    for k, (var, _) in enumerate(hard):
        rest = [e for j, (_, e) in enumerate(hard) if j != k] + laws
        if _solve_affine(rest, unknowns) is not None:
            culprits.append(var)
    names = culprits or [var for var, _ in hard]
    why = ""
    if laws:
        why = (" (with displacements given, every spring's force is K times its "
               "deflection and the forces balance at every node without mass)")
    raise ProblemError(
        f"the values at t = 0- in [initial] cannot all hold: {', '.join(names)}{why}",
        file=problem.file, key=f"initial.{names[0]}" if names else "initial")
