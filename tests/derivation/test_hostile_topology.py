"""Hostile input (issue #19, group 5): topology the engine used to accept
silently. A branch whose two ends are one node (a self-loop, a one-node
element put on the ground, a source between the ground and a ground alias)
and a node name that spells an internal ground key are refused, naming the
element and why, with exit 1, one line per fault, no traceback and no file
written.
"""

import subprocess
import sys

import pytest

ROOT_PROBLEM = """title = "force source, mass and damper"

[parameters]
M = 5
b = 2
F = 10

[[element]]
kind = "force_source"
name = "F"
nodes = {source}
input = "step"

[[element]]
kind = "mass"
name = "M"
nodes = {mass}

[[element]]
kind = "damper"
name = "b"
nodes = {damper}

[solve]
outputs = ["v_M"]
"""


def _problem(source='["g", "1"]', mass='["1"]', damper='["1", "g"]'):
    return ROOT_PROBLEM.format(source=source, mass=mass, damper=damper)


def _run(tmp_path, text):
    src = tmp_path / "p.toml"
    src.write_text(text)
    out = tmp_path / "out.md"
    proc = subprocess.run([sys.executable, "-m", "symdyn", "solve", str(src), "-o", str(out)],
                          capture_output=True, text=True, timeout=120)
    return proc, out


@pytest.mark.parametrize("change, element, why", [
    (dict(source='["1", "1"]'), "F", "'1' and '1' are the same node"),
    (dict(mass='["g"]'), "M", "is the ground"),
    (dict(mass='["0"]'), "M", "is the ground"),
    (dict(mass='["ground"]'), "M", "is the ground"),
    (dict(damper='["g", "0"]'), "b", "same node"),
    (dict(damper='["1", "1"]'), "b", "same node"),
    (dict(source='["0", "g"]'), "F", "same node"),
    (dict(damper='["1", "g:translational"]'), "b", "kept for the grounds"),
    (dict(damper='["1", "g:x"]'), "b", "kept for the grounds"),
])
def test_a_branch_that_is_no_branch_is_refused(tmp_path, change, element, why):
    proc, out = _run(tmp_path, _problem(**change))
    assert proc.returncode == 1, proc.stderr
    assert f"element {element}: key nodes" in proc.stderr
    assert why in proc.stderr
    assert "Traceback" not in proc.stderr and "internal error" not in proc.stderr
    assert not out.exists()


def test_a_velocity_source_between_ground_aliases_is_refused(tmp_path):
    text = _problem().replace('kind = "force_source"', 'kind = "velocity_source"') \
        .replace('nodes = ["g", "1"]', 'nodes = ["g", "0"]')
    proc, out = _run(tmp_path, text)
    assert proc.returncode == 1, proc.stderr
    assert "element F: key nodes" in proc.stderr and "same node" in proc.stderr
    assert "NodeNotFound" not in proc.stderr and "Traceback" not in proc.stderr
    assert not out.exists()


def test_an_output_named_after_refused_elements_gets_no_empty_hint(tmp_path):
    """When every element is refused there is nothing to suggest: the
    message must not end in a dangling 'such as'."""
    text = _problem(source='["g:x", "1"]', mass='["g:x"]', damper='["g:x", "1"]')
    proc, _ = _run(tmp_path, text)
    assert proc.returncode == 1
    assert "such as" not in proc.stderr
    assert proc.stderr.count("kept for the grounds") == 3
