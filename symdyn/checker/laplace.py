"""Reading the Laplace domain: ``(M*s + b)*V(s) = F(s)`` and ``X(s)/F(s) = ...``.

A transform is written as a name called with ``s``: the variable's own name
(``v_M(s)``, ``F(s)``), the name with its first letter capitalised (``V_M(s)``,
``X_M(s)``) or a short name's (``X(s)``, ``V(s)``, ``Y(s)`` for the output, ``U(s)``
for a single input). The text is rewritten (``V_M(s)`` to ``v_M(t)``) and read by
the safe parser (:func:`~symdyn.parsing.expressions.parse_ode`) with ``s`` a symbol;
nothing is evaluated. With zero initial conditions ``s^k Y(s)`` is ``d^k y/dt^k``,
so a Laplace-domain ODE is checked as the ODE it stands for
(:func:`laplace_terms` gives it to :func:`symdyn.checker.ode.check_ode`).
"""

from __future__ import annotations

import re

import sympy

from ..errors import ExpressionError
from ..parsing.expressions import TIME, linear_terms, parse_ode
from .verdict import Finding, Verdict, check_numbers, read_answer, unknown_findings

__all__ = ["S", "TRANSFORM_CALL", "is_laplace", "transform_names", "rewrite", "laplace_symbols",
           "laplace_terms", "parse_s_expression"]

#: The Laplace variable.
S = sympy.Symbol("s")
#: A transform: a name called with s, ``V_M(s)``.
TRANSFORM_CALL = re.compile(r"(?<![A-Za-z0-9_])([A-Za-z][A-Za-z0-9]*(?:_[A-Za-z0-9]+)*)"
                            r"\s*\(\s*s\s*\)")
#: Highest power of s read as a derivative.
MAX_S_DEGREE = 12


def is_laplace(text):
    """Whether ``text`` writes a transform ``NAME(s)``."""
    return isinstance(text, str) and TRANSFORM_CALL.search(text) is not None


def transform_names(vocab):
    """``{name a student may call with s: the variable it is the transform of}``."""
    out = {}
    for f in vocab.functions:
        out.setdefault(f, f)
    for f in vocab.functions:
        out.setdefault(f[:1].upper() + f[1:], f)
    for a, f in vocab.aliases.items():
        out.setdefault(a, f)
    for a, f in vocab.aliases.items():
        out.setdefault(a[:1].upper() + a[1:], f)
    return out


def rewrite(text, names):
    """``(text, placeholders, others)``: ``text`` with each transform ``NAME(s)`` of
    ``names`` as a placeholder time function ``Lt{i}x(t)`` (a bare ``F`` stays the
    parameter F, not the input's transform), ``{placeholder: variable}``, and the names
    called with s that are no transform, in order."""
    others, holders, by_var = [], {}, {}

    def sub(m):
        var = names.get(m.group(1))
        if var is None:
            others.append(m.group(1))
            return m.group(0)
        if var not in by_var:
            by_var[var] = f"Lt{len(by_var)}x"
            holders[by_var[var]] = var
        return f"{by_var[var]}(t)"
    return TRANSFORM_CALL.sub(sub, text), holders, others


def laplace_symbols(problem):
    """The problem's symbols with ``s`` the Laplace variable.

    Raises
    ------
    ExpressionError
        When the problem declares a name ``s`` itself.
    """
    if "s" in problem.symbols:
        raise ExpressionError("the problem declares a parameter s: write the equation in the "
                              "time domain (with derivatives), not with the Laplace variable s")
    return {**problem.symbols, "s": S}


def parse_s_expression(text, problem, vocab, where):
    """A rational function of ``s`` and the parameters (a transfer function's right side);
    ``(expr, unknown names)``."""
    symbols = laplace_symbols(problem)
    expr, unknown = read_answer(lambda extra: parse_ode(
        text, symbols, extra, where=where))
    if unknown:
        return None, unknown
    if expr.has(TIME) or expr.atoms(sympy.Function) or expr.has(sympy.Derivative):
        raise ExpressionError(f"{where}: a transfer function is a ratio of polynomials in s "
                              "and the parameters (no t, no functions)")
    return expr.xreplace(vocab.definitions), []


def laplace_terms(problem, vocab, text):
    """An ODE written in the Laplace domain with zero initial conditions, as the ODE in t
    it stands for: ``(terms, expr)`` as :func:`~symdyn.parsing.expressions.linear_terms`
    and :func:`~symdyn.parsing.expressions.parse_ode` give them for that ODE, or a
    :class:`Verdict` when the text is no such equation (its findings)."""
    names = transform_names(vocab)
    rewritten, holders, others = rewrite(text, names)
    symbols = laplace_symbols(problem)
    try:
        expr, unknown = read_answer(lambda extra: parse_ode(
            rewritten, symbols, list(holders) + extra, where="the ODE"))
    except ExpressionError as exc:      # said in the student's text, not the rewritten one
        message = re.sub(r"(?: at character \d+ of| in) (?:'.*'|\".*\")$", f" in {text[:60]!r}",
                         exc.message)
        for holder, var in holders.items():
            message = message.replace(f"{holder}(t)", f"{var}(s)")
        raise ExpressionError(message, hint=exc.hint) from None
    unknown = list(dict.fromkeys(others + unknown))
    if unknown:
        return Verdict(vocab.output, "ode", unknown_findings(unknown, vocab))
    expr = expr.xreplace(vocab.definitions)
    check_numbers(expr, problem, "the ODE")
    try:
        terms = {(holders.get(n, n), k): c for (n, k), c in linear_terms(expr, holders).items()}
    except ExpressionError:
        terms = None
    if terms is None or any(k for (_, k) in terms):
        return Verdict(vocab.output, "ode", [Finding(
            "not_linear", "Your equation is not a linear equation in the transforms: in the "
            "Laplace domain each transform (V(s), F(s)) is multiplied by a polynomial in s and "
            "the products added; write it without time derivatives.")])
    if terms[(None, 0)] != 0:
        return Verdict(vocab.output, "ode", [Finding(
            "not_laplace", f"Your equation holds the term {-terms[(None, 0)]} with no "
            "transform: with zero initial conditions every term is a polynomial in s times a "
            "transform (write the input as F(s), not its transform F/s).",
            term="right-hand side", given=str(-terms[(None, 0)]))])
    coeffs = {key: sympy.together(c) for key, c in terms.items() if key[0] is not None}
    den = sympy.S.One
    for c in coeffs.values():
        den = sympy.lcm(den, sympy.fraction(c)[1])
    out = {}
    for (name, _), c in coeffs.items():
        p = sympy.cancel(c * den)
        try:
            poly = sympy.Poly(p, S)
        except sympy.PolynomialError:
            poly = None
        if poly is None or poly.degree() > MAX_S_DEGREE or any(
                x.has(S) for x in poly.coeffs()):
            return Verdict(vocab.output, "ode", [Finding(
                "not_linear", f"The factor of {name}'s transform is not a polynomial in s "
                f"(of degree at most {MAX_S_DEGREE}).", term=name)])
        for (k,), v in poly.terms():
            if v != 0:
                out[(name, k)] = out.get((name, k), 0) + v
    time_expr = sum((c * (sympy.Derivative(sympy.Function(n)(TIME), (TIME, k)) if k else
                          sympy.Function(n)(TIME)) for (n, k), c in out.items()), sympy.S.Zero)
    out[(None, 0)] = sympy.S.Zero
    return out, time_expr
