"""A second route to a response: sympy's ``dsolve`` with its ``ics``.

``dsolve`` is run under a time bound (``timebound``: it holds in every
thread), since it can
take minutes on an ODE the textbook route solves at once. Its answer is
compared with the textbook route's at several times before it is used;
where it fails, runs out of time or disagrees, the outcome says so in one
line and the textbook route's response stands.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import sympy

from ..model.elements import t
from .timebound import time_bound

__all__ = ["DsolveOutcome", "DSOLVE_SECONDS", "dsolve_response", "compare_routes",
           "DsolveTimeout"]

#: The time bound of one dsolve call (seconds).
DSOLVE_SECONDS = 20.0


class DsolveTimeout(BaseException):
    """dsolve did not finish within its time bound (a BaseException, so that
    no `except Exception` inside sympy swallows it)."""


@dataclass(frozen=True)
class DsolveOutcome:
    """What the dsolve route gave one output: ``status`` ``agreed`` (its
    response is the one given), ``failed``, ``timeout``, ``disagreed`` or
    ``skipped``; ``message`` is one line for the user."""

    status: str
    message: str
    seconds: float = 0.0
    response: sympy.Expr | None = None
    error: float | None = None


def _timeout(seconds):
    return DsolveTimeout(f"gave no answer within {seconds:g} s")


def _bound(seconds):
    return time_bound(seconds, _timeout, "sympy's dsolve")


def dsolve_response(coeffs, forcing, initial, seconds=DSOLVE_SECONDS):
    """y(t) of ``sum coeffs[k] y^(k) = forcing`` with ``y^(k)(0) = initial[k]``
    by ``sympy.dsolve(..., ics=...)`` within ``seconds``.

    Raises :class:`DsolveTimeout` past the bound; sympy's own errors
    (NotImplementedError, ValueError, ...) pass through.

    >>> dsolve_response([2, 5], 10, [0])
    5 - 5*exp(-2*t/5)
    """
    y = sympy.Function("y")
    n = len(coeffs) - 1
    lhs = sum((c * y(t).diff(t, k) if k else c * y(t)) for k, c in enumerate(coeffs))
    ics = {y(0): initial[0]} if n else {}
    for k in range(1, n):
        ics[y(t).diff(t, k).subs(t, 0)] = initial[k]
    with _bound(seconds):
        sol = sympy.dsolve(sympy.Eq(lhs, forcing), y(t), ics=ics)
    if isinstance(sol, list):
        raise ValueError("dsolve gave several solutions")
    y_t = sympy.expand(sol.rhs)
    if y_t.has(y) or y_t.free_symbols - {t}:
        raise ValueError("dsolve left a constant or an unknown function in its answer")
    return y_t


def _worst_difference(a, b):
    worst = 0.0
    for x in (sympy.Rational(3, 10), sympy.Rational(9, 10), sympy.Rational(17, 10),
              sympy.Rational(31, 10)):
        va = complex(sympy.N(a.subs(t, x), 30))
        vb = complex(sympy.N(b.subs(t, x), 30))
        worst = max(worst, abs(va - vb) / max(1.0, abs(vb)))
    return worst


def _why(exc):
    """A short reason: sympy's message without the ODE it quotes."""
    text = (str(exc) or type(exc).__name__).splitlines()[0]
    if text.startswith("The given ODE ") and " cannot be solved by " in text:
        return "it cannot solve this ODE by " + text.split(" cannot be solved by ", 1)[1]
    return text if len(text) <= 100 else text[:97] + "..."


def compare_routes(name, coeffs, forcing, initial, textbook, seconds=DSOLVE_SECONDS):
    """Solve with dsolve and compare with the textbook route's ``textbook``
    response: a :class:`DsolveOutcome`."""
    start = time.perf_counter()
    try:
        y = dsolve_response(coeffs, forcing, initial, seconds)
    except DsolveTimeout as exc:
        return DsolveOutcome("timeout", f"{name}: sympy's dsolve {exc}; the textbook "
                             "route's response is given", time.perf_counter() - start)
    except Exception as exc:        # noqa: BLE001 - any failure of sympy falls back
        why = _why(exc)
        return DsolveOutcome("failed", f"{name}: sympy's dsolve failed ({why}); the textbook "
                             "route's response is given", time.perf_counter() - start)
    took = time.perf_counter() - start
    try:
        err = _worst_difference(y, textbook)
    except (TypeError, ValueError) as exc:
        return DsolveOutcome("failed", f"{name}: sympy's dsolve gave an answer that cannot be "
                             f"evaluated ({exc}); the textbook route's response is given", took)
    if not err < 1e-12:
        return DsolveOutcome("disagreed", f"{name}: sympy's dsolve disagrees with the textbook "
                             f"route (relative difference {err:.3g}); the textbook route's "
                             "response is given", took, y, err)
    return DsolveOutcome("agreed", f"{name}: sympy's dsolve agrees with the textbook route",
                         took, y, err)
