"""Gradescope's ``run_autograder``: grade one submission and write
``results.json`` (Gradescope's autograder specification).

Run as ``python3 -m symdyn.course.export.autograder`` by the zip's
``run_autograder`` (see :mod:`.gradescope`). It reads

* ``key.json`` beside the zip's files (``$SYMDYN_AUTOGRADER_SOURCE``, default
  ``/autograder/source``): the problems, their variants, the assignments;
* ``answers.csv`` in the submission (``$SYMDYN_AUTOGRADER_SUBMISSION``,
  default ``/autograder/submission``), columns ``problem,output,kind,answer``;
* ``submission_metadata.json`` (``$SYMDYN_AUTOGRADER_METADATA``, default
  ``/autograder/submission_metadata.json``): the student's email and id, which
  give the variant (the assignments of the roster, else the same SHA-256
  assignment as ``symdyn variants --roster``);

and writes ``$SYMDYN_AUTOGRADER_RESULTS`` (default
``/autograder/results/results.json``): one test per answer asked, its score
out of its points, the checker's explanation as its output.
"""

from __future__ import annotations

import csv
import io
import json
import os
import sys
import time
from pathlib import Path

__all__ = ["main", "grade_submission", "results_for"]

#: The file a student hands in.
ANSWERS_NAME = "answers.csv"
#: The longest answers file read.
MAX_ANSWERS_BYTES = 200_000


def _paths():
    env = os.environ.get
    return {"source": Path(env("SYMDYN_AUTOGRADER_SOURCE", "/autograder/source")),
            "submission": Path(env("SYMDYN_AUTOGRADER_SUBMISSION", "/autograder/submission")),
            "metadata": Path(env("SYMDYN_AUTOGRADER_METADATA",
                                 "/autograder/submission_metadata.json")),
            "results": Path(env("SYMDYN_AUTOGRADER_RESULTS",
                                "/autograder/results/results.json"))}


def _users(metadata_path):
    """The ids of the submitter(s): each user's email and sid, in order."""
    try:
        meta = json.loads(metadata_path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    ids = []
    for u in meta.get("users") or []:
        if isinstance(u, dict):
            ids += [str(u[k]) for k in ("email", "sid") if u.get(k)]
    return ids


def _variant(problem, users):
    """``(variant, note)`` of the submitter for one problem of the key."""
    from ..roster import assign
    variants = problem["variants"]
    if len(variants) == 1:
        return variants[0], ""
    for who in users:
        vid = problem["assignments"].get(who)
        if vid is not None:
            return next(v for v in variants if v["id"] == vid), ""
    if not users:
        return None, "the submission names no student (submission_metadata.json)"
    if problem["assignments"]:
        return None, f"{users[0]} has no variant in the roster"
    return variants[assign(problem["seed"], users[0], len(variants))], ""


def _answers(folder):
    """``{(problem, output, kind): answer}`` from the submission's answers.csv,
    and a note on what could not be read."""
    path = folder / ANSWERS_NAME
    try:
        raw = path.read_bytes()[:MAX_ANSWERS_BYTES]
        text = raw.decode("utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        return {}, f"cannot read {ANSWERS_NAME} ({exc.__class__.__name__}): hand in a UTF-8 " \
                   f"CSV named {ANSWERS_NAME} with columns problem,output,kind,answer"
    out = {}
    for row in csv.DictReader(io.StringIO(text)):
        key = tuple((row.get(c) or "").strip() for c in ("problem", "output", "kind"))
        if all(key):
            out[key] = row.get("answer") or ""
    return out, ""


def results_for(key, answers, users, *, note=""):
    """Gradescope's results dict for one submission (without ``execution_time``)."""
    from .runtime import Grader, rubric_from_dict

    rubric = rubric_from_dict(key["rubric"])
    tests, notes = [], [note] if note else []
    for problem in key["problems"]:
        variant, why = _variant(problem, users)
        if variant is None:
            notes.append(f"{problem['stem']}: {why}")
        grader = None
        for f in problem["fields"]:
            name = f"{problem['title']}: {f['label']}"
            test = {"name": name, "number": f"{problem['number']}.{f['number']}",
                    "max_score": f["points"], "score": 0.0, "visibility": "visible",
                    "output_format": "text"}
            text = answers.get((problem["stem"], f["output"], f["kind"]))
            if variant is None:
                test["output"] = f"not graded: {why}"
            elif text is None:
                test["output"] = (f"no answer: {ANSWERS_NAME} has no row {problem['stem']},"
                                  f"{f['output']},{f['kind']}")
            else:
                grader = grader or Grader(variant["text"], variant["file"], rubric)
                got = grader.grade(f["kind"], f["output"], text, source=f["input"])
                test["score"] = round(got["score"] * f["points"], 6)
                test["output"] = got["feedback"]
            test["status"] = "passed" if test["score"] >= test["max_score"] else "failed"
            tests.append(test)
    return {"score": round(sum(t["score"] for t in tests), 6),
            "output": "\n".join(notes) or f"{len(tests)} answers graded by symdyn's checker.",
            "output_format": "text", "visibility": "visible", "stdout_visibility": "hidden",
            "tests": tests}


def grade_submission(paths):
    """Grade the submission at ``paths`` (see the module's text) and write the results."""
    start = time.monotonic()
    key = json.loads((paths["source"] / "key.json").read_text(encoding="utf-8"))
    answers, note = _answers(paths["submission"])
    results = results_for(key, answers, _users(paths["metadata"]), note=note)
    results["execution_time"] = max(1, round(time.monotonic() - start))
    paths["results"].parent.mkdir(parents=True, exist_ok=True)
    tmp = paths["results"].with_name(paths["results"].name + ".tmp")
    tmp.write_text(json.dumps(results, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    os.replace(tmp, paths["results"])
    return results


def main():
    """The command ``run_autograder`` runs; exit code 0 once results.json is written."""
    grade_submission(_paths())
    return 0


if __name__ == "__main__":     # pragma: no cover
    sys.exit(main())
