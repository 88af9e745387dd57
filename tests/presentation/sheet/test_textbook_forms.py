"""Issue #13 §3: textbook forms. Decimals the author typed stay decimals;
a response reads as final value plus transient, grouped."""

from pathlib import Path

import pytest
import sympy

from symdyn.model.elements import t
from symdyn.model.problem import load_problem
from symdyn.presentation.text.response_terms import textbook_terms
from symdyn.presentation.text.latex import latex
from symdyn.presentation.writers.render import render_markdown
from symdyn.solution.solve import solve

EX = Path(__file__).resolve().parents[3] / "examples"


def test_typed_decimals_stay_decimals(tmp_path):
    text = (EX / "ps3/problem1.toml").read_text().replace("M = 5", "M = 0.5") \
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
    md = render_markdown(solve(load_problem(EX / "domains/rc_parallel.toml")), None)[None]
    assert load_problem(EX / "domains/rc_parallel.toml").decimals == {}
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
    md = render_markdown(solve(load_problem(EX / "mechanical/shock_absorber.toml")), None)[None]
    assert r"$-1 \pm 2\ j$ ($\omega_n = 2.236$ rad/s, $\zeta = 0.4472$)" in md
    md = render_markdown(solve(load_problem(EX / "ps3/problem4.toml")), None)[None]
    assert r"($\tau = 0.2222$ s)" in md


def test_a_sinusoidal_steady_state_in_amplitude_phase_form():
    """3 cos 2t + 4 sin 2t = 5 sin(2t + phi), phi = atan2(3, 4) = 0.6435 (by hand)."""
    from symdyn.presentation.text.latex import response_lines
    y = 2 + 3 * sympy.cos(2 * t) + 4 * sympy.sin(2 * t) + sympy.exp(-t)
    line, = response_lines(y)
    assert r"5 \sin{\left(2 t + 0.6435 \right)}" in line and line.startswith("2 + ")
    terms = textbook_terms(y)
    for x in (0.3, 1.7):
        assert abs(float(sympy.Add(*terms).subs(t, x)) - float(y.subs(t, x))) < 1e-12


def test_surds_are_printed_as_decimals_when_shorter():
    """Cantilever: omega_d = sqrt(239) = 15.46 rad/s (by hand from k/m); the
    exact constants hold sqrt(239)/11472, longer than their decimals."""
    from symdyn.presentation.sheet.content import _surds
    md = render_markdown(solve(load_problem(EX / "mechanical/cantilever_beam.toml")), None)[None]
    resp = md.split("**Response**")[1].split("$$")[1]
    assert r"\sqrt{239}" not in resp and "15.46 t" in resp
    assert "in decimals" in md.split("**Response**")[1].split("$$")[0]
    assert _surds(5 - 5 * sympy.exp(-2 * t / 5)) == {"decimal": None, "decimal_only": False}
