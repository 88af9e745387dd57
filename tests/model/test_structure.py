"""Issue #33: a file whose faults are all of its structure is refused before
sympy is imported (symdyn.model.structure), in the same words as the whole
reader's, and every other file still gets every fault at once."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from symdyn.errors import ProblemError
from symdyn.model import problem as problem_module
from symdyn.model.structure import TWO_PORT_KINDS, check_structure
from symdyn.model.twoports import TWO_PORTS

ROOT = Path(__file__).resolve().parents[2]

BAD = 'title = "bad"\n[[element]]\nkind = "sprung"\nname = "K"\nnodes = ["a"]\n'


def _full_reader_message(data, text=None):
    """The message of the problem reader alone (no structural pass before it)."""
    with pytest.raises(ProblemError) as info:
        problem_module._ProblemReader(data, file="p.toml", text=text).build()
    return str(info.value)


def _structure_message(data, text=None):
    with pytest.raises(ProblemError) as info:
        check_structure(data, file="p.toml", text=text)
    return str(info.value)


STRUCTURAL = {
    "unknown kind": {"title": "x", "element": [{"kind": "sprung", "name": "K",
                                                "nodes": ["1", "g"]}]},
    "no kind": {"element": [{"type": "damper", "name": "b", "nodes": ["1", "g"]}]},
    "no name": {"element": [{"kind": "mass", "nodes": ["1"]}]},
    "not an identifier": {"element": [{"kind": "mass", "name": "2M", "nodes": ["1"]}]},
    "t is time": {"element": [{"kind": "mass", "name": "t", "nodes": ["1"]}]},
    "used twice": {"element": [{"kind": "dashpot", "name": "b", "nodes": ["1", "g"]},
                               {"kind": "damper", "name": "b", "nodes": ["1", "g", "2"]}]},
    "nodes": {"element": [{"kind": "sprung", "name": "K", "nodes": ["1", "g"]},
                          {"kind": "mass", "name": "M", "nodes": "1"},
                          {"kind": "spring", "name": "k", "nodes": ["g:translational", "1"]},
                          {"kind": "lever", "name": "L", "nodes": ["1", "g"]},
                          {"kind": "damper", "name": "c"}]},
    "top keys": {"titel": "x", "statement": 3, "element": [{"kind": "mas", "name": "M",
                                                           "nodes": ["1"]}],
                 "solve": {"output": ["v_M"]}, "initial": 5},
    "no elements": {"title": "x"},
    "not tables": {"element": [1, 2], "parameters": 3},
    "many faults": {"element": [{"kind": "sprung", "name": f"K{i}", "nodes": ["1", "g"]}
                                for i in range(60)]},
}


@pytest.mark.parametrize("case", sorted(STRUCTURAL))
def test_a_structural_fault_reads_as_the_whole_reader_says_it(case):
    data = STRUCTURAL[case]
    assert _structure_message(data) == _full_reader_message(data)


def test_lines_are_found_as_the_whole_reader_finds_them(tmp_path):
    import tomllib
    text = BAD + '\n[[element]]\nkind = "mass"\nname = "M"\nnodes = ["1", "2", "3"]\n'
    data = tomllib.loads(text)
    msg = _structure_message(data, text)
    assert msg == _full_reader_message(data, text)
    assert "p.toml:3: element K: key kind: unknown kind 'sprung'" in msg
    assert "p.toml:10: element M: key nodes: a mass takes 1 or 2 nodes, not 3" in msg


def test_a_file_with_values_to_read_goes_to_the_whole_reader():
    """Values (here a parameter that cannot be read) need sympy: the structural
    pass leaves the file to the reader, which lists both faults at once."""
    data = {"parameters": {"M": "5 +"}, "element": [{"kind": "sprung", "name": "K",
                                                     "nodes": ["1", "g"]}]}
    assert check_structure(data, file="p.toml") is None
    with pytest.raises(ProblemError) as info:
        problem_module.problem_from_dict(data, file="p.toml")
    assert "cannot read '5 +'" in str(info.value) and "unknown kind 'sprung'" in str(info.value)


def test_a_right_structure_passes():
    data = {"parameters": {"M": 5}, "element": [{"kind": "mass", "name": "M",
                                                 "nodes": ["1"]}]}
    assert check_structure(data) is None


def test_the_two_port_kinds_are_the_two_ports():
    assert TWO_PORT_KINDS == tuple(TWO_PORTS)


def test_a_structurally_bad_file_is_refused_without_sympy(tmp_path):
    """The command line's bad-input error does not import sympy (issue #33: it
    costs ten times the interpreter's start)."""
    bad = tmp_path / "bad.toml"
    bad.write_text(BAD)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    for command in ("solve", "check"):
        extra = ["--order", "1"] if command == "check" else []
        done = subprocess.run([sys.executable, "-X", "importtime", "-m", "symdyn", command,
                               str(bad), *extra], capture_output=True, text=True, env=env,
                              cwd=tmp_path, timeout=120)
        assert done.returncode == (1 if command == "solve" else 2), done.stderr
        assert "element K: key kind: unknown kind 'sprung' (did you mean 'spring'?)" in done.stderr
        imported = {line.rsplit("|", 1)[-1].strip() for line in done.stderr.splitlines()
                    if line.startswith("import time:")}
        assert "sympy" not in imported and "networkx" not in imported, command
