"""Issue #19 group 3: hostile numbers and expressions end quickly in a
one-line refusal naming the key (never an internal error or a hang)."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from symdyn.errors import SymdynError
from symdyn.model.problem import problem_from_dict

ROOT = Path(__file__).resolve().parents[2]


def _msd(params=None, source=None, solve=None):
    src = {"kind": "force_source", "name": "F", "nodes": ["g", "1"], "input": "step"}
    src.update(source or {})
    return {"title": "hostile", "parameters": {"M": 1, "b": 2, "k": 4, "F": 1, **(params or {})},
            "element": [src, {"kind": "mass", "name": "M", "nodes": ["1"]},
                        {"kind": "spring", "name": "k", "nodes": ["1", "g"]},
                        {"kind": "damper", "name": "b", "nodes": ["1", "g"]}],
            "solve": {"outputs": ["x_M"], **(solve or {})}}


@pytest.mark.parametrize("change, key", [
    ({"params": {"M": "5e-324"}}, "M"),
    ({"params": {"M": "(3/7)**1000"}}, "M"),
    ({"params": {"b": "exp(1000)"}}, "b"),
    ({"params": {"F": "1e308"}}, "F"),
    ({"source": {"input": "sin", "frequency": "1e100"}}, "frequency"),
    ({"source": {"input": "exp", "rate": "-1e308"}}, "rate"),
    ({"solve": {"t_end": 0}}, "t_end"),
    ({"solve": {"t_end": "-1"}}, "t_end"),
    ({"solve": {"t_end": "r"}, "params": {"r": "r"}}, "t_end"),
])
def test_out_of_range_numbers_are_refused_naming_the_key(change, key):
    with pytest.raises(SymdynError) as info:
        problem_from_dict(_msd(**change))
    assert key in str(info.value) and "internal error" not in str(info.value)


@pytest.mark.parametrize("expression", ["exp(exp(exp(t)))", "t**1000", "t**1000*exp(-t)",
                                        " + ".join(f"sin({k}*t)" for k in range(1, 41))])
def test_inputs_the_solver_cannot_handle_are_refused_quickly(expression):
    start = time.monotonic()
    with pytest.raises(SymdynError) as info:
        problem_from_dict(_msd(source={"input": "expression", "expression": expression}))
    assert time.monotonic() - start < 5
    assert "expression" in str(info.value)


def _run(*args, timeout=60):
    start = time.monotonic()
    out = subprocess.run([sys.executable, "-m", "symdyn", *args], capture_output=True,
                         text=True, timeout=timeout)
    return out, time.monotonic() - start


@pytest.mark.parametrize("answer", ["--response", "(M+b+F)^100", "--ode",
                                    "exp(exp(exp(100)))*x_M'' + b*x_M' + k*x_M = F",
                                    "--ode", "(M+b+1)^300*x_M'' + b*x_M' + k*x_M = F"][1::2])
def test_hostile_answers_are_decided_within_a_budget(tmp_path, answer):
    problem = ROOT / "examples" / "ps3/problem1.toml"
    flag = "--response" if answer.startswith("(M+b+F)") else "--ode"
    out, took = _run("check", str(problem), "--output", "v_M", flag, answer)
    assert took < 30, took
    assert out.returncode in (1, 2)
    assert "Traceback" not in out.stderr and "internal error" not in out.stderr


def test_many_parameters_load_in_linear_time(tmp_path):
    lines = ['title = "many"', "", "[parameters]"]
    lines += [f"p{i} = {i + 1}" for i in range(3000)]
    lines += ["p3000 = 1"] + [f'q{i} = "q{i - 1} + 1"' if i else "q0 = 1" for i in range(1000)]
    lines += ["M = 1", "b = 2", "F = 1", "", "[[element]]", 'kind = "force_source"',
              'name = "F"', 'nodes = ["g", "1"]', "", "[[element]]", 'kind = "mass"',
              'name = "M"', 'nodes = ["1"]', "", "[[element]]", 'kind = "damper"', 'name = "b"',
              'nodes = ["1", "g"]', "", "[solve]", 'outputs = ["v_M"]']
    path = tmp_path / "many.toml"
    path.write_text("\n".join(lines) + "\n")
    out, took = _run("solve", str(path), "--format", "json", timeout=120)
    assert out.returncode == 0, out.stderr
    assert took < 30, took
