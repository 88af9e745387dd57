"""symdyn's JSON result of a drawn System against the independent Laplace model
(tests/fuzz/laplace_model.py): the problem file is written from the README's format,
solved through the documented API (`symdyn.load_problem`, `symdyn.solve`,
`symdyn.to_json`), and per output compared:

* the response at 31 times and at 40 of the sketch's samples (to 1e-6 of its scale),
  and `response_symbolic` with the values put in;
* the values at 0- (from the balances at 0- with the state given) and at 0+ with the
  derivatives listed (the initial value theorem);
* each source's transfer function, from the ODE and from `transfer_functions[]`,
  exactly; every pole of the reduced one among its `poles`, and each of those a
  natural frequency of the network;
* the final value of a response to steps (and constants) that settles.

Every failure message carries the problem file's text.
"""

from __future__ import annotations

import json
import math

import numpy as np
import sympy
from scipy.linalg import expm

import symdyn

from laplace_model import s

T = sympy.Symbol("t")


def strictly_proper(Y):
    num, den = sympy.fraction(sympy.cancel(sympy.together(Y)))
    return sympy.Poly(num, s).rem(sympy.Poly(den, s)).as_expr() / den


def time_response(Y, times):
    """y(t), t > 0, of Y(s) (rational coefficients): the matrix exponential of the
    controllable companion realisation of its strictly proper part."""
    num, den = sympy.fraction(sympy.cancel(strictly_proper(Y)))
    num_p, den_p = sympy.Poly(num, s), sympy.Poly(den, s)
    if num_p.is_zero:
        return np.zeros(len(times))
    lead = den_p.LC()
    dc = [c / lead for c in reversed(den_p.all_coeffs())]
    nc = [c / lead for c in reversed(num_p.all_coeffs())]
    n = den_p.degree()
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1, :] = [-float(c) for c in dc[:-1]]
    B = np.zeros(n)
    B[-1] = 1.0
    C = np.zeros(n)
    C[: len(nc)] = [float(c) for c in nc]
    return np.array([C @ (expm(A * t) @ B) for t in np.asarray(times, float)])  # (a batched expm is slower)


def values_at_0plus(Y, count):
    """y(0+), y'(0+), ... by the initial value theorem on the strictly proper part
    F = N/D: y(0+) = lim s F (N's leading coefficient over D's when deg N = deg D - 1,
    else 0), then the same on s F - y(0+)."""
    num, den = sympy.fraction(sympy.cancel(strictly_proper(Y)))
    N, D = sympy.Poly(num, s), sympy.Poly(den, s)
    out = []
    for _ in range(count):
        v = N.LC() / D.LC() if not N.is_zero and N.degree() == D.degree() - 1 else sympy.Integer(0)
        out.append(v)
        N = N * sympy.Poly(s, s) - D * v
    return out


def run_symdyn(text, tmp_path, tag="p", **kw):
    path = tmp_path / f"{tag}.toml"
    path.write_text(text)
    sol = symdyn.solve(symdyn.load_problem(str(path)), **kw)
    return json.loads(json.dumps(symdyn.to_json(sol)))


def symdyn_curve(out, times):
    expr = sympy.sympify(out["response"], locals={"t": T})
    assert expr.free_symbols <= {T}, f"response has symbols {expr.free_symbols}"
    f = sympy.lambdify(T, expr, modules=["numpy"])
    return np.array([complex(f(t)).real for t in times], dtype=float)


def compare(tag, text, name, mine, theirs, times):
    scale = max(1.0, float(np.max(np.abs(mine))))
    err = float(np.max(np.abs(mine - theirs)))
    if not err <= 1e-6 * scale:
        k = int(np.nanargmax(np.abs(mine - theirs)))
        raise AssertionError(
            f"{tag}: {name} differs by {err:.3g} (scale {scale:.3g}); at t = {times[k]:.4g} "
            f"symdyn {theirs[k]:.10g}, independent {mine[k]:.10g}\n--- problem file ---\n{text}")


def sample_span(det_poly, srcs):
    poly = sympy.Poly(det_poly, s).sqf_part()
    roots = [complex(r) for r in np.roots([float(c) for c in poly.all_coeffs()])] if poly.degree() > 0 else []
    rates = [abs(r.real) for r in roots if abs(r.real) > 1e-9]
    span = 5.0 / min(rates) if rates else 10.0
    span = min(max(span, 2.0), 30.0)
    for e in srcs:
        if e.shape in ("sin", "cos"):
            span = min(span, 12 * math.pi / float(e.w))
    return span


def roots_of(poly):
    """The distinct roots of a polynomial in s (to 30 digits)."""
    p = sympy.Poly(poly, s)
    if p.degree() <= 0:
        return []
    return [complex(r) for r in p.sqf_part().nroots(n=30, maxsteps=500)]


def _near(x, pool, tol=1e-6):
    return any(abs(x - r) <= tol * max(1.0, abs(r)) for r in pool)


def check_against_model(sysm, tag, tmp_path, result=None):
    """Compare symdyn's JSON result of ``sysm`` (solved here unless given) with the
    model; returns the result."""
    text = sysm.toml()
    if result is None:
        result = run_symdyn(text, tmp_path)
    model, det = sysm.laplace()
    num, den = sympy.fraction(sympy.cancel(det))
    natural = roots_of(num)
    times = np.linspace(0.0, sample_span(num * den, sysm.sources()), 31)
    names = {e.name for e in sysm.sources()}
    unknown = sysm.matrix()[1]
    values = getattr(sysm, "parameter_values", {})
    syms = {k: sympy.Symbol(k) for k in values}
    minus_want = sysm.values_at_0minus(getattr(sysm, "state_at_0minus", None) or sysm.init)

    def number(c):
        return sympy.Rational(sympy.sympify(c, locals=syms).subs({syms[k]: v for k, v in values.items()}))

    def fail(msg):
        raise AssertionError(f"{tag}: {msg}\n--- problem file ---\n{text}")

    assert [o["variable"] for o in result["outputs"]] == sysm.outputs, (result["outputs"], text)
    for out in result["outputs"]:
        name = out["variable"]
        parts, H, free = model[name]
        Y = sympy.cancel(sum(parts))
        mine = time_response(Y, times)
        compare(tag, text, name, mine, symdyn_curve(out, times), times)
        if values and out.get("response_symbolic"):
            expr = sympy.sympify(out["response_symbolic"], locals=syms | {"t": T})
            f = sympy.lambdify(T, expr.subs({syms[k]: v for k, v in values.items()}), modules=["numpy"])
            compare(tag + " response_symbolic", text, name, mine,
                    np.array([complex(f(x)).real for x in times]), times)
        st, sy = np.asarray(out["sketch"]["t"], float), np.asarray(out["sketch"]["y"], float)
        pick = np.unique(np.linspace(0, len(st) - 1, min(40, len(st))).astype(int))
        compare(tag + " sketch", text, name, time_response(Y, st[pick]), sy[pick], st[pick])
        # 0- and 0+ values (and the derivatives at 0+ symdyn lists)
        plus = out["initial_values"]["0+"]
        for k, (g, w) in enumerate(zip(plus, values_at_0plus(Y, len(plus)))):
            g = complex(sympy.N(sympy.sympify(g))).real
            if not abs(g - float(w)) < 1e-8 * max(1, abs(float(w))):
                fail(f"d^{k}{name}/dt^{k}(0+) symdyn {g}, independent {w}")
        minus = out["initial_values"]["0-"]
        if minus:
            w = minus_want[name]
            g = float(sympy.N(sympy.sympify(minus[0])))
            if w is not None and not abs(g - float(w)) < 1e-8 * max(1, abs(float(w))):
                fail(f"{name}(0-) symdyn {g}, independent {w}")
        # each source's transfer function, from the ODE and from transfer_functions[]
        lhs = sum(number(c) * s**k for k, c in enumerate(out["ode"]["lhs"]))
        if not set(out["ode"]["rhs"]) <= names:
            fail(f"{name}: rhs keys {list(out['ode']['rhs'])}")
        tfs = {tf["input"]: tf for tf in out["transfer_functions"]}
        for src, h in H.items():
            rhs = sum(number(c) * s**k for k, c in enumerate(out["ode"]["rhs"].get(src, [])))
            got = sympy.cancel(rhs / lhs)
            if sympy.cancel(got - h) != 0:
                fail(f"{name}: transfer function from {src}: symdyn's ODE {got}, independent {sympy.cancel(h)}")
            if src not in tfs:
                if h != 0:
                    fail(f"{name}: no transfer function from {src} (independent {h})")
                continue
            tf = tfs[src]
            g = sympy.cancel(sum(number(c) * s**k for k, c in enumerate(tf["numerator"]))
                             / sum(number(c) * s**k for k, c in enumerate(tf["denominator"])))
            if sympy.cancel(g - h) != 0:
                fail(f"{name}: transfer_functions from {src}: symdyn {g}, independent {sympy.cancel(h)}")
            if h != 0 and tf.get("poles") is not None:
                poles = [complex(sympy.N(sympy.sympify(p))) for p in tf["poles"]]
                allowed = natural + ([0j] if sysm.variable(name, unknown)[1] else [])
                for r in roots_of(sympy.fraction(sympy.cancel(h))[1]):
                    if not _near(r, poles):
                        fail(f"{name}: pole {r} from {src} missing from symdyn's {poles}")
                for p in poles:
                    if not _near(p, allowed):
                        fail(f"{name}: symdyn's pole {p} from {src} is no natural frequency {allowed}")
        # the final value of a response to steps that settles
        fv = (out.get("key_figures") or {}).get("final_value")
        sY = sympy.cancel(s * Y)
        if all(e.shape in ("step", "constant") for e in sysm.sources()) and \
                all(r.real < -1e-9 for r in roots_of(sympy.fraction(sY)[1])):
            want = float(sY.subs(s, 0))
            if fv is None or not abs(float(fv) - want) < 1e-7 * max(1, abs(want)):
                fail(f"{name}: final value symdyn {fv}, independent {want}")
    return result
