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
    assert os.path.exists(ROOT / "examples" / "ps3_problem1.toml")
