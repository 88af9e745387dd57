"""The README's Python example runs, and each commented value is what it says."""

from __future__ import annotations

import ast
import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_readme_python_block(monkeypatch):
    text = (ROOT / "README.md").read_text()
    block = re.search(r"## From Python\n\n```python\n(.*?)```", text, re.S).group(1)
    monkeypatch.chdir(ROOT)
    env: dict = {}
    checked = 0
    for line in block.splitlines():
        code, _, comment = line.partition("#")
        code, comment = code.strip(), comment.strip()
        if not comment:
            exec(code, env)  # noqa: S102 - the README's own example
            continue
        got = eval(code, env)  # noqa: S307
        if isinstance(got, tuple) and len(got) == 2 and hasattr(got[0], "__iter__"):
            got = ([str(c) for c in got[0]], {k: [str(c) for c in v] for k, v in got[1].items()})
            want = (re.findall(r"\w+", comment.split("]")[0]),
                    {k: v.split(", ") for k, v in
                     re.findall(r'"(\w+)": \[([^\]]*)\]', comment)})
            assert got == want, (line, got)
        elif comment.endswith("...]"):
            prefix = ast.literal_eval(comment.replace(", ...]", "]"))
            assert list(got)[:len(prefix)] == prefix, (line, got)
        else:
            try:
                want = ast.literal_eval(comment)
            except (ValueError, SyntaxError):
                want = comment                  # an expression, compared as printed
            if isinstance(want, str) and not isinstance(got, str):
                got = str(got)
            assert got == want, (line, got, want)
        checked += 1
    assert checked >= 6
    assert os.path.exists(ROOT / "examples" / "ps3/problem1.toml")


def _blocks(lang):
    text = (ROOT / "README.md").read_text()
    return re.findall(rf"```{lang}\n(.*?)```", text, re.S)


def test_every_toml_block_of_the_readme_is_a_problem_that_solves(tmp_path):
    """The reference's problem files cannot rot: each parses, passes the
    schema and solves, verified."""
    import tomllib

    import jsonschema

    from symdyn.model.problem import load_problem
    from symdyn.presentation.writers.problem_schema import problem_schema
    from symdyn.solution.solve import solve

    blocks = _blocks("toml")
    assert blocks
    for i, block in enumerate(blocks):
        path = tmp_path / f"block{i}.toml"
        path.write_text(block)
        jsonschema.validate(tomllib.loads(block), problem_schema())
        sol = solve(load_problem(path))
        assert sol.outputs


def test_every_command_line_of_the_readme_parses():
    """Each `symdyn ...` line of the README's shell blocks is a command the
    parser accepts (optional parts in [] taken out, the ALL-CAPS placeholders
    given a value)."""
    import shlex

    from symdyn.cli import _parser

    seen = 0
    for block in _blocks("sh"):
        for line in block.splitlines():
            line = line.split(" #")[0].split(">")[0].strip()
            if "symdyn " not in line:
                continue
            line = line[line.index("symdyn "):]
            line = re.sub(r"\[[^\]]*\]", "", line)
            args = shlex.split(line)[1:]
            args = [{"PROBLEM.toml": "p.toml"}.get(a, a) for a in args]
            if args == ["--version"]:
                continue
            _parser().parse_args(args)
            seen += 1
    assert seen >= 6
