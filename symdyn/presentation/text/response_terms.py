"""Textbook forms of a response: the final value and the transient, grouped
as a textbook writes them (the mathematics of the layout; the printer
prints the terms it is given, in order).

* ``5 - 5 e^{-2t/5}`` reads ``5 (1 - e^{-2t/5})``, and ``F/b - F/b e^{-bt/M}``
  reads ``(F/b)(1 - e^{-bt/M})``: a final value whose transient is a single
  multiple of it is factored out;
* otherwise the final value comes first, then one term per exponential rate
  with its cosines and sines grouped under it:
  ``0.2 - e^{-t} (0.2 cos 2t + 0.1 sin 2t)``.

:func:`textbook_terms` returns the terms in that order, each an unevaluated
sympy expression; their sum equals the response (a test checks it).
"""

from __future__ import annotations

import sympy

from ...model.elements import t

__all__ = ["textbook_terms"]


def _rate(term):
    """``(exponent, rest)`` of a term ``c * exp(a t) * rest``: ``a`` None when
    the term holds no exponential of t."""
    a, rest = None, []
    for f in sympy.Mul.make_args(term):
        if isinstance(f, sympy.exp) and f.has(t):
            a = f.args[0] if a is None else a + f.args[0]
        else:
            rest.append(f)
    return a, sympy.Mul(*rest)


def textbook_terms(y):
    """The terms of a response in their textbook grouping (see the module)."""
    if y is None or not isinstance(y, sympy.Expr) or not y.has(t):
        return [y]
    terms = sympy.Add.make_args(sympy.expand_mul(y))
    final = sympy.Add(*[x for x in terms if not x.has(t)])
    groups = {}
    order = []
    for x in terms:
        if not x.has(t):
            continue
        a, rest = _rate(x)
        key = sympy.factor(a) if a is not None else None
        if key not in groups:
            order.append(key)
            groups[key] = []
        groups[key].append(rest)
    if final != 0 and len(order) == 1 and order[0] is not None:
        inner = sympy.Add(*groups[order[0]])
        ratio = sympy.cancel(inner / final)
        if ratio.is_number and not ratio.has(t) and ratio == -1:
            # y = c (1 - e^{a t})
            e = sympy.exp(order[0], evaluate=False)
            return [sympy.Mul(_grouped_factor(final),
                              sympy.Add(sympy.Integer(1), -e, evaluate=False), evaluate=False)]
    # the polynomial part first, then the modes from the slowest decay to the fastest
    def speed(key):
        if key is None:
            return (0, 0.0)
        rate = sympy.re(key.coeff(t)) if key.is_polynomial(t) else None
        return (1, -float(rate)) if rate is not None and rate.is_number else (2, 0.0)
    order.sort(key=speed)
    out = [final] if final != 0 else []
    for key in order:
        inner = groups[key]
        if key is None:
            out.extend(_amplitude_phase(inner))
            continue
        e = sympy.exp(key, evaluate=False)
        if len(inner) == 1:
            out.append(sympy.Mul(inner[0], e, evaluate=False) if inner[0] != 1 else e)
            continue
        # one sign out front when every coefficient is negative
        neg = all(sympy.Mul.make_args(c)[0].could_extract_minus_sign() for c in inner)
        body = sympy.Add(*[-c if neg else c for c in inner], evaluate=False)
        g = sympy.Mul(e, body, evaluate=False)
        out.append(sympy.Mul(-1, g, evaluate=False) if neg else g)
    return out


def _amplitude_phase(terms):
    """A sinusoidal steady state in amplitude-phase form: numeric
    ``a cos(w t) + b sin(w t)`` is ``R sin(w t + phi)``, R = sqrt(a^2 + b^2),
    phi = atan2(a, b) (other terms as they are)."""
    by_w, rest = {}, []
    for x in terms:
        c, f = x.as_coeff_Mul()
        if c.is_number and isinstance(f, (sympy.sin, sympy.cos)) and \
                f.args[0].is_polynomial(t) and sympy.degree(f.args[0], t) == 1:
            w = f.args[0].coeff(t)
            if w.is_number and f.args[0] == w * t:
                by_w.setdefault(w, {})[type(f).__name__] = c
                continue
        rest.append(x)
    out = []
    for w, parts in by_w.items():
        a, b = parts.get("cos", 0), parts.get("sin", 0)
        if a == 0 or b == 0:
            out += [a * sympy.cos(w * t)] if a else []
            out += [b * sympy.sin(w * t)] if b else []
            continue
        R = sympy.Float(sympy.sqrt(a ** 2 + b ** 2).evalf(20), 20)
        phi = sympy.Float(sympy.atan2(a, b).evalf(20), 20)
        out.append(sympy.Mul(R, sympy.sin(sympy.Add(w * t, phi, evaluate=False),
                                          evaluate=False), evaluate=False))
    return rest + out


def _grouped_factor(c):
    """A coefficient written out front: a sum or a fraction in parentheses is
    the printer's business; here only its sign is made the sum's."""
    return sympy.factor(c)
