"""The engine at size (#17 §4-5): what a sheet skips because no page could
set it, the numeric path of large numeric problems, and the command line
importing only what a command needs. No timings here (benchmarks/ has them)."""

from __future__ import annotations

from pathlib import Path

import sympy

from symdyn.derivation.operators import coefficients, term_counts
from symdyn.model.problem import load_problem
from symdyn.presentation.sheet import content as sheet
from symdyn.presentation.text import pagefit
from symdyn.presentation.text.latex import ode_lines, term_list_latex, transfer_lines
from symdyn.presentation.text.pagefit import (MAX_LINES, MAX_SET_TERMS, TOO_LONG, TooLong,
                                         fit_pieces)
from symdyn.presentation.writers.render import render_latex, render_markdown
from symdyn.presentation.text.texwidth import TEXT_WIDTH
from symdyn.solution.solve import solve

ROOT = Path(__file__).resolve().parents[2]


def chain_toml(n, numeric=False):
    """N masses joined by a spring and a damper each, the last to ground, a
    step force on the first, the displacement of the last as output."""
    lines = [f'title = "Chain of {n} masses"', "", "[parameters]"]
    for i in range(1, n + 1):
        if numeric:
            lines += [f"m{i} = {1 + i % 3}", f"k{i} = {10 * i}", f"b{i} = {1 + (i % 2)}"]
        else:
            lines += [f'm{i} = "m{i}"', f'k{i} = "k{i}"', f'b{i} = "b{i}"']
    lines.append('F = 1' if numeric else 'F = "F"')
    lines += ["", "[[element]]", 'kind = "force_source"', 'name = "F"', 'nodes = ["g", "n1"]',
              'input = "step"']
    for i in range(1, n + 1):
        nxt = f"n{i + 1}" if i < n else "g"
        for kind, p in (("mass", "m"), ("spring", "k"), ("damper", "b")):
            nodes = f'["n{i}"]' if kind == "mass" else f'["n{i}", "{nxt}"]'
            lines += ["", "[[element]]", f'kind = "{kind}"', f'name = "{p}{i}"',
                      f"nodes = {nodes}"]
    lines += ["", "[solve]", f'outputs = ["x_m{n}"]', ""]
    return "\n".join(lines)


def _chain(tmp_path, n, numeric=False):
    path = tmp_path / f"chain{n}{'n' if numeric else ''}.toml"
    path.write_text(chain_toml(n, numeric))
    return load_problem(path)


# --- what no page can set is decided before it is printed --------------------

def test_no_page_sets_a_sum_of_more_than_max_set_terms_terms():
    # the narrowest term there is (one thin glyph with its sign), packed into
    # full text-width lines without the bound, already needs more lines
    pieces = [("+", "l", None)] * (MAX_SET_TERMS + 1)
    assert len(fit_pieces(pieces, TEXT_WIDTH)) > MAX_LINES


def test_a_coefficient_past_the_bound_is_too_long_without_being_printed():
    x = sympy.symbols(f"x0:{MAX_SET_TERMS + 1}")
    big = sympy.Add(*x)
    assert term_list_latex([(big, "v")], 400) is None
    assert term_list_latex([(TooLong(10 ** 6), "v")], 400) is None
    assert ode_lines({"output": "v", "lhs": [sympy.Integer(1), TooLong(10 ** 6)],
                      "rhs": {"F": [sympy.Integer(1)]}}) == [f"&{TOO_LONG}"]
    lines = transfer_lines({"output": "v", "input": "F", "num": [sympy.Integer(3)],
                            "den": [sympy.Integer(1), TooLong(10 ** 6)]})
    assert lines[1].startswith("N(s) &= 3")
    assert lines[2] == f"\\Delta(s) &= {TOO_LONG}"
    # a short one prints as before
    assert term_list_latex([(sympy.Integer(5), "v")], 400) == ["5 v"]


def test_coefficients_past_a_limit_are_not_built(tmp_path):
    sol = solve(_chain(tmp_path, 6))
    ode = next(iter(sol.outputs.values())).analysis.ode
    counts = term_counts(ode.lhs_poly)
    assert max(counts) > MAX_SET_TERMS          # the chain of 6 has a coefficient of 610
    full = coefficients(ode.system, ode.lhs_poly)
    cut = coefficients(ode.system, ode.lhs_poly, limit=MAX_SET_TERMS)
    assert [len(sympy.Add.make_args(c)) if c != 0 else 0 for c in full] == counts
    for c, k, n in zip(cut, full, counts):
        assert (c is None) == (n > MAX_SET_TERMS)
        if c is not None:
            assert c == k


def test_a_sheet_is_the_same_with_and_without_the_bound(tmp_path, monkeypatch):
    """A chain of 6 masses has a coefficient of 610 terms: its sheet, printed
    the long way (every coefficient built, factored and measured), is the
    same as with the coefficient skipped."""
    sol = solve(_chain(tmp_path, 6, numeric=True))
    fast_md = render_markdown(sol, None)[None]
    fast_tex = render_latex(sol)
    assert TOO_LONG in fast_md
    monkeypatch.setattr(pagefit, "MAX_SET_TERMS", 10 ** 9)
    monkeypatch.setattr(sheet, "MAX_SET_TERMS", 10 ** 9)
    assert render_markdown(sol, None)[None] == fast_md
    assert render_latex(sol) == fast_tex


# --- roots of a high-degree characteristic polynomial -------------------------

def test_roots_past_the_factored_degree_are_found_to_30_digits():
    """Past MAX_FACTORED_DEGREE the polynomial is not factored: real roots
    spread over decades (as an RC ladder's) still come out to 30 digits,
    a double root with its multiplicity."""
    from symdyn.solution.roots import MAX_FACTORED_DEGREE, char_roots
    s = sympy.Symbol("s")
    wanted = [sympy.Rational(k * k, 40) for k in range(1, MAX_FACTORED_DEGREE + 6)]
    p = sympy.expand((s + wanted[0]) * sympy.Mul(*[s + r for r in wanted]))
    coeffs = [p.coeff(s, k) for k in range(sympy.degree(p, s) + 1)]
    roots = char_roots(coeffs)
    assert not roots.pairs
    got = sorted(roots.real, key=lambda x: -x[0])
    assert len(got) == len(wanted)
    for (r, m), w in zip(got, wanted):
        assert abs(r + w) < sympy.Float(10) ** -28 * max(1, w)
        assert m == (2 if w == wanted[0] else 1)


# --- a numeric elimination's sheet -------------------------------------------

def test_a_numeric_elimination_shows_its_ode_once(tmp_path, monkeypatch):
    """Past MAX_SHOWN_TERMS (forced here on a chain of 3) the ODE is derived
    in numbers: the sheet shows it once, the same ODE the symbolic route
    gives with the values put in."""
    from symdyn.derivation import analysis
    problem = _chain(tmp_path, 3, numeric=True)
    usual = render_markdown(solve(problem), None)[None]
    assert "and with the given values" in usual
    monkeypatch.setattr(analysis, "MAX_SHOWN_TERMS", 10)
    sol = solve(problem)
    assert sol.analysis.numeric_elimination
    md = render_markdown(sol, None)[None]
    assert "and with the given values" not in md
    assert "put in before the determinants are expanded" in md
    # the ODE shown is the one the usual sheet shows with the given values
    shown = md.split("The input-output equation of")[1].split("$$")[1]
    given = usual.split("and with the given values")[1].split("$$")[1]
    assert shown == given


def test_the_exact_evaluation_of_a_numeric_odes_side():
    from sympy.polys.domains import ZZ
    from sympy.polys.rings import ring
    from symdyn.solution.verify import _exact_at, _ratio
    R, s = ring("s", ZZ)
    z = complex(0.37, 1.13)
    a, b = _exact_at(3 * s ** 2 - 2 * s + 7), _exact_at(s + 5)
    assert abs(complex(float(a[0]), float(a[1])) - (3 * z * z - 2 * z + 7)) < 1e-12
    assert abs(_ratio(a, b) - (3 * z * z - 2 * z + 7) / (z + 5)) < 1e-12
    # a side far past 1e308 still gives its ratio
    big = _exact_at((s + 10 ** 200) ** 2)
    assert abs(_ratio(big, _exact_at(s + 10 ** 200)) - (z + 1e200)) < 1e188
