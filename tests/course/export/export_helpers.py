"""What the export's tests share: a small course (the seed set's problem 1 with its
[variants], and a problem whose title, statement and node are hostile), each
platform's export of it (once per session), and the answers ``symdyn solve
--format json`` gives for a variant, read independently of the exporter.

The expected values come from the JSON result of the command line (another
code path than the exporter's), evaluated here with sympy; problem 1's
formulas are also written by hand in the tests (M v' + b v = F).
"""

from __future__ import annotations

import json
import shutil
import tomllib

import pytest
import sympy as sp

from conftest import EXAMPLES, parse
from symdyn.cli import main

#: problem-file text that must stay text on every platform
ATTACK = (r"<script>alert(1)</script> $\input{/etc/passwd}$ {1:NUMERICAL:=0:0} ]]> "
          r"\(x\) $$y$$ x &amp; y ^^5c `code` [a](javascript:alert(1)) \immediate\write18{id}")
HOSTILE_NODE = "n <b>&{1:NUMERICAL:=9:0}"
SEED, COUNT = 11, 3


def _toml(s):
    return json.dumps(s)            # a JSON string is a TOML basic string


HOSTILE = f"""title = {_toml("Hostile " + ATTACK)}
statement = {_toml("Statement " + ATTACK + " with $M = 5$.")}

[parameters]
M = 5
b = 2
F = 10

[[element]]
kind = "force_source"
name = "F"
nodes = ["g", {_toml(HOSTILE_NODE)}]
input = "step"

[[element]]
kind = "mass"
name = "M"
nodes = [{_toml(HOSTILE_NODE)}]

[[element]]
kind = "damper"
name = "b"
nodes = [{_toml(HOSTILE_NODE)}, "g"]

[solve]
outputs = ["v_M"]
"""


@pytest.fixture(scope="session")
def course(tmp_path_factory):
    """The course folder: problem1.toml (3 variants exported) and hostile.toml."""
    d = tmp_path_factory.mktemp("course")
    shutil.copy(EXAMPLES / "ps3" / "problem1.toml", d / "problem1.toml")
    (d / "hostile.toml").write_text(HOSTILE, encoding="utf-8")
    return d


@pytest.fixture(scope="session")
def exported(course, tmp_path_factory):
    """``exported(platform)``: the folder of that platform's export (made once)."""
    from symdyn.course.export.platforms import export_course
    done = {}

    def get(platform):
        if platform not in done:
            out = tmp_path_factory.mktemp("export") / platform
            export_course(course, platform, out, count=COUNT, seed=SEED)
            done[platform] = out
        return done[platform]
    return get


def solve_json(text, tmp_path, name="variant.toml"):
    """``symdyn solve --format json`` of a problem file's text."""
    src, out = tmp_path / name, tmp_path / (name + ".json")
    src.write_text(text, encoding="utf-8")
    assert main(["solve", str(src), "--format", "json", "-o", str(out), "-q"]) == 0
    return json.loads(out.read_text(encoding="utf-8"))


def values_of(text):
    """The parameters of a problem file's text, by name."""
    return {k: v for k, v in tomllib.loads(text).get("parameters", {}).items()}


def _at(expr, values):
    return float(sp.N(parse(expr).xreplace({sp.Symbol(k): sp.nsimplify(v)
                                            for k, v in values.items()})))


def expected_numbers(result, output, values):
    """``{key: value}`` of the numeric answers of ``output`` from the JSON result:
    the ODE's coefficients over its highest one, the values at 0+, the key figures."""
    o = next(x for x in result["outputs"] if x["variable"] == output)
    lhs = [_at(c, values) for c in o["ode"]["lhs"]]
    n, lead = len(lhs) - 1, lhs[-1]
    out = {f"a{k}": lhs[k] / lead for k in range(n)}
    for u, cs in o["ode"]["rhs"].items():
        for k, c in enumerate(cs):
            v = _at(c, values)
            if v != 0:
                out[f"b{k}_{u}"] = v / lead
    for k, v in enumerate(o["initial_values"]["0+"]):
        out[f"initial{k}"] = _at(v, values)
    kf = o["key_figures"]
    taus = list(kf["time_constants"]) + [1 / (x["zeta"] * x["wn"]) for x in kf["oscillations"]
                                         if x["zeta"] > 0]
    if taus:
        out["tau"] = max(taus)
    for key, field in (("zeta", "zeta"), ("wn", "wn"), ("wd", "wd"), ("final", "final_value"),
                       ("peak_time", "peak_time")):
        if kf[field] is not None:
            out[key] = kf[field]
    if kf["overshoot"] is not None:
        out["overshoot"] = kf["overshoot"]
    elif kf["final_value"] is not None:
        out["overshoot"] = 0.0
    if kf["settling_time"] is not None:
        out["settling_time"] = kf["settling_time"]["value"]
    return out


def close(a, b, rel=1e-6):
    return abs(a - b) <= rel * max(1.0, abs(a), abs(b))
