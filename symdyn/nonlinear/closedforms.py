"""Closed forms where the textbooks have them, each as worked steps and each
checked against the simulation by the caller.

* a mass on a linear spring sliding against dry friction, no damper, no input:
  free vibration half cycle by half cycle (each half cycle is simple harmonic
  about ±F_k/k; the amplitude falls by 2F_k/k a half cycle, 4F_k/k a cycle;
  the mass stops at the first reversal where |k x| <= F_s);
* a mass and a damper against dry friction under a constant force: the seed's
  model of kinetic friction as a constant force opposing the motion,
  M v' + b v = F - F_k sign(v), with the time the velocity reaches 0, after
  which that model is wrong;
* one state x' = f(x) with no friction: separation of variables,
  t = ∫ dx / f(x), solved for x where sympy can (a tank through an orifice),
  with the time a square root's argument reaches 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import sympy

from ..model.elements import Passive, t as TIME
from ..solution.timebound import time_bound

__all__ = ["ClosedForm", "closed_form"]

SECONDS = 10


class _TooLong(BaseException):
    """sympy's separation took longer than :data:`SECONDS`."""


@dataclass
class ClosedForm:
    """``kind`` coulomb | kinetic | separable; ``responses`` {output: [(t0, t1,
    expression in t)]} piecewise; ``stop`` the time the model stops holding or the
    motion stops (or None) and ``what`` happens there; ``values`` the numbers and
    formulas of its steps (the sheet writes the sentences)."""

    kind: str
    responses: dict
    stop: float | None = None
    what: str = ""
    values: dict = field(default_factory=dict)
    #: {output: expression}: a model's formula over the whole span, where it is drawn
    #: beside the true response (the seed's constant-force friction past t*)
    model: dict = field(default_factory=dict)

    def at(self, output, times):
        """The closed form's output at ``times`` (None where it has none)."""
        pieces = self.responses.get(output)
        if not pieces:
            return None
        fns = [(a, b, sympy.lambdify(TIME, e, "math")) for a, b, e in pieces]
        out = []
        for tt in times:
            val = None
            for a, b, fn in fns:
                if a - 1e-12 <= tt <= b + 1e-12:
                    val = float(fn(tt))
                    break
            out.append(val)
        return out


def _kinds(problem):
    passives = [e for e in problem.elements if isinstance(e, Passive)]
    return passives, {e.kind for e in passives}


def closed_form(model):
    """The :class:`ClosedForm` of the model when it is one of the textbook cases, else None."""
    problem = model.problem
    passives, kinds = _kinds(problem)
    try:
        if len(model.frictions) == 1 and not problem.sources and kinds == {
                "mass", "spring", "dry_friction"} and len(passives) == 3 \
                and all(e.law is None for e in passives):
            return _coulomb(model, passives)
        if len(model.frictions) == 1 and "spring" not in kinds and kinds <= {
                "mass", "damper", "dry_friction"} and "damper" in kinds and len(passives) == 3 \
                and all(e.law is None for e in passives) and all(
                    s.input.shape in ("step", "constant") for s in problem.sources) \
                and len(problem.sources) <= 1:
            return _kinetic(model, passives)
        free = [x for x in model.states if x not in model.integrals]
        if not model.frictions and len(free) == 1 and not problem.sources:
            return _separable(model, free[0])
    except (ZeroDivisionError, ValueError, TypeError):
        return None
    return None


def _num(model, e):
    return float(model.substituted(e))


def _coulomb(model, passives):
    problem = model.problem
    M = next(e for e in passives if e.kind == "mass")
    K = next(e for e in passives if e.kind == "spring")
    fr = model.frictions[0]
    m, k = _num(model, M.value), _num(model, K.value)
    Fk, Fs = _num(model, fr.kinetic), _num(model, fr.static)
    x_name = f"x_{M.name}"
    # the spring's force is K (x_a - x_b) on its nodes [a, b]: K x_M with the mass at a
    side = 1 if K.nodes[0] == M.nodes[0] else -1
    # x below is the spring's deflection (its force K x); the mass's displacement x_M
    # starts at its own [initial] value (0 unless given) and moves with it
    xm0 = _num(model, problem.initial.get(x_name, 0))
    x0 = _num(model, side * problem.initial[K.through] / K.value) \
        if K.through in problem.initial else xm0
    off = xm0 - x0
    v0 = _num(model, problem.initial.get(M.across, 0))
    if abs(v0) > 0:
        return None                      # released with a velocity: the simulation alone
    wn = math.sqrt(k / m)
    d = Fk / k
    rows, pieces = [], {x_name: [], M.across: []}
    x, t0, n = x0, 0.0, 0
    half = math.pi / wn
    if abs(k * x) <= Fs:
        stop, rest = 0.0, x
    else:
        while abs(k * x) > Fs and n < 10000:
            # moving towards negative x from x > 0, friction pushes +F_k: centre +F_k/K
            c = d if x > 0 else -d
            x1 = 2 * c - x
            expr = c + (x - c) * sympy.cos(wn * (TIME - t0))
            pieces[x_name].append((t0, t0 + half, off + expr))
            pieces[M.across].append((t0, t0 + half, sympy.diff(expr, TIME)))
            rows.append((n + 1, t0, t0 + half, x, c, x1))
            if (x1 - c) * (x - c) > 0 or abs(x1) >= abs(x):
                break
            x, t0, n = x1, t0 + half, n + 1
        stop, rest = t0, x
    pieces[x_name].append((stop, math.inf, sympy.Float(off + rest)))
    pieces[M.across].append((stop, math.inf, sympy.Integer(0)))
    return ClosedForm("coulomb", pieces, stop, "the mass stops",
                      {"decrement_per_cycle": 4 * d, "stop_time": stop, "rest_position": rest,
                       "half_cycles": rows, "wn": wn, "centre": d, "half_period": half,
                       "stick_band": Fs / k, "K": k, "F_s": Fs, "x0": x0,
                       "rest_displacement": off + rest})


def _kinetic(model, passives):
    problem = model.problem
    M = next(e for e in passives if e.kind == "mass")
    b = next(e for e in passives if e.kind == "damper")
    fr = model.frictions[0]
    m, c = _num(model, M.value), _num(model, b.value)
    Fk, Fs = _num(model, fr.kinetic), _num(model, fr.static)
    F = 0.0
    if problem.sources:
        src = problem.sources[0]
        sign = 1.0 if src.nodes[1] == M.nodes[0] else -1.0
        F = sign * _num(model, src.input.amplitude)
    v0 = _num(model, problem.initial.get(M.across, 0))
    tau = m / c
    if v0 == 0 and abs(F) <= Fs:
        return ClosedForm("kinetic", {M.across: [(0.0, math.inf, sympy.Integer(0))]},
                          0.0, "the mass never moves", {"moves": False, "F": F, "F_s": Fs})
    s = math.copysign(1.0, v0 if v0 != 0 else F)
    vss = (F - s * Fk) / c
    v = vss + (v0 - vss) * sympy.exp(-TIME / tau)
    common = {"moves": True, "sign": int(s), "tau": tau, "v_final_model": vss, "v0": v0,
              "F": F, "F_k": Fk, "F_s": Fs, "v": v}
    pieces = {M.across: []}
    if vss * s < 0:                        # it slows through 0: the model's limit
        tstar = tau * math.log((v0 - vss) / (0 - vss))
        pieces[M.across].append((0.0, tstar, v))
        stuck = abs(F) <= Fs
        if stuck:
            pieces[M.across].append((tstar, math.inf, sympy.Integer(0)))
        return ClosedForm("kinetic", pieces, tstar,
                          "the velocity reaches 0" + (" and the mass sticks" if stuck else ""),
                          dict(common, t_star=tstar, stuck=stuck), model={M.across: v})
    pieces[M.across].append((0.0, math.inf, v))
    return ClosedForm("kinetic", pieces, None, "", dict(common, t_star=None))


def _separable(model, x):
    f = model.substituted(model.f[x])
    x0 = sympy.nsimplify(model.substituted(model.before[x]))
    if f.xreplace({x: x0}) == 0:
        return None
    X = sympy.Symbol(x.name, positive=True) if x0 > 0 else sympy.Symbol(x.name, real=True)
    f = sympy.nsimplify(f)
    fX = f.xreplace({x: X})
    try:
        with time_bound(SECONDS, _TooLong):
            integral = sympy.integrate(1 / fX, (X, x0, X))
            sols = sympy.solve(sympy.Eq(integral, TIME), X)
    except (_TooLong, Exception):
        return None
    sols = [sympy.simplify(s) for s in sols if s.is_real is not False]
    good = [s for s in sols if abs(float(s.xreplace({TIME: 0}) - x0)) < 1e-9 * max(1, abs(float(x0)))]
    if not good:
        return None
    sol = good[0]
    stop, what = None, ""
    args = [a.base for a in sympy.preorder_traversal(fX) if isinstance(a, sympy.Pow)
            and a.exp.is_Rational and not a.exp.is_integer and a.base.has(X)]
    for arg in args:
        try:
            roots = sympy.solve(sympy.Eq(arg.xreplace({X: sol}), 0), TIME)
        except Exception:
            continue
        roots = [float(r) for r in roots if r.is_real and float(r) > 0]
        if roots:
            stop = min(roots)
            what = arg
    pieces = {x.name: [(0.0, stop if stop is not None else math.inf, sol)]}
    for out, expr in model.outputs.items():
        if out != x.name:
            e = model.substituted(expr).xreplace({x: sol})
            if not e.free_symbols - {TIME}:
                pieces[out] = [(0.0, stop if stop is not None else math.inf, e)]
    return ClosedForm("separable", pieces, stop, "",
                      {"state": x.name, "f": fX, "x0": x0, "integral": integral, "solution": sol,
                       "variable": X, "stop": stop, "argument": what or None})

