"""Gradescope: an autograder zip (``symdyn export --to gradescope``).

The output folder holds ``autograder.zip`` (upload it as a programming
assignment's autograder) and ``answers-template.csv`` (the file a student
fills in and hands in as ``answers.csv``). The zip's root holds Gradescope's
two required files and what they read::

    setup.sh          installs the copy of symdyn in symdyn-src/ with pip (and its dependencies)
    run_autograder    python3 -m symdyn.course.export.autograder (see that module)
    key.json          the problems, their variants' problem files, the assignments, the rubric
    symdyn-src/       pyproject.toml and the symdyn package

The zip is deterministic: sorted entries, a fixed date.
"""

from __future__ import annotations

import csv
import io
import json
import zipfile

from .collect import answer_fields
from .vendor import package_files, pyproject_text

__all__ = ["gradescope_files", "zip_bytes", "SETUP_SH", "RUN_AUTOGRADER"]

SETUP_SH = """#!/usr/bin/env bash
# Written by symdyn export: installs symdyn (the copy in symdyn-src/) and what its checker needs.
set -euo pipefail
cd /autograder/source
if ! command -v python3 >/dev/null 2>&1; then
    apt-get install -y python3 python3-pip
fi
python3 -m pip install ./symdyn-src || python3 -m pip install --break-system-packages ./symdyn-src
"""

RUN_AUTOGRADER = """#!/usr/bin/env bash
# Written by symdyn export: grades the submission's answers.csv with symdyn's checker into
# results.json. The paths are Gradescope's unless SYMDYN_AUTOGRADER_SOURCE, _SUBMISSION,
# _METADATA or _RESULTS say otherwise.
set -euo pipefail
export SYMDYN_AUTOGRADER_SOURCE="${SYMDYN_AUTOGRADER_SOURCE:-/autograder/source}"
exec python3 -m symdyn.course.export.autograder
"""

_LABEL = {"ode": "the ODE of {y}", "response": "the response {y}(t)",
          "transfer_function": "the transfer function of {y} from {u}"}


def zip_bytes(files, executable=()):
    """A deterministic zip of ``{name: text or bytes}`` (``executable``: mode 755)."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(files):
            data = files[name]
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = (0o100755 if name in executable else 0o100644) << 16
            z.writestr(info, data.encode("utf-8") if isinstance(data, str) else data)
    return buf.getvalue()


def _key(questions, rubric, assignments):
    problems = []
    for n, q in enumerate(questions, 1):
        fields = []
        for k, f in enumerate(answer_fields(q), 1):
            label = _LABEL[f["kind"]].format(y=f["output"], u=f["input"])
            fields.append({**f, "number": k, "label": label, "points": 1})
        problems.append({"stem": q.stem, "title": q.title, "number": n, "seed": q.seed,
                         "assignments": assignments.get(q.stem, {}), "fields": fields,
                         "variants": [{"id": it.id, "file": it.file, "text": it.text}
                                      for it in q.items]})
    return {"rubric": rubric, "problems": problems}


def _template(questions):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["problem", "output", "kind", "answer"])
    for q in questions:
        for f in answer_fields(q):
            w.writerow([q.stem, f["output"], f["kind"], ""])
    return buf.getvalue()


def gradescope_files(questions, *, rubric, assignments):
    """``{relative path: bytes or text}``: the zip and the answers' template.
    ``assignments`` is ``{problem stem: {student: variant id}}`` (empty without a
    roster: the autograder then assigns by SHA-256 of the student's email)."""
    inner = {"setup.sh": SETUP_SH, "run_autograder": RUN_AUTOGRADER,
             "key.json": json.dumps(_key(questions, rubric, assignments), indent=1,
                                    ensure_ascii=False) + "\n",
             "symdyn-src/pyproject.toml": pyproject_text()}
    inner.update({f"symdyn-src/{k}": v for k, v in package_files().items()})
    return {"autograder.zip": zip_bytes(inner, executable=("setup.sh", "run_autograder")),
            "answers-template.csv": _template(questions)}
