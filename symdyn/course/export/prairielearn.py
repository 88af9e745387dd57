"""PrairieLearn: one question per problem (``symdyn export --to prairielearn``).

The output is a course's folders, to merge into a PrairieLearn course
repository::

    questions/symdyn/<problem>/info.json        the question's info (its schema: PrairieLearn's
                                                infoQuestion.json)
    questions/symdyn/<problem>/question.html    the statement, the figure, one pl-string-input
                                                per answer (ODE, response, transfer function
                                                of each output), the checker's feedback
    questions/symdyn/<problem>/server.py        generate(data) and grade(data)
    questions/symdyn/<problem>/clientFilesQuestion/system.svg   the drawing of the system
    serverFilesCourse/symdyn/                   symdyn itself, which server.py imports

``server.py`` holds the variants drawn from ``--seed`` (their problem files,
statements and right answers); ``generate`` picks one from PrairieLearn's
``variant_seed`` (SHA-256, the same seed giving the same variant), and
``grade`` grades each answer with the checker
(:class:`~symdyn.course.export.runtime.Grader`): partial credit in
``partial_scores``, the checker's explanation in ``feedback``.
"""

from __future__ import annotations

import json
import uuid

from ...presentation.text.usertext import html_literal, html_rich
from .collect import answer_fields
from .vendor import package_files

__all__ = ["prairielearn_files", "question_uuid", "QUESTIONS_DIR"]

#: Where the questions go in the course repository.
QUESTIONS_DIR = "questions/symdyn"
_KIND_TEXT = {"ode": "the input-output ODE of {y}",
              "response": "the response {y}(t) for t &gt; 0",
              "transfer_function": "the transfer function of {y} from {u}"}
_PLACEHOLDER = {"ode": "e.g. 5*{y}' + 2*{y} = F", "response": "e.g. 5 - 5*exp(-2*t/5)",
                "transfer_function": "e.g. G(s) = 1/(5*s + 2)"}

_SERVER = '''"""PrairieLearn question code, written by symdyn export (symdyn {version}).

The variants were drawn from seed {seed}; generate() picks one from
PrairieLearn's variant_seed, grade() grades each answer with symdyn's
checker (serverFilesCourse/symdyn). Regenerate it with symdyn export; do
not edit it by hand.
"""

import hashlib
import json

from symdyn.course.export.runtime import Grader, rubric_from_dict

QUESTION = json.loads({table})


def _variant(seed):
    digest = hashlib.sha256(f"symdyn-prairielearn\\x00{{seed}}".encode("utf-8")).digest()
    return QUESTION["variants"][int.from_bytes(digest, "big") % len(QUESTION["variants"])]


def generate(data):
    v = _variant(data["variant_seed"])
    data["params"]["variant"] = v["id"]
    data["params"]["statement"] = v["statement"]
    data["params"]["values"] = v["values"]
    for name, answer in v["correct"].items():
        data["correct_answers"][name] = answer


def grade(data):
    v = next(x for x in QUESTION["variants"] if x["id"] == data["params"]["variant"])
    grader = Grader(v["text"], v["file"], rubric_from_dict(QUESTION["rubric"]))
    total = 0.0
    for f in QUESTION["fields"]:
        got = grader.grade(f["kind"], f["output"], data["submitted_answers"].get(f["name"]),
                           source=f["input"])
        data["partial_scores"][f["name"]] = {{"score": got["score"], "weight": 1,
                                              "feedback": got["feedback"]}}
        data["feedback"][f["name"]] = got["feedback"]
        total += got["score"]
    data["score"] = total / len(QUESTION["fields"])
'''


def _correct(item, f):
    a = item.answers[f["output"]]
    if f["kind"] == "transfer_function":
        return next(t["text"] for t in a["transfer"] if t["input"] == f["input"])
    if f["kind"] == "response":
        return f"{f['output']}(t) = {a['response']}"
    return a[f["kind"]]


def _question_html(question, fields):
    lines = ["<pl-question-panel>", "{{{params.statement}}}"]
    if question.schematic:
        lines.append('<pl-figure file-name="system.svg" directory="clientFilesQuestion">'
                     "</pl-figure>")
    lines += ["<p>Write each answer as <code>symdyn check</code> reads it: derivatives with "
              "primes (<code>v_M'</code>), <code>exp(-2*t)</code>, <code>*</code> for "
              "products; a transfer function as <code>G(s) = N/D</code>.</p>",
              "</pl-question-panel>"]
    for f in fields:
        y, u = html_literal(f["output"]), html_literal(f["input"] or "")
        label = _KIND_TEXT[f["kind"]].format(y=y, u=u)
        hint = html_literal(_PLACEHOLDER[f["kind"]].format(y=f["output"]))
        lines.append(f'<p>{label[0].upper()}{label[1:]}:</p>')
        lines.append(f'<pl-string-input answers-name="{f["name"]}" size="60" '
                     f'placeholder="{hint}" remove-leading-trailing="true"></pl-string-input>')
    lines.append("<pl-submission-panel>")
    for f in fields:
        n = f["name"]
        lines.append(f"{{{{#feedback.{n}}}}}<p><code>{n}</code>: {{{{feedback.{n}}}}}</p>"
                     f"{{{{/feedback.{n}}}}}")
    lines += ["</pl-submission-panel>", "<pl-answer-panel>"]
    for f in fields:
        lines.append(f"<p><code>{f['name']}</code>: {{{{correct_answers.{f['name']}}}}}</p>")
    lines.append("</pl-answer-panel>")
    return "\n".join(lines) + "\n"


def question_uuid(question):
    """A UUID that a new export of the same problem and seed keeps (PrairieLearn
    then updates the question instead of adding one)."""
    return str(uuid.uuid5(uuid.NAMESPACE_URL, f"symdyn:{question.stem}:{question.seed}:"
                                              f"{question.count}"))


def prairielearn_files(questions, *, rubric, version):
    """``{relative path: text or bytes}`` of the course folders."""
    files = {f"serverFilesCourse/{k}": v for k, v in package_files().items()}
    for q in questions:
        fields = answer_fields(q)
        base = f"{QUESTIONS_DIR}/{q.stem}"
        info = {"uuid": question_uuid(q), "type": "v3", "title": q.title,
                "topic": "System dynamics", "tags": ["symdyn", q.stem],
                "gradingMethod": "Internal", "singleVariant": not q.varied,
                "partialCredit": True, "showCorrectAnswer": True}
        files[f"{base}/info.json"] = json.dumps(info, indent=2, ensure_ascii=False) + "\n"
        files[f"{base}/question.html"] = _question_html(q, fields)
        table = {"stem": q.stem, "seed": q.seed, "fields": fields, "rubric": rubric,
                 "variants": [{"id": it.id, "file": it.file, "text": it.text,
                               "values": it.values, "statement": html_rich(it.statement),
                               "correct": {f["name"]: _correct(it, f) for f in fields}}
                              for it in q.items]}
        files[f"{base}/server.py"] = _SERVER.format(
            version=version, seed=q.seed,
            table=repr(json.dumps(table, ensure_ascii=True)))
        if q.schematic:
            files[f"{base}/clientFilesQuestion/system.svg"] = q.schematic
    return files
