"""``symdyn export DIR --to PLATFORM -o OUT``: draw, solve and write a course
for one platform, all or nothing.

Every file is made in memory first, then written to a temporary folder
beside OUT, which is renamed to OUT: an error or an interrupt leaves no
partial OUT. OUT must be new, an empty folder, or an earlier export (it
holds :data:`MARKER`), which is then replaced.
"""

from __future__ import annotations

import csv
import io
import os
import shutil
import tempfile
from pathlib import Path

from ...errors import FileError, ProblemError
from ...presentation.writers.files import check_folder
from ...version import __version__
from ..roster import assign, read_roster
from ..rubric import read_rubric
from .collect import collect

__all__ = ["export_course", "PLATFORMS", "MARKER"]

#: The platforms, and what each writes in OUT.
PLATFORMS = {
    "prairielearn": "questions/symdyn/<problem>/ (info.json, question.html, server.py) and "
                    "serverFilesCourse/symdyn/",
    "gradescope": "autograder.zip and answers-template.csv",
    "moodle": "questions.xml (Moodle XML)",
    "qti": "quizzes.zip (QTI 1.2, for Canvas)",
}
#: The file that marks a folder as an export's (so a new export may replace it).
MARKER = ".symdyn-export"


def _rubric_dict(rubric):
    from .runtime import PARTIAL
    r = read_rubric(rubric) if rubric is not None else PARTIAL
    return {"points": r.points, "unreadable": r.unreadable, "deduct": dict(r.deduct)}


def _check_out(out):
    check_folder(out)
    if out.is_dir() and any(out.iterdir()) and not (out / MARKER).is_file():
        raise FileError(f"{out} is not empty and not an earlier export: give a new folder")
    if out.exists() and not out.is_dir():
        raise FileError(f"cannot write in {out}: it is a file, not a folder")


def _files(to, questions, rubric, students):
    if to == "prairielearn":
        from .prairielearn import prairielearn_files
        return prairielearn_files(questions, rubric=rubric, version=__version__)
    if to == "gradescope":
        from .gradescope import gradescope_files
        assignments = {}
        if students is not None:
            for q in questions:
                assignments[q.stem] = {s: q.items[assign(q.seed, s, len(q.items))].id
                                       for s in students}
        return gradescope_files(questions, rubric=rubric, assignments=assignments)
    if to == "moodle":
        from .moodle import moodle_files
        return moodle_files(questions)
    from .qti import qti_files
    return qti_files(questions)


def _assignments(questions, students):
    """``assignments.csv`` as ``symdyn variants --roster`` writes it (the variant
    numbers are the same for every problem drawn with one count and seed)."""
    q = max(questions, key=lambda q: q.count)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["student", "variant"])
    for s in students:
        w.writerow([s, q.items[assign(q.seed, s, q.count)].id])
    return buf.getvalue()


def _write(out, files):
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    old = None
    try:
        for rel, data in files.items():
            p = tmp / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(data.encode("utf-8") if isinstance(data, str) else data)
        (tmp / MARKER).write_text(f"written by symdyn {__version__} export\n", encoding="utf-8")
        os.chmod(tmp, 0o777 & ~_umask())
        if out.exists():                # an earlier export: moved aside, put back on failure
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old.", dir=out.parent))
            os.replace(out, old / "out")
        os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None and (old / "out").exists() and not out.exists():
            os.replace(old / "out", out)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def export_course(source, to, out, *, count, seed, roster=None, rubric=None, jobs=1,
                  warn=None):
    """Export the problems of ``source`` to platform ``to`` (a key of
    :data:`PLATFORMS`) in the folder ``out``; returns the paths written
    (relative to ``out``)."""
    if to not in PLATFORMS:
        raise ProblemError(f"unknown platform {to!r} (one of {', '.join(PLATFORMS)})")
    out = Path(out)
    _check_out(out)
    students = read_roster(roster) if roster is not None else None
    rubric_d = _rubric_dict(rubric)
    questions = collect(source, count=count, seed=seed, sheets=to == "moodle",
                        schematic=True, jobs=jobs, warn=warn)
    files = _files(to, questions, rubric_d, students)
    if students is not None and to != "gradescope":
        files["assignments.csv"] = _assignments(questions, students)
    _write(out, files)
    return sorted(files)
