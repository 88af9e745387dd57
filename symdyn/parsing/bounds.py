"""Cost and magnitude bounds on expressions, decided before any work.

User text (a problem file, a student's answer) may hold expressions that
are short to write and ruinous to work with: ``(M + b + F)^100`` expands to
5,151 terms, ``exp(exp(exp(100)))`` is a number no floating point holds and
that sympy's adaptive evaluation chases into gigabytes, ``t^1000`` has a
particular solution of a thousand terms.  Each is refused here, from the
expression as built, by an estimate that never expands or evaluates more
than the limits allow:

* :func:`expansion` estimates the number of terms of an expression
  expanded over a common denominator (a sum adds, a product multiplies,
  ``(a_1 + ... + a_k)^n`` has at most ``C(n + k - 1, k - 1)`` terms) and
  the length of its coefficients, on the expression's DAG, capped; the
  parser refuses more than :data:`MAX_EXPANDED_TERMS` terms or
  coefficients of more than :data:`MAX_COEFFICIENT_BITS` bits.
* :func:`number` evaluates a constant expression node by node in mpmath at
  a fixed precision, refusing (:class:`OutOfRange`) as soon as a magnitude
  would pass :data:`MAX_MAGNITUDE` (``exp(x)`` for ``x > 709``, ``a^b`` by
  ``b log|a|``) -- before it is computed; :func:`check_constants` does it
  for every constant part of an expression.
* :func:`input_cost` bounds an input function of ``t``: the degree of its
  polynomial factors (:data:`MAX_INPUT_DEGREE`), the number of its
  different exponentials or sinusoids (:data:`MAX_INPUT_TERMS`), the
  product of the two (:data:`MAX_INPUT_SIZE`) and the nesting of functions
  of ``t`` (:data:`MAX_INPUT_NESTING`).

>>> import sympy
>>> a, b, c = sympy.symbols("a b c")
>>> expanded_terms((a + b + c) ** 100, cap=10**6), expanded_terms((a + b + c) ** 100)
(5151, 1001)
>>> number(sympy.exp(sympy.exp(sympy.exp(100))))
Traceback (most recent call last):
...
symdyn.parsing.bounds.OutOfRange: exp(exp(100)) is too large (its magnitude passes 1e308)
"""

from __future__ import annotations

import math

import mpmath
import sympy

__all__ = ["MAX_EXPANDED_TERMS", "MAX_COEFFICIENT_BITS", "MAX_MAGNITUDE", "MAX_INPUT_DEGREE",
           "MAX_INPUT_TERMS", "MAX_INPUT_SIZE", "MAX_INPUT_NESTING", "OutOfRange", "too_costly",
           "expansion", "expanded_terms", "mp_value", "number", "check_constants",
           "input_cost"]

#: Most terms an expression may have expanded over a common denominator
#: (estimated from its form, before any expansion).
MAX_EXPANDED_TERMS = 1000
#: Longest integer coefficient of an expression expanded, in bits (estimated
#: likewise: ``(M/7 + b/7)^999`` has about 3,800; a number 2^1000 has 1,000).
MAX_COEFFICIENT_BITS = 1100
#: Largest magnitude of a number (about the largest float, 1.8e308).
MAX_MAGNITUDE = 1e308
#: Highest power of t in an input (``t^12 e^{-t}`` is the limit's edge).
MAX_INPUT_DEGREE = 12
#: Most terms of an input with different exponentials or sinusoids
#: (``sin t + sin 2t + ... + sin 20t`` is the edge).
MAX_INPUT_TERMS = 20
#: Largest product of the two: (exponentials and sinusoids, at least 1) x
#: (highest power of t + 1), the size of the linear system that generates
#: the input (``t^3 (e^{-t} + ... + e^{-10t})``: 40; at t^12 times ten
#: damped cosines a solution took 20 s).
MAX_INPUT_SIZE = 40
#: Deepest nesting of functions of t in an input (``exp(-t^2)``: 1,
#: ``exp(sin(t))``: 2, ``exp(exp(exp(t)))``: 3 is refused).
MAX_INPUT_NESTING = 2

_DIGITS = 20            # working precision of number()
_LOG_MAX = math.log(MAX_MAGNITUDE)          # 709.2


class OutOfRange(ValueError):
    """A number too large for the engine (or not finite); ``expr`` is the
    part of the expression that is."""

    def __init__(self, expr, why=None):
        self.expr = expr
        super().__init__(why or f"{_short(expr)} is too large (its magnitude passes 1e308)")


def _basic(x):
    """A sympy object (never sympify: no text is read here)."""
    if isinstance(x, sympy.Basic):
        return x
    if isinstance(x, int):
        return sympy.Integer(x)
    if isinstance(x, float):
        return sympy.Float(x)
    raise TypeError(f"not a sympy expression: {type(x).__name__}")


def _short(e, n=60):
    text = str(e)
    return text if len(text) <= n else text[:n - 3] + "..."


# --- expansion ---------------------------------------------------------------

def _capped_comb(n, k, cap):
    """``min(C(n + k - 1, k - 1), cap + 1)``: the monomials of degree n in k terms."""
    if k <= 1 or n == 0:
        return 1
    if n > cap or k > cap:          # C >= n + 1 and C >= k
        return cap + 1
    return min(math.comb(n + k - 1, k - 1), cap + 1)


def expansion(expr, cap=MAX_EXPANDED_TERMS):
    """``(terms, bits)``: upper estimates of the number of terms of ``expr``
    expanded, its numerator and denominator together (``sympy.expand``,
    ``together``, ``cancel``), at most ``cap + 1``, and of the bit length of
    its largest integer coefficient. Functions are atoms, but their
    arguments are counted too (the largest part wins). Linear in the
    number of distinct subexpressions: nothing is expanded.

    >>> x, y = sympy.symbols("x y")
    >>> expansion((x + 1) * (y + 1)), expansion((x + y) ** 999)[1]
    ((4, 1), 999)
    """
    memo = {}
    worst = [0, 0]
    top = cap + 1

    def cut(n):
        return n if n < top else top

    def size(e):            # (numerator terms, denominator terms, their coefficient bits)
        got = memo.get(e)
        if got is not None:
            return got
        if e.is_Rational:
            out = (1, 1, math.log2(abs(int(e.p))) if e.p else 0.0, math.log2(int(e.q)))
        elif not e.args:
            out = (1, 1, 0.0, 0.0)
        elif e.is_Add:
            parts = [size(a) for a in e.args]
            before = [1]                 # products of the denominators before and after
            for p in parts:
                before.append(cut(before[-1] * p[1]))
            after, num = 1, 0
            for i in range(len(parts) - 1, -1, -1):
                num = cut(num + parts[i][0] * cut(before[i] * after))
                after = cut(after * parts[i][1])
            den_bits = sum(p[3] for p in parts)
            out = (num, before[-1], max(p[2] for p in parts) + den_bits, den_bits)
        elif e.is_Mul:
            num = den = 1
            nb = db = 0.0
            for a in e.args:
                n, d, b1, b2 = size(a)
                nb += b1 + math.log2(min(num, n))
                db += b2 + math.log2(min(den, d))
                num, den = cut(num * n), cut(den * d)
            out = (num, den, nb, db)
        elif e.is_Pow and e.exp.is_Integer:
            n, d, nb, db = size(e.base)
            k = abs(int(e.exp))          # multinomial coefficients of (x_1 + ... + x_n)^k <= n^k
            num, den = _capped_comb(k, n, cap), _capped_comb(k, d, cap)
            nb, db = k * (nb + math.log2(n)), k * (db + math.log2(d))
            out = (den, num, db, nb) if e.exp < 0 else (num, den, nb, db)
        else:                            # a function, a root: an atom of its own
            for a in e.args:
                n, d, nb, db = size(a)
                worst[0] = max(worst[0], n + d - 1)
                worst[1] = max(worst[1], nb, db)
            out = (1, 1, 0.0, 0.0)
        memo[e] = out
        return out

    n, d, nb, db = size(_basic(expr))
    return cut(max(n + d - 1, worst[0])), math.ceil(max(nb, db, worst[1]))


def expanded_terms(expr, cap=MAX_EXPANDED_TERMS):
    """The terms of :func:`expansion`.

    >>> x, y = sympy.symbols("x y")
    >>> expanded_terms((x + 1) * (y + 1)), expanded_terms(1 / (x + 1) + 1 / (y + 1))
    (4, 7)
    """
    return expansion(expr, cap)[0]


# --- magnitude ---------------------------------------------------------------

def _check(v, e):
    if not mpmath.isfinite(v) or abs(v) > MAX_MAGNITUDE:
        raise OutOfRange(e)
    return v


def _log_abs(v):
    return -math.inf if v == 0 else float(mpmath.log(abs(v)))


def _power(b, x, e, tiny=False):
    if b == 0:
        if mpmath.re(x) > 0:
            return mpmath.mpf(0)
        raise OutOfRange(e, f"{_short(e)} divides by zero")
    grow = float(mpmath.re(x)) * _log_abs(b) + abs(float(mpmath.im(x))) * math.pi
    if grow > _LOG_MAX:
        raise OutOfRange(e)
    if tiny and grow < -_LOG_MAX:
        raise OutOfRange(e, f"{_short(e)} is too small (its magnitude is below 1e-308)")
    return mpmath.power(b, x)


def _exp_like(x, e, real_part=True):
    part = abs(float(mpmath.re(x) if real_part else mpmath.im(x)))
    if part > _LOG_MAX:
        raise OutOfRange(e)


_UNARY = {
    sympy.sin: mpmath.sin, sympy.cos: mpmath.cos, sympy.tan: mpmath.tan,
    sympy.sinh: mpmath.sinh, sympy.cosh: mpmath.cosh, sympy.tanh: mpmath.tanh,
    sympy.atan: mpmath.atan, sympy.asin: mpmath.asin, sympy.acos: mpmath.acos,
    sympy.exp: mpmath.exp,
}


#: The context of an evaluation: the symbols that have values (in ``memo``),
#: and whether a power's magnitude below 1/MAX_MAGNITUDE is refused too.
_PLAIN = (frozenset(), False)


def _evaluate(e, memo, ctx=_PLAIN):
    got = memo.get(e)
    if got is not None:
        return got
    if e.is_Rational:
        p, q = int(e.p), int(e.q)
        if abs(p).bit_length() - q.bit_length() > 1024:
            raise OutOfRange(e)
        v = mpmath.mpf(p) / q
    elif e.is_Float:
        v = mpmath.mpf(e._mpf_)
    elif e is sympy.I:
        v = mpmath.mpc(0, 1)
    elif e.is_NumberSymbol:
        v = mpmath.mpf(sympy.Float(e.evalf(_DIGITS), _DIGITS)._mpf_)
    elif e.is_Number:                    # oo, zoo, nan
        raise OutOfRange(e, f"{_short(e)} is not a finite number")
    elif e.is_Symbol or (e.free_symbols and not e.free_symbols <= ctx[0]):
        raise TypeError(f"{_short(e)} is not a number")
    elif e.is_Add:
        v = mpmath.fsum([_evaluate(a, memo, ctx) for a in e.args])
    elif e.is_Mul:
        v = mpmath.mpf(1)
        for a in e.args:
            v = _check(v * _evaluate(a, memo, ctx), e)
    elif e.is_Pow:
        v = _power(_evaluate(e.base, memo, ctx), _evaluate(e.exp, memo, ctx), e,
                   ctx[1])
    elif len(e.args) == 1 and (e.func in _UNARY or e.func in (sympy.log, sympy.Abs)):
        x = _evaluate(e.args[0], memo, ctx)
        if e.func in (sympy.exp, sympy.sinh, sympy.cosh):
            _exp_like(x, e)
        elif e.func in (sympy.sin, sympy.cos, sympy.tan):
            _exp_like(x, e, real_part=False)
        if e.func is sympy.log:
            if x == 0:
                raise OutOfRange(e, f"{_short(e)} is the logarithm of zero")
            v = mpmath.log(x)
        elif e.func is sympy.Abs:
            v = abs(x)
        else:
            v = _UNARY[e.func](x)
    else:           # another function (Ei, erf, gamma...) of bounded arguments
        args = [_evaluate(a, memo, ctx) for a in e.args]
        value = e.func(*[sympy.Float(str(a.real), _DIGITS) + sympy.I * sympy.Float(
            str(a.imag), _DIGITS) if isinstance(a, mpmath.mpc) else sympy.Float(str(a), _DIGITS)
            for a in args]).evalf(_DIGITS)
        if not value.is_number or value.has(sympy.oo, -sympy.oo, sympy.zoo, sympy.nan):
            raise OutOfRange(e, f"{_short(e)} is not a finite number")
        re, im = value.as_real_imag()
        if not (re.is_Number and im.is_Number):
            raise OutOfRange(e, f"{_short(e)} cannot be evaluated")
        v = mpmath.mpc(float(re), float(im)) if im else mpmath.mpf(float(re))
    v = _check(v, e)
    memo[e] = v
    return v


def mp_value(expr, digits=_DIGITS):
    """The value of a constant expression as an mpmath number, computed node
    by node at ``digits`` digits; :class:`OutOfRange` as soon as a part of
    it would pass :data:`MAX_MAGNITUDE` or is not finite, TypeError when it
    holds symbols. (Tiny magnitudes stay: ``(3/7)^1000`` is 1.2e-368.)"""
    expr = _basic(expr)
    with mpmath.workdps(digits):
        return _evaluate(expr, {})


def number(expr, digits=_DIGITS):
    """:func:`mp_value` as a Python complex.

    >>> number(sympy.pi ** 2 / 6)
    (1.6449340668482264+0j)
    """
    return complex(mp_value(expr, digits))


def check_constants(expr, values=None):
    """Raise :class:`OutOfRange` when a constant part of ``expr`` (a part
    without symbols) has no value within :data:`MAX_MAGNITUDE`.

    With ``values`` (``{symbol: number}``), a part whose symbols all have
    values counts as constant, evaluated with the values in place of the
    symbols -- before they are put in, which exact arithmetic would do digit
    by digit (``1000^(M^8)`` with M = 5 has 1.2 million digits); a power
    whose magnitude falls below 1e-308 is then refused too.

    >>> M = sympy.Symbol("M")
    >>> check_constants(1000 ** (M ** 8), {M: 5})
    Traceback (most recent call last):
    ...
    symdyn.parsing.bounds.OutOfRange: 1000**(M**8) is too large (its magnitude passes 1e308)
    """
    memo, seen = {}, set()
    known = frozenset(values or ())
    ctx = (known, bool(values))
    stack = [_basic(expr)]
    with mpmath.workdps(_DIGITS):
        for s, v in (values or {}).items():
            memo[s] = _evaluate(_basic(v), memo)
        while stack:
            e = stack.pop()
            if e in seen or (not e.args and not e.is_Number):
                continue
            seen.add(e)
            if e.free_symbols <= known:
                _evaluate(e, memo, ctx)
                continue
            stack.extend(e.args)


def too_costly(expr):
    """Why ``expr`` is refused (a sentence), or None: too many terms or too
    long coefficients expanded, or a constant part beyond floating point."""
    terms, bits = expansion(expr)
    if terms > MAX_EXPANDED_TERMS:
        return (f"the expression is too large: expanded, it would have more than "
                f"{MAX_EXPANDED_TERMS} terms")
    if bits > MAX_COEFFICIENT_BITS:
        return (f"the expression is too large: expanded, its numbers would have about {bits} "
                f"bits (the limit is {MAX_COEFFICIENT_BITS})")
    try:
        check_constants(expr)
    except OutOfRange as exc:
        return f"a number is out of range: {exc}"
    return None


# --- inputs --------------------------------------------------------------------

def _degree(e, t, memo, worst):
    """An upper bound of the degree in t of the polynomial factors of e (and,
    in ``worst``, of those inside the arguments of its functions)."""
    got = memo.get(e)
    if got is not None:
        return got
    if e == t:
        out = 1
    elif not e.has(t):
        out = 0
    elif e.is_Add:
        out = max(_degree(a, t, memo, worst) for a in e.args)
    elif e.is_Mul:
        out = sum(_degree(a, t, memo, worst) for a in e.args)
    elif e.is_Pow and e.exp.is_Integer:
        out = _degree(e.base, t, memo, worst) * abs(int(e.exp))
    else:               # exp(a t), sin(w t), a root: no polynomial factor
        for a in e.args:
            worst[0] = max(worst[0], _degree(a, t, memo, worst))
        out = 0
    memo[e] = out
    return out


def _nesting(e, t, memo):
    got = memo.get(e)
    if got is not None:
        return got
    if not e.has(t) or not e.args:
        out = 0
    else:
        inner = max(_nesting(a, t, memo) for a in e.args)
        function = not (e.is_Add or e.is_Mul or (e.is_Pow and e.exp.is_Integer))
        out = inner + 1 if function else inner
    memo[e] = out
    return out


def _modes(e, t):
    """The number of different exponentials and sinusoids of t in e's terms."""
    found = set()
    for f in sympy.preorder_traversal(e):
        if isinstance(f, (sympy.exp, sympy.sin, sympy.cos, sympy.sinh, sympy.cosh)) \
                and f.has(t):
            found.add(f)
        elif f.is_Pow and f.has(t) and not f.base.has(t):
            found.add(f)
    return len(found)


def input_cost(expr, t):
    """None when the input ``expr`` (a function of ``t``) is within the
    input limits, else why not (a sentence).

    >>> t = sympy.Symbol("t")
    >>> input_cost(t**2 * sympy.exp(-t), t) is None
    True
    >>> input_cost(sympy.exp(sympy.exp(sympy.exp(t))), t)
    'its functions of t are nested 3 deep (the limit is 2)'
    """
    nest = _nesting(expr, t, {})
    if nest > MAX_INPUT_NESTING:
        return f"its functions of t are nested {nest} deep (the limit is {MAX_INPUT_NESTING})"
    worst = [0]
    deg = max(_degree(expr, t, {}, worst), worst[0])
    if deg > MAX_INPUT_DEGREE:
        return f"it holds a power t^{deg} (the limit is t^{MAX_INPUT_DEGREE})"
    modes = _modes(expr, t)
    if modes > MAX_INPUT_TERMS:
        return (f"it holds {modes} different exponentials or sinusoids of t (the limit is "
                f"{MAX_INPUT_TERMS})")
    if max(modes, 1) * (deg + 1) > MAX_INPUT_SIZE:
        return (f"its {modes} exponentials or sinusoids times powers up to t^{deg} make a "
                f"system of size {max(modes, 1) * (deg + 1)} (the limit is {MAX_INPUT_SIZE})")
    terms, bits = expansion(expr)
    if terms > MAX_EXPANDED_TERMS or bits > MAX_COEFFICIENT_BITS:
        return f"it expands to more than {MAX_EXPANDED_TERMS} terms or too long numbers"
    return None
