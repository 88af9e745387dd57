"""Issue #13 §3: textbook forms. Decimals the author typed stay decimals;
a response reads as final value plus transient, grouped."""

from pathlib import Path

import pytest
import sympy

from symdyn.model.elements import t
from symdyn.model.problem import load_problem
from symdyn.presentation.forms import textbook_terms
from symdyn.presentation.latex import latex
from symdyn.presentation.render import render_markdown
from symdyn.solution.solve import solve

EX = Path(__file__).resolve().parent.parent / "examples"


def test_typed_decimals_stay_decimals(tmp_path):
    text = (EX / "ps3_problem1.toml").read_text().replace("M = 5", "M = 0.5") \
        .replace("b = 2", 'b = "0.25"')
    p = tmp_path / "p.toml"
    p.write_text(text)
    problem = load_problem(p)
    assert problem.decimals == {"M": "0.5", "b": "0.25"}
    md = render_markdown(solve(problem), None)[None]
    assert "| $M$ | $0.5$ |" in md and "| $b$ | $0.25$ |" in md
    # by hand: 0.5 v' + 0.25 v = 10 -> v = 40 (1 - e^{-0.5 t})
    assert "e^{- 0.5 t}" in md and r"\frac{t}{2}}" not in md.split("**Response**")[1]


def test_fractions_stay_fractions_when_typed_as_fractions():
    md = render_markdown(solve(load_problem(EX / "rc_parallel.toml")), None)[None]
    assert load_problem(EX / "rc_parallel.toml").decimals == {}
    assert r"\frac{1}{2}" in md


@pytest.mark.parametrize("y, want", [
    (5 - 5 * sympy.exp(-2 * t / 5), r"5 \left(1 - e^{- \frac{2 t}{5}}\right)"),
    (sympy.Symbol("F") / sympy.Symbol("b") * (1 - sympy.exp(-sympy.Symbol("b") * t
                                                              / sympy.Symbol("M"))),
     r"\frac{F}{b} \left(1 - e^{- \frac{b t}{M}}\right)"),
])
def test_a_final_value_and_its_one_transient_are_grouped(y, want):
    terms = textbook_terms(sympy.expand(y))
    assert len(terms) == 1 and latex(terms[0]) == want
    assert sympy.simplify(terms[0] - y) == 0


def test_an_oscillation_is_grouped_under_its_exponential():
    # 0.2 - e^{-t}(0.2 cos 2t + 0.1 sin 2t), the example
    y = sympy.Rational(1, 5) - sympy.exp(-t) * (sympy.cos(2 * t) / 5 + sympy.sin(2 * t) / 10)
    terms = textbook_terms(sympy.expand(y))
    assert terms[0] == sympy.Rational(1, 5) and len(terms) == 2
    assert terms[1].could_extract_minus_sign()
    assert sympy.simplify(sympy.Add(*terms) - y) == 0


def test_poles_are_listed_with_their_meaning():
    """Shock absorber m = 1, b = 2, k = 5: poles -1 +- 2j, so omega_n = sqrt(5)
    = 2.236 rad/s and zeta = 1/sqrt(5) = 0.4472 (by hand); PS3 problem 4:
    the pole -9/2 is a time constant of 2/9 = 0.2222 s."""
    md = render_markdown(solve(load_problem(EX / "shock_absorber.toml")), None)[None]
    assert r"$-1 \pm 2\ j$ ($\omega_n = 2.236$ rad/s, $\zeta = 0.4472$)" in md
    md = render_markdown(solve(load_problem(EX / "ps3_problem4.toml")), None)[None]
    assert r"($\tau = 0.2222$ s)" in md
