"""Bad input: every fault reported at once with where it is, clean exits,
no partial files, nothing evaluated, and fuzzing that never crashes."""

import re
import string
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from symdyn.cli import main
from symdyn.errors import ProblemError, ProblemErrors, SymdynError
from symdyn.model.problem import load_problem, problem_from_dict
from symdyn.solution.solve import solve

ROOT = Path(__file__).resolve().parents[2]
GOOD = (ROOT / "examples" / "ps3/problem1.toml").read_text()


def _write(tmp_path, text, name="p.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_every_fault_is_reported_at_once(tmp_path):
    text = """title = "bad"
[parameters]
M = -5
b = 2

[[element]]
kind = "masss"
name = "M"
nodes = ["1"]

[[element]]
kind = "damper"
name = "b"
nodes = ["1", "g", "3"]

[[element]]
kind = "spring"
name = "b"
nodes = ["1", "g"]

[[element]]
kind = "force_source"
name = "2F"
nodes = ["g", "1"]

[[element]]
kind = "force_source"
name = "F"
nodes = ["g", "1"]
input = "stpe"

[solve]
outputs = ["v_Q"]
"""
    with pytest.raises(ProblemErrors) as info:
        load_problem(_write(tmp_path, text))
    msg = str(info.value)
    assert "p.toml:7: element M: key kind: unknown kind 'masss'" in msg
    assert "did you mean 'mass'" in msg
    assert "takes 2 nodes, not 3" in msg
    assert "used twice" in msg
    assert "'2F' is not an identifier" in msg
    assert "unknown input 'stpe'" in msg and "did you mean 'step'" in msg
    assert "the output 'v_Q' names nothing" in msg
    assert len(info.value.errors) >= 6


def test_toml_syntax_error_names_the_line(tmp_path):
    with pytest.raises(ProblemError, match=r"p\.toml:3: TOML syntax error"):
        load_problem(_write(tmp_path, 'title = "x"\n\nM = = 3\n'))


@pytest.mark.parametrize("value, words", [
    ("-2", "must be positive"), ("0", "must be positive"), ('"1/0"', "cannot read"),
    ("inf", "not finite"), ("nan", "not finite"), ('"9**9**9**9"', "cannot read"),
    ('"__import__(\'os\')"', "cannot read"), ("true", "expected a number"),
])
def test_bad_values(tmp_path, value, words):
    text = GOOD.replace("M = 5", f"M = {value}")
    with pytest.raises(ProblemError, match=re.escape(words)):
        load_problem(_write(tmp_path, text))


def test_unknown_keys_and_sections(tmp_path):
    text = GOOD.replace("[solve]", "[solv]")
    with pytest.raises(ProblemError, match=r"unknown key 'solv'.*did you mean 'solve'"):
        load_problem(_write(tmp_path, text))
    text = GOOD.replace('input = "step"', 'inptu = "step"')
    with pytest.raises(ProblemError, match=r"element F: key inptu: unknown key"):
        load_problem(_write(tmp_path, text))


def test_element_joining_two_domains(tmp_path):
    with pytest.raises(ProblemError, match=r"node '1' is a electrical node here but a "
                                           r"translational node"):
        problem_from_dict({"title": "x", "element": [
            {"kind": "mass", "name": "M", "nodes": ["1"]},
            {"kind": "resistor", "name": "R", "nodes": ["1", "g"]}],
            "solve": {"outputs": ["v_M"]}})


def test_cli_exit_codes_and_no_partial_file(tmp_path, capsys):
    good = _write(tmp_path, GOOD, "good.toml")
    bad = _write(tmp_path, GOOD.replace('kind = "mass"', 'kind = "mas"'), "bad.toml")
    out = tmp_path / "sheet.md"
    assert main(["solve", str(good), "-o", str(out)]) == 0
    before = out.read_bytes()
    assert main(["solve", str(bad), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "bad.toml" in err and "unknown kind 'mas'" in err and "Traceback" not in err
    assert out.read_bytes() == before            # never overwritten by a failed run
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".sheet")]
    with pytest.raises(SystemExit) as exc:
        main(["solve"])
    assert exc.value.code == 2
    assert main(["solve", str(tmp_path / "missing.toml"), "--format", "json"]) == 1


def test_debug_shows_the_traceback(tmp_path, capsys):
    bad = _write(tmp_path, GOOD.replace('kind = "mass"', 'kind = "mas"'))
    assert main(["--debug", "solve", str(bad), "--format", "json"]) == 1
    assert "Traceback" in capsys.readouterr().err


def test_the_package_never_evaluates_text():
    """No eval/exec, and sympify/parse_expr nowhere in the package."""
    for path in (ROOT / "symdyn").rglob("*.py"):
        src = path.read_text()
        code = re.sub(r'"""(.|\n)*?"""', "", src)
        code = re.sub(r"#.*", "", code)
        for word in ("eval(", "exec(", "sympify(", "parse_expr(", "__import__("):
            hits = [ln for ln in code.splitlines() if word in ln
                    and "literal_eval" not in ln and "evaluate" not in ln.split(word)[0][-9:]]
            assert not hits, f"{path.name}: {word} in {hits}"


def test_too_many_elements_is_refused():
    els = [{"kind": "damper", "name": f"b{i}", "nodes": ["1", "g"]} for i in range(500)]
    with pytest.raises(ProblemError, match="limit"):
        problem_from_dict({"title": "x", "element": els, "solve": {"outputs": []}})


# -- fuzzing ---------------------------------------------------------------

KINDS = ["mass", "spring", "damper", "force_source", "velocity_source", "inertia",
         "capacitor", "resistor", "inductor", "voltage_source", "lever", "transformer",
         "gyrator", "bogus"]
values = st.one_of(st.integers(-3, 9), st.floats(allow_nan=True), st.booleans(),
                   st.text(alphabet="0123456789+-*/^()abkMtxsinexp. ", max_size=12),
                   st.lists(st.integers(0, 3), max_size=3))


@st.composite
def raw_problems(draw):
    nodes = st.sampled_from(["g", "1", "2", "3", "0"])
    els = []
    for i in range(draw(st.integers(0, 5))):
        el = {"kind": draw(st.sampled_from(KINDS)), "name": draw(st.sampled_from(
            ["M", "K", "b", "F", "V", f"e{i}", "1x", "L"])),
              "nodes": draw(st.lists(nodes, min_size=0, max_size=4))}
        if draw(st.booleans()):
            el[draw(st.sampled_from(["value", "input", "amplitude", "modulus", "l1", "l2",
                                     "frequency", "junk"]))] = draw(values)
        els.append(el)
    params = draw(st.dictionaries(st.sampled_from(["M", "K", "b", "F", "x", "9"]), values,
                                  max_size=4))
    outs = draw(st.lists(st.sampled_from(["v_M", "F_K", "x_M", "i_L", "nope"]), max_size=2))
    data = {"title": "fuzz", "parameters": params, "element": els, "solve": {"outputs": outs}}
    if draw(st.booleans()):
        data["initial"] = {draw(st.sampled_from(["v_M", "x_M", "F_K", "q"])): draw(values)}
    return data


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(raw_problems())
def test_fuzzed_problems_end_in_a_result_or_a_clean_error(data):
    try:
        sol = solve(problem_from_dict(data), verify=True)
    except SymdynError as exc:
        assert str(exc) and all(line.strip() for line in str(exc).splitlines())
        return
    # a result: the order is the number of states, and every output asked
    # for is solved (with a response or a stated reason why not)
    assert sol.order == len(sol.state_variables)
    for name in data["solve"]["outputs"]:
        out = sol.output(name)
        assert out.response is not None or out.response_symbolic is not None or out.note or \
            not sol.problem.values


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.binary(max_size=200) | st.text(alphabet=string.printable, max_size=200))
def test_fuzzed_bytes_end_in_a_clean_error(tmp_path_factory, blob):
    p = tmp_path_factory.mktemp("fz") / "f.toml"
    p.write_bytes(blob if isinstance(blob, bytes) else blob.encode())
    try:
        load_problem(p)
    except SymdynError as exc:
        assert "f.toml" in str(exc)


def test_cli_leaves_the_garbage_collector_as_it_found_it(tmp_path):
    """The command line freezes the imported modules out of the collector's
    sight; called in-process (as here) it must unfreeze them, even after an
    error, and never switch the collector off."""
    import gc

    from symdyn.cli import main
    root = Path(__file__).resolve().parents[2]
    assert gc.isenabled() and gc.get_freeze_count() == 0
    assert main(["solve", str(root / "examples" / "ps3/problem1.toml"), "--format", "json",
                 "-o", str(tmp_path / "a.json")]) == 0
    assert gc.isenabled() and gc.get_freeze_count() == 0
    assert main(["solve", str(tmp_path / "missing.toml")]) == 1
    assert gc.isenabled() and gc.get_freeze_count() == 0
