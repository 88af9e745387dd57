"""Scores of graded answers, and the rubric file that sets them.

Without a rubric a right answer scores 1 and any other 0.  A rubric (TOML)::

    points = 2              # a right answer (default 1)
    unreadable = 0          # an unreadable answer, or a row that cannot be graded (default 0)

    [deduct]                # points taken off a wrong answer per finding of a kind
    sign = 0.5
    coefficient = 0.5
    input_derivative_missing = 1

A wrong answer scores ``points`` minus the deductions of its findings (a
finding of a kind the table does not list takes off everything), never less
than 0.  The kinds are those of ``symdyn check`` (:data:`~symdyn.checker.ode.FINDING_KINDS`).

>>> r = Rubric(points=2, deduct={"sign": 0.5})
>>> r.score("wrong", ["sign"]), r.score("wrong", ["sign", "order"]), r.score("right", [])
(1.5, 0, 2)
"""

from __future__ import annotations

import difflib
import tomllib
from dataclasses import dataclass, field

from ..checker.verdict import FINDING_KINDS
from ..errors import ProblemError
from ..model.problem import MAX_FILE_SIZE, read_bytes

__all__ = ["Rubric", "read_rubric", "RUBRIC_KEYS"]

RUBRIC_KEYS = ("points", "unreadable", "deduct")


@dataclass(frozen=True)
class Rubric:
    points: float = 1
    unreadable: float = 0
    deduct: dict = field(default_factory=dict)

    def score(self, verdict, kinds):
        """The score of an answer with ``verdict`` and findings of ``kinds``."""
        if verdict == "right":
            return self.points
        if verdict != "wrong":
            return self.unreadable
        left = self.points - sum(self.deduct.get(k, self.points) for k in kinds)
        return max(0, _tidy(left))


def _tidy(x):
    x = round(x, 9)
    return int(x) if x == int(x) else x


def _number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def read_rubric(path):
    """Read and validate a rubric file; errors name the file and key."""
    name = str(path)
    raw = read_bytes(path, MAX_FILE_SIZE, "rubric")     # a FIFO is refused, not waited on
    try:
        data = tomllib.loads(raw.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise ProblemError("the rubric is not UTF-8 text", file=name) from None
    except tomllib.TOMLDecodeError as exc:
        raise ProblemError(f"TOML syntax error: {exc}", file=name) from None
    for k in data:
        if k not in RUBRIC_KEYS:
            near = difflib.get_close_matches(k, RUBRIC_KEYS, n=1)
            raise ProblemError(f"unknown key {k!r} (a rubric has {', '.join(RUBRIC_KEYS)})",
                               file=name, key=k, hint=f"did you mean {near[0]!r}?" if near
                               else None)
    points, unreadable = data.get("points", 1), data.get("unreadable", 0)
    for k, v in (("points", points), ("unreadable", unreadable)):
        if not _number(v) or v < 0:
            raise ProblemError("expected a number, 0 or more", file=name, key=k)
    deduct = data.get("deduct", {})
    if not isinstance(deduct, dict):
        raise ProblemError("expected a [deduct] table of finding kinds", file=name,
                           key="deduct")
    for k, v in deduct.items():
        if k not in FINDING_KINDS:
            near = difflib.get_close_matches(k, list(FINDING_KINDS), n=1)
            raise ProblemError(f"{k!r} is no finding kind (the kinds are "
                               f"{', '.join(FINDING_KINDS)})", file=name, key=f"deduct.{k}",
                               hint=f"did you mean {near[0]!r}?" if near else None)
        if not _number(v) or v < 0:
            raise ProblemError("expected a number of points, 0 or more", file=name,
                               key=f"deduct.{k}")
    return Rubric(points=points, unreadable=unreadable, deduct=dict(deduct))
