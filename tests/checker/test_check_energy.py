"""Issue #28 §1: ``check --energy`` checks a student's T, V and D term by term
and names the element whose energy is wrong. The right energies are written
here by hand from the seed's table (1/2 M v^2, 1/2 k x^2, 1/2 b v^2)."""

from pathlib import Path

import pytest

from symdyn.checker.energy import check_energy, read_energies
from symdyn.cli import main
from symdyn.errors import ExpressionError, RouteError
from symdyn.model.problem import load_problem

EX = Path(__file__).resolve().parents[2] / "examples"
NISE = load_problem(EX / "mechanical/nise_2dof.toml")

#: the right terms of Nise's 2-DOF system, by element, in the node coordinates
TERMS = {
    "T": {"M1": "1/2*M1*x_1'^2", "M2": "1/2*M2*x_2'^2"},
    "V": {"K1": "1/2*K1*x_1^2", "K2": "1/2*K2*(x_1 - x_2)^2", "K3": "1/2*K3*x_2^2"},
    "D": {"fv1": "1/2*fv1*x_1'^2", "fv3": "1/2*fv3*(x_1' - x_2')^2", "fv2": "1/2*fv2*x_2'^2"},
}


def _answer(parts):
    return "; ".join(f"{k} = {' + '.join(v.values()) or '0'}" for k, v in parts.items())


def test_right_answers_in_coordinates_and_in_element_variables():
    assert check_energy(NISE, _answer(TERMS)).correct
    own = "T = 1/2*M1*v_M1^2 + 1/2*M2*v_M2^2; V = 1/2*K1*x_K1^2 + 1/2*K2*x_K2^2 + " \
          "1/2*K3*x_K3^2\nD = 1/2*fv1*v_fv1^2 + 1/2*fv3*v_fv3^2 + 1/2*fv2*v_fv2^2"
    assert check_energy(NISE, own).correct


def test_a_partial_answer_checks_what_it_gives():
    assert check_energy(NISE, _answer({"T": TERMS["T"]})).correct
    assert check_energy(NISE, "V = " + " + ".join(TERMS["V"].values())).correct


@pytest.mark.parametrize("part, element", [(p, e) for p in TERMS for e in TERMS[p]])
def test_each_missing_term_names_its_element(part, element):
    terms = {p: dict(v) for p, v in TERMS.items()}
    del terms[part][element]
    v = check_energy(NISE, _answer(terms))
    assert not v.correct and len(v.findings) == 1
    f = v.findings[0]
    assert f.kind == "missing_term" and f.term == element and element in f.message
    assert "missing" in f.message


@pytest.mark.parametrize("part, element", [(p, e) for p in TERMS for e in TERMS[p]])
def test_each_wrong_coefficient_names_its_element(part, element):
    terms = {p: dict(v) for p, v in TERMS.items()}
    terms[part][element] = terms[part][element].replace("1/2*", "")   # the 1/2 forgotten
    v = check_energy(NISE, _answer(terms))
    assert [f.term for f in v.findings] == [element]
    assert v.findings[0].kind == "coefficient" and "wrong coefficient" in v.findings[0].message


def test_wrong_mass_and_wrong_form_and_wrong_place():
    v = check_energy(NISE, "T = 1/2*M2*x_1'^2 + 1/2*M2*x_2'^2")
    assert [f.term for f in v.findings] == ["M1"]
    v = check_energy(NISE, "V = 1/2*K1*x_1^2 + 1/2*K2*(x_1 + x_2)^2 + 1/2*K3*x_2^2")
    f = v.findings[0]
    assert f.term == "K2" and f.kind == "energy_term" and "(x_1 - x_2)" in f.message
    v = check_energy(NISE, "T = 1/2*M1*x_1'^2 + 1/2*M2*x_2'^2 + 1/2*K3*x_2^2")
    f = v.findings[0]
    assert f.term == "K3" and "belongs in V" in f.message


def test_numbers_for_the_symbols():
    p = load_problem(EX / "routes/energy_two_mass_chain.toml")     # M1 = 1, M2 = 2, k1 = 4 ...
    assert check_energy(p, "T = 1/2*x_1'^2 + x_2'^2; V = 2*x_1^2 + (x_1 - x_2)^2; "
                           "D = 1/2*x_2'^2").correct
    v = check_energy(p, "V = 2*x_1^2 + 2*(x_1 - x_2)^2")
    assert [f.term for f in v.findings] == ["k2"]


@pytest.mark.parametrize("text", ["W = 1", "T = ", "T = 1/2*M1*x_1'^2 +", "T = 1; T = 2",
                                  "T = 1/2*M1*q^2", "", "T = __import__('os')"])
def test_unreadable_answers(text):
    with pytest.raises(ExpressionError):
        check_energy(NISE, text)


def test_command_line_exit_codes(capsys):
    f = str(EX / "mechanical/nise_2dof.toml")
    assert main(["check", f, "--energy", _answer(TERMS)]) == 0
    assert capsys.readouterr().out.strip() == "correct"
    assert main(["check", f, "--energy", "V = 1/2*K1*x_1^2 + 1/2*K3*x_2^2"]) == 1
    assert "K2" in capsys.readouterr().out
    assert main(["check", f, "--energy", "Q = 1"]) == 2
    assert main(["check", f, "--energy", "V = 1/2*K1*x_1^2", "--format", "json"]) == 1
    out = capsys.readouterr().out
    assert out.count('"missing_term"') == 2 and "K2" in out and "K3" in out


def test_a_thermal_network_is_refused():
    p = load_problem(EX / "domains/thermal_wall.toml")
    with pytest.raises(RouteError, match="thermal"):
        check_energy(p, "T = 0")


def test_read_energies_splits_the_parts():
    assert read_energies("T = a; V = b\nD = c") == {"T": "a", "V": "b", "D": "c"}


GEAR = load_problem(Path(__file__).resolve().parents[2] / "tests/data/routes/gear_pair.toml")


@pytest.mark.parametrize("answer, element", [
    # theta_2 = -(n1/n2) theta_1 behind the gears: J2's energy is J2 (n1/n2)^2 theta_1'^2/2
    ("T = J1*theta_1'^2/2 + J2*theta_1'^2/2", "J2"),       # the ratio forgotten
    ("T = J1*theta_1'^2/2 + J2*Omega_J2^2", "J2"),          # the 1/2 forgotten
    ("T = J1*theta_1'^2 + J2*Omega_J2^2/2", "J1"),
    ("D = B1*Omega_J1^2/2 + B2*Omega_J1^2/2", "B2"),
])
def test_one_coordinate_names_the_element_whose_coefficient_is_wrong(answer, element):
    """With one coordinate every term of T has the same form, theta_1'^2: the
    finding names the element whose own parameter the difference holds."""
    v = check_energy(GEAR, answer)
    assert [f.term for f in v.findings] == [element], v.text()
    assert v.findings[0].kind == "coefficient"


def test_the_gear_pair_s_energies_by_hand_are_right():
    n = "n1^2/n2^2"
    assert check_energy(GEAR, f"T = J1*theta_1'^2/2 + J2*{n}*theta_1'^2/2; "
                              f"V = K2*{n}*theta_1^2/2; "
                              f"D = B1*theta_1'^2/2 + B2*{n}*theta_1'^2/2").correct
