"""The simulation of the nonlinear state equations (scipy's ``solve_ivp``).

LSODA (it switches to a stiff method by itself where the equations are stiff)
with stated tolerances, the parameters' values put in, the inputs as
functions of t. Every switch is an event the integrator stops at, exactly:

* dry friction sliding: its velocity drop reaching 0. There the force that
  would hold it at rest is worked out; within ±F_s the body sticks (its
  velocity held at 0, the friction force what holds it), else it slides on,
  in the direction the other forces push it;
* dry friction sticking: the holding force leaving ±F_s (it breaks free);
* a square root or logarithm's argument reaching 0 (a tank that empties):
  the simulation stops there and says why;
* a state past ``BLOW_UP`` (finite escape time): it stops and says which.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import sympy

from .equations import as_expr

from ..model.elements import t as TIME

__all__ = ["Simulation", "simulate", "RTOL", "ATOL", "METHOD"]

METHOD = "LSODA"
RTOL = 1e-9
ATOL = 1e-12
BLOW_UP = 1e12
#: the wall-clock seconds a simulation may take (a stiff or chattering model stops there)
SECONDS = 60
MAX_EVENTS = 2000
SAMPLES = 401


class _TooLong(Exception):
    """The simulation ran past :data:`SECONDS`."""


@dataclass
class Simulation:
    """The simulated response: ``t`` samples, ``y`` {output: samples},
    ``states`` {state: samples}, ``events`` [(t, what)], ``stopped`` a sentence
    when the run ended before ``t_end`` (and why), and the method and tolerances."""

    t: list
    y: dict
    states: dict
    events: list = field(default_factory=list)
    stopped: str | None = None
    t_end: float = 0.0
    method: str = METHOD
    rtol: float = RTOL
    atol: float = ATOL


def _numeric(model, expr):
    return model.substituted(expr)


def _singular_arguments(exprs):
    """The arguments of sqrt and log in ``exprs`` (each must stay positive)."""
    out = []
    for e in exprs:
        for node in sympy.preorder_traversal(e):
            if isinstance(node, sympy.Pow) and node.exp.is_Rational and not node.exp.is_integer \
                    and node.base.free_symbols:
                out.append(node.base)
            elif isinstance(node, sympy.log) and node.args[0].free_symbols:
                out.append(node.args[0])
    return list(dict.fromkeys(out))


def simulate(model, t_end, x0=None, inputs=None, samples=SAMPLES):
    """Integrate the model from its state at 0- over [0, t_end].

    ``x0`` {state symbol: value} (default: the state at 0-, ``model.before``);
    ``inputs`` {input symbol: expression in t} (default: the sources' inputs,
    plus their operating values when ``[operating_point]`` gives them)."""
    import numpy as np
    from scipy.integrate import solve_ivp

    problem = model.problem
    t = TIME
    xs = model.states
    if inputs is None:
        inputs = {s: _numeric(model, problem.operating_point.get(name, 0)
                              + problem.element(name).input.smooth_part())
                  for name, s in model.inputs.items()}
    if x0 is None:
        x0 = {x: float(_numeric(model, model.before[x])) for x in xs}
    phis = [fr.phi for fr in model.frictions]
    args = [t, *xs, *phis]
    f_exprs = [_numeric(model, model.f[x]).xreplace(inputs) for x in xs]
    # a square root or logarithm clipped at 0: a trial step past the boundary stays
    # finite, and the event below stops the run there
    clipped = [{"sqrt": lambda z: np.sqrt(np.maximum(z, 0.0)),
                "log": lambda z: np.log(np.maximum(z, 1e-300))}, "numpy"]
    f_fn = sympy.lambdify(args, f_exprs, clipped)
    outs = list(problem.outputs)
    y_fn = sympy.lambdify(args, [_numeric(model, model.outputs[o]).xreplace(inputs)
                                 for o in outs], "numpy")
    singular = _singular_arguments(f_exprs)
    sing_fns = [sympy.lambdify(args, s, "numpy") for s in singular]
    # friction: its drop (a linear form in the states) and the holding forces
    drops = [np.array([float(_numeric(model, fr.drop.get(x, 0))) for x in xs])
             for fr in model.frictions]
    kinetic = [float(_numeric(model, fr.kinetic)) for fr in model.frictions]
    static = [float(_numeric(model, fr.static)) for fr in model.frictions]

    def rates(tt, x, phi):
        return np.array(f_fn(tt, *x, *phi), dtype=float).reshape(-1)

    def holding(tt, x, mode, stuck):
        """The friction forces (phi) for the modes: sliding ones at ±F_k, stuck
        ones solved so that their drops' rates vanish (linear in phi)."""
        phi = np.array([kinetic[i] * mode[i] if i not in stuck else 0.0
                        for i in range(len(phis))])
        if not stuck:
            return phi
        idx = sorted(stuck)
        base = np.array([drops[i] @ rates(tt, x, phi) for i in idx])
        M = np.zeros((len(idx), len(idx)))
        for c, j in enumerate(idx):
            e = phi.copy()
            e[j] += 1.0
            M[:, c] = [drops[i] @ rates(tt, x, e) for i in idx] - base
        sol = np.linalg.solve(M, -base)
        phi[idx] = sol
        return phi

    mode = []
    stuck = set()
    x = np.array([x0[s] for s in xs], dtype=float)
    events, stopped = [], None

    def settle(tt, x):
        """At v = 0: stick where the holding force is within F_s, else slide."""
        nonlocal mode
        for i in range(len(phis)):
            if abs(drops[i] @ x) > 1e-12 * (1 + np.abs(x).max()):
                mode[i] = 1.0 if drops[i] @ x > 0 else -1.0
                stuck.discard(i)
                continue
            trial = set(stuck) | {i}
            need = holding(tt, x, mode, trial)
            if abs(need[i]) <= static[i] * (1 + 1e-12):
                stuck.add(i)
            else:
                stuck.discard(i)
                # slide the way the other forces push: rate of the drop with phi = s F_k
                for s in (1.0, -1.0):
                    mode[i] = s
                    if s * (drops[i] @ rates(tt, x, holding(tt, x, mode, stuck))) > 0:
                        break

    mode = [0.0] * len(phis)
    if phis:
        settle(0.0, x)
        events += [(0.0, f"{model.frictions[i].name} {'sticks' if i in stuck else 'slides'}")
                   for i in range(len(phis))]
    ts, ys, xsamp = [], [], []
    grid = np.linspace(0.0, float(t_end), samples)
    # a bound on the step: with the states at rest (stuck, x' = 0 exactly) LSODA's steps
    # grow without limit and an event driven by the input alone would be stepped over
    periods = [2 * math.pi / float(_numeric(model, problem.element(n).input.frequency))
               for n in model.inputs if problem.element(n).input.frequency is not None]
    max_step = min([float(t_end) / max(samples - 1, 1)] + [T / 50 for T in periods if T > 0])
    t0 = 0.0
    scale = max(1.0, float(np.abs(x).max()))
    import time
    deadline = time.monotonic() + SECONDS
    while t0 < t_end and len(events) < MAX_EVENTS:
        active_mode, active_stuck = list(mode), set(stuck)

        def rhs(tt, z):
            if time.monotonic() > deadline:
                raise _TooLong(tt)
            phi = holding(tt, z, active_mode, active_stuck)
            r = rates(tt, z, phi)
            for i in active_stuck:        # held at rest: no drift off v = 0
                d = drops[i]
                r = r - d * (d @ r) / (d @ d)
            return r

        evs = []
        for i in range(len(phis)):
            if i in active_stuck:
                def ev(tt, z, i=i):
                    return static[i] - abs(holding(tt, z, active_mode, active_stuck)[i])
            else:
                def ev(tt, z, i=i):
                    return drops[i] @ z
            ev.terminal = True
            # sliding at mode s, the drop falls through 0 the other way (-s); stuck, the
            # margin F_s - |phi| falls through 0
            ev.direction = -1 if i in active_stuck else -active_mode[i]
            evs.append(ev)
        for g in sing_fns:
            level = 1e-12 * max(1.0, abs(float(g(t0, *x, *holding(t0, x, active_mode,
                                                                    active_stuck)))))

            def ev(tt, z, g=g, level=level):
                phi = holding(tt, z, active_mode, active_stuck)
                return float(g(tt, *z, *phi)) - level
            ev.terminal = True
            ev.direction = -1
            evs.append(ev)

        def blow(tt, z):
            return BLOW_UP * scale - float(np.abs(z).max())
        blow.terminal = True
        evs.append(blow)
        t_eval = grid[(grid > t0) & (grid <= t_end)]
        first = len(ts) == 0
        try:
            sol = solve_ivp(rhs, (t0, float(t_end)), x, method=METHOD, rtol=RTOL, atol=ATOL,
                            events=evs, max_step=max_step,
                            t_eval=np.concatenate([[t0], t_eval]) if first else t_eval,
                            dense_output=False)
        except _TooLong as exc:
            stopped = (f"the simulation took longer than {SECONDS} s (a stiff or chattering "
                       f"model) and stops at t = {float(exc.args[0]):.6g}")
            events.append((float(exc.args[0]), "stop: time limit"))
            break
        for k, tt in enumerate(sol.t):
            z = sol.y[:, k]
            phi = holding(tt, z, active_mode, active_stuck)
            ts.append(float(tt))
            xsamp.append(z.copy())
            ys.append(np.array(y_fn(tt, *z, *phi), dtype=float).reshape(-1))
        if sol.status == -1:
            stopped = f"the integrator failed at t = {sol.t[-1]:.6g}: {sol.message}"
            break
        if sol.status == 0:
            break
        hit = next(j for j, te in enumerate(sol.t_events) if len(te))
        te, ze = float(sol.t_events[hit][0]), sol.y_events[hit][0].copy()
        ts.append(te)
        xsamp.append(ze.copy())
        ys.append(np.array(y_fn(te, *ze, *holding(te, ze, active_mode, active_stuck)),
                           dtype=float).reshape(-1))
        if hit < len(phis):
            i = hit
            if i in active_stuck:
                stuck.discard(i)
                need = holding(te, ze, mode, active_stuck)[i]
                # sliding, friction goes on resisting the same way, at F_k: f = F_k sign(v)
                mode[i] = math.copysign(1.0, need)
                events.append((te, f"{model.frictions[i].name} breaks free"))
            else:
                ze = ze - drops[i] * (drops[i] @ ze) / (drops[i] @ drops[i])
                settle(te, ze)
                what = "sticks" if i in stuck else "reverses"
                events.append((te, f"{model.frictions[i].name} {what}"))
        elif hit < len(phis) + len(sing_fns):
            arg = singular[hit - len(phis)]
            stopped = (f"at t = {te:.6g} the argument ${sympy.latex(arg)}$ of a square root or logarithm "
                       "reaches 0 (a tank that empties, a flow that stops): the model holds no "
                       "further and the simulation stops there")
            events.append((te, "stop: " + str(arg) + " = 0"))
            break
        else:
            worst = int(np.argmax(np.abs(ze)))
            stopped = (f"${sympy.latex(xs[worst])}$ passes {BLOW_UP * scale:.3g} at t = {te:.6g}: the "
                       "response escapes in finite time, and the simulation stops there")
            events.append((te, f"stop: {xs[worst]} escapes"))
            break
        x, t0 = ze, te
    else:
        if len(events) >= MAX_EVENTS:
            stopped = f"more than {MAX_EVENTS} switches of friction by t = {t0:.6g}: stopped"
    order = np.argsort(np.array(ts), kind="stable")
    tt = [ts[k] for k in order]
    y = {o: [float(ys[k][j]) for k in order] for j, o in enumerate(outs)}
    st = {s.name: [float(xsamp[k][j]) for k in order] for j, s in enumerate(xs)}
    return Simulation(tt, y, st, events, stopped, float(t_end))
