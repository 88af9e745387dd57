"""Checking a hand-derived transfer function (``--transfer-function "X(s)/F(s) = ..."``).

The text is ``Y(s)/U(s) = G``, ``G(s) = G`` (any name called with s that is no
variable's transform) or ``G`` alone; the output is ``--output``'s, the input the
one the text names, ``--input``'s or the problem's only source. It is right when it
equals the engine's ``N(s)/D(s)`` (the ODE's two sides) as a rational function of
``s`` (with the values of the parameters the student did not write). Otherwise the
denominator (the poles) and the numerator (the zeros) are compared coefficient by
coefficient at the student's scale (the student's leading denominator coefficient):
a missing or extra pole or zero, a sign, a coefficient and the gain are each named.
"""

from __future__ import annotations

import dataclasses

import sympy

from ..derivation.analysis import analyze
from ..errors import ExpressionError, ProblemError
from .laplace import S, TRANSFORM_CALL, parse_s_expression, transform_names
from .verdict import Finding, Verdict, check_numbers, same_function, unknown_findings, vocabulary

__all__ = ["check_transfer_function", "right_transfer_function"]

_MAX_DEGREE = 12


def right_transfer_function(problem, output, source):
    """The engine's ``(N, D)``: sympy polynomials in s of the output's transfer function."""
    ode = analyze(problem, outputs=[output]).output(output).ode
    num = sum((c * S ** k for k, c in enumerate(ode.rhs.get(source, []))), sympy.S.Zero)
    den = sum((c * S ** k for k, c in enumerate(ode.lhs)), sympy.S.Zero)
    return num, den


def _split(text, vocab, source):
    """``(right-hand side text, the input named, findings)``."""
    parts = text.split("=")
    if len(parts) > 2:
        raise ExpressionError("the transfer function: an equation has one '='")
    if len(parts) == 1:
        return parts[0], source, []
    lhs, rhs = (p.strip() for p in parts)
    if not lhs or not rhs:
        raise ExpressionError("the transfer function: one side of '=' is empty")
    names = transform_names(vocab)
    calls = TRANSFORM_CALL.findall(lhs)
    shape = TRANSFORM_CALL.sub("#", lhs).replace(" ", "")
    if shape == "#" and calls[0] not in names:
        return rhs, source, []                            # G(s) = ...
    if shape == "#/#":
        y, u = (names.get(c) for c in calls)
        found = []
        if y is None or u is None:
            bad = calls[0] if y is None else calls[1]
            return rhs, source, [Finding("unknown_name", f"{bad}(s) is not the transform of a "
                                         "variable or input of this problem.", term=bad,
                                         given=bad)]
        if y != vocab.output:
            found.append(Finding("wrong_output", f"Your transfer function is of {y}, not of "
                                 f"{vocab.output}.", term=calls[0], expected=vocab.output,
                                 given=y))
        if u not in vocab.inputs:
            found.append(Finding("wrong_output", f"{u} is no input of this problem: the inputs "
                                 f"are {', '.join(vocab.inputs)}.", term=calls[1], given=u))
        elif source is not None and u != source:
            found.append(Finding("wrong_output", f"Your transfer function is from {u}, not "
                                 f"from the input {source} asked for.", term=calls[1],
                                 expected=source, given=u))
        return rhs, (u if source is None and u in vocab.inputs else source), found
    raise ExpressionError("the transfer function: write Y(s)/U(s) = ..., G(s) = ... or the "
                          "ratio alone")


def _poly(expr, what):
    try:
        p = sympy.Poly(expr, S)
    except sympy.PolynomialError:
        p = None
    if p is None or p.degree() > _MAX_DEGREE or any(c.has(S) for c in p.coeffs()):
        raise ExpressionError(f"the transfer function: its {what} is no polynomial in s of "
                              f"degree at most {_MAX_DEGREE}")
    return p


def check_transfer_function(problem, output, text, source=None):
    """Check a transfer function of ``output`` from ``source`` (default: the input the
    text names, else the problem's only source).

    Raises
    ------
    ExpressionError
        When the text cannot be read.
    ProblemError
        When the input is not given and the problem has several sources, or an unknown one.
    """
    vocab = vocabulary(problem, output)
    if source is not None and source not in vocab.inputs:
        raise ProblemError(f"the input {source!r} is no source of the problem", file=problem.file,
                           key="--input", hint=f"its sources are {', '.join(vocab.inputs)}")
    rhs, source, findings = _split(str(text), vocab, source)
    if findings:
        return Verdict(output, "transfer_function", findings)
    if source is None:
        if len(vocab.inputs) != 1:
            raise ProblemError("the problem has several sources: say which input the transfer "
                               "function is from (--input NAME, or Y(s)/U(s) = ...)",
                               file=problem.file, key="--input")
        source = vocab.inputs[0]
    expr, unknown = parse_s_expression(rhs, problem, vocab, "the transfer function")
    if unknown:
        return Verdict(output, "transfer_function", unknown_findings(unknown, vocab))
    check_numbers(expr, problem, "the transfer function")
    subs = {s: v for s, v in problem.substitutions.items() if s not in expr.free_symbols}
    num_sym, den_sym = (sympy.expand(x) for x in right_transfer_function(problem, output, source))
    num, den = (sympy.expand(x.xreplace(subs)) for x in (num_sym, den_sym))
    if num == 0:
        if expr == 0:
            return Verdict(output, "transfer_function", [])
        return Verdict(output, "transfer_function", [Finding(
            "zero", f"The input {source} does not reach {output}: its transfer function is 0.",
            term="numerator", expected="0", given=str(expr))])
    if same_function(expr, num / den, sampler=None):
        return Verdict(output, "transfer_function", [])
    gn, gd = sympy.fraction(sympy.cancel(sympy.together(expr)))
    try:
        Pn, Pd = _poly(sympy.expand(gn), "numerator"), _poly(sympy.expand(gd), "denominator")
    except ExpressionError:
        return Verdict(output, "transfer_function", [Finding(
            "pole", "Your transfer function is not a ratio of two polynomials in s (a lumped "
            f"linear system's is, here {sympy.factor_terms(num)}/({sympy.factor_terms(den)})).",
            term="transfer function", expected=str(num / den), given=str(expr),
            hint="Your transfer function is not a ratio of two polynomials in s.")])
    Rn, Rd = _poly(num, "numerator"), _poly(den, "denominator")
    Sn, Sd = _poly(num_sym, "numerator"), _poly(den_sym, "denominator")
    # the right function at the student's scale: the same leading denominator coefficient
    same = Pd.degree() == Rd.degree()
    lam = sympy.cancel(Pd.LC() / Rd.LC()) if same else sympy.S.One
    lam_sym = sympy.cancel(Pd.LC() / Sd.LC()) if same else sympy.S.One
    findings = _compare(Pd, Rd, Sd, (lam, lam_sym), "denominator", "pole")
    findings += _compare(Pn, Rn, Sn, (lam, lam_sym), "numerator", "zero", gain_ok=not findings)
    findings = _with_roots(findings, (Pn, Pd), (Rn, Rd))
    if not findings:        # equal coefficients but not equal functions: a common factor
        findings = [Finding("coefficient", f"Your transfer function is not equal to the right "
                            f"one, {sympy.factor_terms(num)}/({sympy.factor_terms(den)}).",
                            term="transfer function", expected=str(num / den), given=str(expr))]
    return Verdict(output, "transfer_function", findings)


_MAX_ROOTS_DEGREE = 6


def _roots(P):
    """The roots of a polynomial with numbers for coefficients, as a short text, or None."""
    if P.degree() < 1 or P.degree() > _MAX_ROOTS_DEGREE or any(
            not c.is_number for c in P.coeffs()):
        return None
    try:
        rs = sympy.Poly(P.as_expr(), S).nroots(n=4)
    except (sympy.PolynomialError, ValueError, TypeError, ZeroDivisionError):
        return None
    def show(r):
        z = complex(r)
        if abs(z.imag) < 1e-9 * max(1.0, abs(z)):
            return f"{z.real:.4g}"
        return f"{z.real:.4g} {'+' if z.imag > 0 else '-'} {abs(z.imag):.4g}j"
    return ", ".join(f"s = {show(r)}" for r in rs)


def _with_roots(findings, mine, right):
    """The first finding on each side, with the poles (zeros) in numbers when both are."""
    out, done = [], set()
    for f in findings:
        side = ("denominator" if "denominator" in (f.term or "") else
                "numerator" if "numerator" in (f.term or "") else None)
        if side and side not in done:
            done.add(side)
            i = 1 if side == "denominator" else 0
            a, b = _roots(mine[i]), _roots(right[i])
            what = "poles" if i else "zeros"
            if b and a != b:
                f = dataclasses.replace(f, message=f"{f.message.rstrip('.')} (the right "
                                        f"{what}: {b}; yours: {a or 'none'}).")
        out.append(f)
    return out


def _power(k):
    return "1" if k == 0 else ("s" if k == 1 else f"s^{k}")


def _compare(P, R, R_sym, scales, where, kind, gain_ok=False):
    """Findings on one side (numerator or denominator) of the transfer function: ``P``
    the student's, ``R`` the right one with the values of the parameters the student did
    not write, ``R_sym`` in symbols; ``scales`` the factors to the student's scale."""
    lam, lam_sym = scales
    what = "poles" if kind == "pole" else "zeros"
    formulas = [sympy.expand(lam_sym * c) for c in reversed(R_sym.all_coeffs())] \
        if R_sym.degree() == R.degree() else None

    def that(k, b):
        f = formulas[k] if formulas and k < len(formulas) else None
        return "" if f is None or same_function(f, b) else f", that is {f}"
    if P.degree() != R.degree():
        right_poly = sympy.factor_terms(sympy.expand(lam * R.as_expr()))
        fewer = P.degree() < R.degree()
        n = abs(P.degree() - R.degree())
        missing = (f"{'is' if n == 1 else 'are'} missing" if fewer else
                   f"{'is' if n == 1 else 'are'} too many")
        return [Finding(kind, f"Your {where} is of degree {P.degree()} in s; the right one is "
                        f"of degree {R.degree()}: {n} {what[:-1] if n == 1 else what} {missing} "
                        f"(the right {where} is {right_poly}).", term=where,
                        expected=str(right_poly), given=str(P.as_expr()),
                        hint=f"Your {where} has the wrong degree in s (the number of {what}).")]
    right = [sympy.expand(lam * c) for c in reversed(R.all_coeffs())]
    mine = [sympy.expand(c) for c in reversed(P.all_coeffs())]
    if gain_ok and mine[-1] != 0 and right[-1] != 0:
        mu = sympy.cancel(mine[-1] / right[-1])
        if mu == -1 and all(same_function(a, -b) for a, b in zip(mine, right)):
            return [Finding("sign", f"Your transfer function has the wrong sign: its {where} "
                            "should be the opposite.", term=where, expected=str(
                                sympy.expand(lam * R.as_expr())), given=str(P.as_expr()),
                            hint="The sign of your transfer function is wrong.")]
        if mu != 1 and all(same_function(a, mu * b) for a, b in zip(mine, right)):
            return [Finding("gain", f"Your {where} is the right one times {mu}: the {what} are "
                            f"right but the gain is not (the right {where} is "
                            f"{sympy.factor_terms(sympy.expand(lam * R.as_expr()))}).",
                            term=where, expected=str(sympy.expand(lam * R.as_expr())),
                            given=str(P.as_expr()), hint="The gain is wrong; the "
                            f"{what} are right.")]
    out = []
    for k, (a, b) in enumerate(zip(mine, right)):
        if same_function(a, b):
            continue
        term = (f"the constant term of the {where}" if k == 0 else
                f"the coefficient of {_power(k)} in the {where}")
        if b != 0 and same_function(a, -b):
            out.append(Finding("sign", f"{term[0].upper()}{term[1:]} has the wrong sign: it "
                               f"should be {b}{that(k, b)}, not {a}.", term=term, expected=str(b),
                               given=str(a), hint=f"{term[0].upper()}{term[1:]} has the "
                               "wrong sign."))
        elif a == 0:
            which = f"{_power(k)} term" if k else "constant term"
            out.append(Finding(kind, f"The {where} is missing its {which}, {b}"
                               + (f"*{_power(k)}" if k else "") + f"{that(k, b)}.", term=term,
                               expected=str(b), given="0",
                               hint=f"The {where} is missing its {which}."))
        else:
            out.append(Finding(kind, f"{term[0].upper()}{term[1:]} is {a}; it should be "
                               f"{b}{that(k, b)}.",
                               term=term, expected=str(b), given=str(a),
                               hint=f"{term[0].upper()}{term[1:]} is wrong."))
    return out
