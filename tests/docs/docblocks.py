"""The code blocks of README.md and docs/*.md, as the tests of tests/docs read them.

A block is a fenced block (three backticks and a language). The languages:

* ``sh``: shell commands, every one of which is run (one a line; a line ending
  in ``\\`` goes on; ``# exits N`` at the end of a line is the exit code the
  page says the command has, else 0);
* ``console``: a transcript, ``$ command`` lines each followed by exactly what
  it prints (stdout and stderr); run and compared;
* ``text``: a synopsis with placeholders (``PROBLEM.toml [--format ...]``) or
  output: never run (its ``symdyn`` lines must parse);
* ``toml``, ``python``: checked by test_readme.py.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
#: every page the tests read: the README and the docs
PAGES = [ROOT / "README.md", *sorted(DOCS.glob("*.md"))]

_FENCE = re.compile(r"^(?P<indent>[ \t]*)```(?P<lang>[\w-]*)[ \t]*$")
_EXITS = re.compile(r"#\s*exits\s+(\d+)\s*$")


@dataclass
class Block:
    page: Path
    line: int                   # the line of the opening fence (1-based)
    lang: str
    text: str


@dataclass
class Command:
    page: Path
    line: int
    text: str                   # the shell command, its "# exits N" taken off
    exits: int = 0
    output: list | None = None  # a console transcript's lines, else None
    notes: list = field(default_factory=list)


def blocks(page, lang=None):
    """The fenced blocks of a page (of one language, when given)."""
    out, lines = [], Path(page).read_text(encoding="utf-8").splitlines()
    i = 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if not m or not m["lang"]:
            i += 1
            continue
        indent, start, body = m["indent"], i + 1, []
        i += 1
        while i < len(lines) and lines[i].strip() != "```":
            body.append(lines[i][len(indent):] if lines[i].startswith(indent) else lines[i])
            i += 1
        i += 1
        if lang is None or m["lang"] == lang:
            out.append(Block(Path(page), start, m["lang"], "\n".join(body) + "\n"))
    return out


def _exits(cmd):
    m = _EXITS.search(cmd)
    if m:
        return cmd[:m.start()].rstrip(), int(m[1])
    return cmd.rstrip(), 0


def commands(page):
    """Every command of a page's ``sh`` and ``console`` blocks, in order."""
    out = []
    for b in blocks(page):
        if b.lang == "sh":
            pending, first = "", None
            for k, raw in enumerate(b.text.splitlines()):
                line = raw.rstrip()
                if not pending and (not line.strip() or line.lstrip().startswith("#")):
                    continue
                first = first if pending else b.line + 1 + k
                if line.endswith("\\"):
                    pending += line[:-1] + " "
                    continue
                text, code = _exits(pending + line)
                out.append(Command(b.page, first, text, code))
                pending = ""
        elif b.lang == "console":
            current = None
            for k, raw in enumerate(b.text.splitlines()):
                if raw.startswith("$ "):
                    text, code = _exits(raw[2:])
                    current = Command(b.page, b.line + 1 + k, text, code, output=[])
                    out.append(current)
                elif current is not None:
                    current.output.append(raw.rstrip())
                elif raw.strip():
                    raise ValueError(f"{b.page.name}:{b.line + 1 + k}: a console block starts "
                                     "with output, not a $ command")
    return out
