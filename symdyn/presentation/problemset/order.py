"""The order of a problem set: which problem files ``symdyn build`` reads,
in what order, with what numbers.

In order of precedence (README, "Problem sets"):

1. an index file, ``index.toml``, in the folder::

       title = "Problem Set 3"

       [[problem]]
       file = "ps3/problem1.toml"
       number = "Problem 1"          # optional: else the file's own number

   lists the problem files in order. A listed file that does not exist is
   an error; a problem file in the folder that is not listed is appended,
   in file-name order, with a warning naming it;
2. else the ``number`` key of each problem file: numbered problems in the
   order of their numbers (``Problem 2`` before ``Problem 10``), then the
   others in file-name order (with a warning naming them);
3. else the file names' order.

Two problems with the same number are an error naming both files.

>>> natural_key("Problem 10") > natural_key("Problem 2")
True
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from ...errors import ProblemError, ProblemErrors
from ...model.elements_reader import nearest
from ...model.problem import load_problem, read_toml
from ...model.sheetkeys import number_label

__all__ = ["INDEX_NAME", "INDEX_KEYS", "ENTRY_KEYS", "ProblemSet", "Entry", "problem_set",
           "read_index", "natural_key"]

#: The index file of a problem set, in its folder.
INDEX_NAME = "index.toml"
INDEX_KEYS = ("title", "problem")
ENTRY_KEYS = ("file", "number")


@dataclass(frozen=True)
class Entry:
    """One problem of a set: its file and its number (``"Problem 3"``, or None)."""

    path: Path
    number: str | None = None


@dataclass(frozen=True)
class ProblemSet:
    """The problems of a folder in order; ``title`` is the index file's (or
    None), ``index`` its path (or None), ``warnings`` sentences for stderr."""

    entries: tuple
    title: str | None = None
    index: Path | None = None
    warnings: tuple = ()

    @property
    def paths(self):
        return [e.path for e in self.entries]


def natural_key(label):
    """A sort key that orders the numbers inside a label by value."""
    parts = re.split(r"(\d+)", label.casefold())
    return [int(p) if i % 2 else p for i, p in enumerate(parts)]


def _lines(text):
    """``(top-level key lines, [(header line, {key: line})] per [[problem]])``."""
    top, entries, current = {}, [], None
    for n, ln in enumerate(text.splitlines(), 1):
        s = ln.strip()
        if re.match(r"\[\[\s*problem\s*\]\](\s*#.*)?$", s):
            current = {}
            entries.append((n, current))
            continue
        if s.startswith("["):
            current = {}
            continue
        m = re.match(r"\s*([A-Za-z0-9_\"'-]+)\s*=", ln)
        if m:
            key = m.group(1).strip("\"'")
            (top if current is None else current).setdefault(key, n)
    return top, entries


def read_index(path):
    """Read an index file: ``(title or None, [(file name, number or None, line)])``.

    Raises
    ------
    ProblemError
        naming the index file, the line and the key of each fault (all of
        them at once).
    """
    name = str(path)
    text, data = read_toml(path, "index file")
    top, where = _lines(text)
    errors = []

    def fail(message, key, line, hint=None):
        errors.append(ProblemError(message, file=name, key=key, line=line, hint=hint))

    for k in data:
        if k not in INDEX_KEYS:
            fail(f"unknown key {k!r}", k, top.get(k), nearest(k, INDEX_KEYS))
    title = data.get("title")
    if title is not None and (not isinstance(title, str) or not title.strip()):
        fail("expected a non-empty string", "title", top.get("title"))
        title = None
    items = data.get("problem")
    if not isinstance(items, list) or not items or not all(isinstance(e, dict) for e in items):
        fail("expected [[problem]] tables, each with file = \"NAME.toml\"", "problem",
             top.get("problem") or (where[0][0] if where else None))
        items = []
    entries, seen, numbers = [], {}, {}
    for i, item in enumerate(items):
        header, keys = where[i] if i < len(where) else (None, {})
        key = f"problem[{i + 1}]"
        for k in item:
            if k not in ENTRY_KEYS:
                fail(f"unknown key {k!r}", f"{key}.{k}", keys.get(k, header),
                     nearest(k, ENTRY_KEYS))
        file = item.get("file")
        line = keys.get("file", header)
        if not isinstance(file, str) or not file:
            fail("expected the problem file's name (file = \"NAME.toml\")", f"{key}.file", line)
            continue
        p = Path(file)
        if p.is_absolute() or ".." in p.parts or p.suffix != ".toml" or p.name == INDEX_NAME:
            fail(f"{file!r} is not a problem file of this folder (a relative NAME.toml, "
                 f"not {INDEX_NAME})", f"{key}.file", line)
            continue
        if file in seen:
            fail(f"{file!r} is listed twice (also on line {seen[file]})", f"{key}.file", line)
            continue
        seen[file] = line
        number = None
        if "number" in item:
            number, fault = number_label(item["number"])
            nline = keys.get("number", header)
            if fault:
                fail(fault, f"{key}.number", nline)
            elif number.casefold() in numbers:
                fail(f"the number {number!r} is given twice (also on line "
                     f"{numbers[number.casefold()]})", f"{key}.number", nline)
            else:
                numbers[number.casefold()] = nline
        entries.append((file, number, line))
    if errors:
        raise errors[0] if len(errors) == 1 else ProblemErrors(errors, file=name)
    return (title.strip() if title else None), entries


def _problem_files(folder):
    return sorted(p for p in folder.glob("*.toml") if p.name != INDEX_NAME)


def problem_set(folder):
    """The problems of ``folder`` in the set's order (see the module's text).

    Raises
    ------
    ProblemError
        a bad index file, a listed file that does not exist, two problems
        with one number, no problem file at all.
    """
    folder = Path(folder)
    files = _problem_files(folder)
    index = folder / INDEX_NAME
    if index.is_file():
        return _indexed(folder, index, files)
    if not files:
        raise ProblemError(f"{folder} holds no problem files (*.toml)")
    numbered, other = [], []
    for p in files:
        number = load_problem(p).number
        (numbered if number is not None else other).append(Entry(p, number))
    if not numbered:
        return ProblemSet(tuple(other))
    _no_twice([(e.number, str(e.path)) for e in numbered])
    numbered.sort(key=lambda e: (natural_key(e.number), e.path.name))
    warnings = () if not other else (
        f"{', '.join(e.path.name for e in other)} {'has' if len(other) == 1 else 'have'} no "
        "number key: placed after the numbered problems, in file-name order",)
    return ProblemSet(tuple(numbered + other), warnings=warnings)


def _no_twice(labelled):
    """Refuse two problems with one number: ``[(number, file)]``."""
    first = {}
    for number, file in labelled:
        if number is None:
            continue
        k = number.casefold()
        if k in first:
            raise ProblemError(f"the number {number!r} is also that of {first[k]}: two problems "
                               "cannot have one number", file=file, key="number")
        first[k] = file


def _indexed(folder, index, files):
    title, listed = read_index(index)
    errors = []
    entries = []
    for file, number, line in listed:
        p = folder / file
        if not p.is_file():
            errors.append(ProblemError(f"the problem file {file!r} does not exist in {folder}",
                                       file=str(index), key="file", line=line))
            continue
        entries.append(Entry(p, number if number is not None else load_problem(p).number))
    if errors:
        raise errors[0] if len(errors) == 1 else ProblemErrors(errors, file=str(index))
    listed_names = {e.path.resolve() for e in entries}
    extra = [p for p in files if p.resolve() not in listed_names]
    entries += [Entry(p, load_problem(p).number) for p in extra]
    _no_twice([(e.number, str(e.path)) for e in entries])
    warnings = () if not extra else (
        f"{index}: {', '.join(p.name for p in extra)} {'is' if len(extra) == 1 else 'are'} not "
        "listed: appended after the listed problems, in file-name order",)
    return ProblemSet(tuple(entries), title=title, index=index, warnings=warnings)
