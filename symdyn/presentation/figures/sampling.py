"""Sampling a response for its sketch: adaptive halving of a polyline's
intervals against a tolerance (:func:`adaptive`), the oscillating terms of
an exponential polynomial with their amplitudes (:func:`oscillations`,
:func:`amplitude`, :func:`term`), a fast evaluator of a closed form
(:func:`evaluator`) and the starting grid (:func:`grid`). Reads sympy
expressions and the engine's numeric responses; writes numpy arrays.
"""

from __future__ import annotations

import math

import sympy

from ...lazyimport import lazy
from ...model.elements import t
from ...solution.response import NumericResponse, numeric_exp_terms, sample

__all__ = ["CAP", "PER_PERIOD", "TOLERANCE", "adaptive", "amplitude", "clean", "evaluator",
           "grid", "oscillations", "term"]

np = lazy("numpy")

TOLERANCE = 0.005    #: largest departure of the polyline from the response, of the plotted range
PER_PERIOD = 20      #: least number of points per period of a visible oscillation
CAP = 4000           #: most points of a polyline


def adaptive(f, a, b, grid, tol, cap=CAP):
    """``(ts, values, met)``: samples of ``f`` (vectorised, one or more rows)
    on [a, b], from the times ``grid``, each interval halved while the
    values at its quarter points and midpoint depart from the chord by more
    than ``tol``; ``met`` is False when the cap stopped the halving (the
    worst intervals halved first)."""
    ts = np.unique(np.clip(np.asarray(grid, dtype=float), a, b))
    vs = np.atleast_2d(f(ts))
    rows = vs.shape[0]
    all_t, all_v = [ts], [vs]
    lo, hi, vlo, vhi = ts[:-1], ts[1:], vs[:, :-1], vs[:, 1:]
    frac = np.array([0.25, 0.5, 0.75])
    count, met = len(ts), True
    with np.errstate(all="ignore"):
        while len(lo):
            q = lo[:, None] + (hi - lo)[:, None] * frac
            fq = np.atleast_2d(f(q.ravel())).reshape(rows, len(lo), 3)
            chord = vlo[:, :, None] + (vhi - vlo)[:, :, None] * frac
            err = np.abs(fq - chord).max(axis=(0, 2))
            err[~np.isfinite(err)] = np.inf
            bad = (err > tol) & ((hi - lo) > 1e-9 * (b - a))
            n = int(bad.sum())
            if not n:
                break
            if count + n > cap:
                met = False
                room = cap - count
                if room <= 0:
                    break
                keep = np.argsort(-np.where(bad, err, -1.0), kind="stable")[:room]
                bad = np.zeros_like(bad)
                bad[keep] = True
                n = room
            mid, fm = q[bad, 1], fq[:, bad, 1]
            all_t.append(mid)
            all_v.append(fm)
            count += n
            lo, hi = np.concatenate([lo[bad], mid]), np.concatenate([mid, hi[bad]])
            vlo = np.concatenate([vlo[:, bad], fm], axis=1)
            vhi = np.concatenate([fm, vhi[:, bad]], axis=1)
            if not met:
                break
    t_out = np.concatenate(all_t)
    v_out = np.concatenate(all_v, axis=1)
    order = np.argsort(t_out, kind="stable")
    return t_out[order], v_out[:, order], met


def oscillations(y):
    """``[(sigma, w, Q)]``: the oscillating terms of an exponential
    polynomial, each ``Re(Q(t) e^{(sigma + i w) t})`` with Q a list of
    complex coefficients of powers of t (conjugate rates merged); None when
    y is not one."""
    if isinstance(y, NumericResponse):
        return None
    try:
        terms = numeric_exp_terms(y)
    except Exception:          # noqa: BLE001 - any other form: no envelope, only samples
        return None
    groups = {}
    for a, poly in terms.items():
        a = complex(a)
        if abs(a.imag) <= 1e-12 * max(1.0, abs(a)):
            continue
        key = (a.real, abs(a.imag))
        q = groups.setdefault(key, {})
        for k, c in poly.items():
            c = complex(c)
            q[k] = q.get(k, 0) + (c if a.imag > 0 else c.conjugate())
    return [(s, w, [q.get(k, 0) for k in range(max(q) + 1)]) for (s, w), q in groups.items()]


def _poly(Q, x):
    p = np.zeros(np.shape(x), dtype=complex)
    for c in reversed(Q):
        p = p * x + c
    return p


def term(o, x):
    s, w, Q = o
    return (_poly(Q, x) * np.exp(complex(s, w) * x)).real


def amplitude(o, x):
    s, _, Q = o
    return np.abs(_poly(Q, x)) * np.exp(s * x)


def evaluator(y, T):
    """The response at an array of times: the engine's :func:`sample`, or for
    a closed form outside the exponential polynomials (the engine evaluates
    it point by point with mpmath), sympy's scipy code for it where it agrees
    with :func:`sample` on a dozen times of the window."""
    def engine(x):
        return sample(y, x)
    if isinstance(y, NumericResponse) or not isinstance(y, sympy.Expr):
        return engine
    if oscillations(y) is not None:           # an exponential polynomial: vectorised already
        return engine
    probe = np.linspace(0.0, T, 13)[1:]
    try:
        g = sympy.lambdify(t, y, modules=["scipy", "numpy"])
        with np.errstate(all="ignore"):
            fast = np.real(np.broadcast_to(np.asarray(g(probe), dtype=complex), probe.shape))
    except Exception:          # noqa: BLE001 - a function scipy lacks: the engine's way
        return engine
    want = engine(probe)
    if not np.allclose(fast, want, rtol=1e-9, atol=1e-9 * float(np.max(np.abs(want)) or 1.0)):
        return engine

    def quick(x):
        with np.errstate(all="ignore"):
            return np.real(np.broadcast_to(np.asarray(g(x), dtype=complex), np.shape(x)))
    return quick


def grid(a, b, visible, musts):
    """A starting grid on [a, b]: 100 intervals, PER_PERIOD points per period
    of each visible oscillation while it shows, and the marks' times."""
    parts = [np.linspace(a, b, 101), [m for m in musts if a < m < b]]
    for o, until, cycles in visible:
        end = min(b, until)
        if end > a and cycles:
            n = math.ceil(PER_PERIOD * cycles * (end - a) / until) + 1
            parts.append(np.linspace(a, end, min(n, CAP) + 1))
    return np.concatenate(parts)


def clean(ys):
    finite = np.isfinite(ys)
    big = float(np.max(np.abs(ys[finite]))) if finite.any() else 0.0
    ys = ys.copy()
    ys[finite & (np.abs(ys) <= 1e-12 * big)] = 0.0    # round-off, not a value
    return ys
