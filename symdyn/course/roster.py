"""Rosters and assignments: which student gets which variant.

A student's variant depends only on the seed, the student's id and the number
of variants (SHA-256 of the seed and id, modulo the count): adding students to
the roster later changes no one else's variant, and the order of the roster
does not matter.

>>> assign(7, "s001", 30) == assign(7, "s001", 30)
True
"""

from __future__ import annotations

import hashlib

from ..errors import ProblemError
from .csvfile import read_table

__all__ = ["assign", "read_roster", "read_assignments"]


def assign(seed, student, count):
    """The index (0 to count - 1) of the variant of ``student``."""
    text = f"symdyn-assign\x00{seed}\x00{student}"
    return int.from_bytes(hashlib.sha256(text.encode("utf-8")).digest(), "big") % count


def read_roster(path):
    """The student ids of a roster (a CSV with a ``student`` column), in order.

    Raises
    ------
    ProblemError
        for an empty id or one given twice, naming the line.
    """
    out, seen = [], {}
    for line, row in read_table(path, ["student"]):
        s = row["student"].strip()
        if not s:
            raise ProblemError("a student with no id", file=str(path), line=line)
        if s in seen:
            raise ProblemError(f"the student {s!r} is listed twice (lines {seen[s]} and "
                               f"{line})", file=str(path), line=line)
        seen[s] = line
        out.append(s)
    if not out:
        raise ProblemError("the roster lists no students", file=str(path))
    return out


def read_assignments(path):
    """``{student: variant id}`` from an ``assignments.csv``."""
    out = {}
    for line, row in read_table(path, ["student", "variant"]):
        s, v = row["student"].strip(), row["variant"].strip()
        if not s or not v:
            raise ProblemError("a row with no student or no variant", file=str(path),
                               line=line)
        if s in out and out[s] != v:
            raise ProblemError(f"the student {s!r} is assigned two variants", file=str(path),
                               line=line)
        out[s] = v
    return out
