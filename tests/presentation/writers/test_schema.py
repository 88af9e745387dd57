"""Issue #21: the JSON Schema of problem files agrees with the reader: every
example is valid under both, and each bad file below is refused by both."""

import copy
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import jsonschema
import pytest

from symdyn.errors import ProblemError
from symdyn.model.domains import KINDS
from symdyn.model.problem import SOLVE_KEYS, TOP_KEYS, problem_from_dict
from symdyn.presentation.writers.problem_schema import problem_schema
from symdyn.model.twoports import TWO_PORTS

EX = Path(__file__).resolve().parents[3] / "examples"
SCHEMA = problem_schema()
VALIDATOR = jsonschema.Draft202012Validator(SCHEMA)


def test_the_schema_is_a_schema_and_the_command_prints_it():
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    out = subprocess.run([sys.executable, "-m", "symdyn", "schema"], capture_output=True,
                         text=True, check=True).stdout
    assert json.loads(out) == SCHEMA


def test_the_schema_knows_the_readers_keys_and_kinds():
    assert set(SCHEMA["properties"]) == set(TOP_KEYS)
    assert set(SCHEMA["properties"]["solve"]["properties"]) == set(SOLVE_KEYS)
    kinds = SCHEMA["properties"]["element"]["items"]["properties"]["kind"]["enum"]
    assert set(kinds) == set(KINDS) | set(TWO_PORTS)


@pytest.mark.parametrize("path", sorted(p for p in EX.glob("*/*.toml")
                                         if p.parent.name not in ("invalid", "course")
                                         and p.name != "index.toml"), ids=lambda p: p.stem)
def test_every_example_is_valid(path):
    data = tomllib.loads(path.read_text())
    assert not list(VALIDATOR.iter_errors(data))


BASE = tomllib.loads((EX / "ps3/problem1.toml").read_text())


def _bad(change):
    d = copy.deepcopy(BASE)
    change(d)
    return d


BAD = {
    "unknown top-level key": lambda d: d.update(outputs=["v_M"]),
    "unknown element key": lambda d: d["element"][1].update(mass=5),
    "unknown kind": lambda d: d["element"][2].update(kind="dashpot"),
    "no kind": lambda d: d["element"][2].pop("kind"),
    "no nodes": lambda d: d["element"][2].pop("nodes"),
    "three nodes on a damper": lambda d: d["element"][2].update(nodes=["1", "2", "g"]),
    "unknown input": lambda d: d["element"][0].update(input="stpe"),
    "a name that is no identifier": lambda d: d["element"][1].update(name="2M"),
    "unknown [solve] key": lambda d: d["solve"].update(output=["v_M"]),
    "no elements": lambda d: d.update(element=[]),
    "a parameter that is no name": lambda d: d["parameters"].update({"2x": 1}),
    "a title that is no text": lambda d: d.update(title=3),
    "notes that are no text": lambda d: d.update(notes=["a"]),
}


@pytest.mark.parametrize("what", sorted(BAD))
def test_a_bad_file_is_refused_by_both(what):
    data = _bad(BAD[what])
    assert list(VALIDATOR.iter_errors(data)), f"the schema accepts: {what}"
    with pytest.raises(ProblemError):
        problem_from_dict(data)
