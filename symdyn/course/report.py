"""The files ``symdyn grade`` writes: grades.csv, students.csv and the class
report (report.md, report.html, report.json).

The report counts, per problem, output and kind of answer (ODE or response), the answers right, wrong and
unreadable (and those that could not be graded), and the most common findings,
each with one anonymised example: the answer and the checker's message, never
the student.
"""

from __future__ import annotations

import csv
import io
import json

__all__ = ["grades_csv", "students_csv", "report_md", "report_html", "report_json", "report_data",
           "PHRASES", "TOP_FINDINGS"]

#: Most findings listed per problem and output.
TOP_FINDINGS = 8
#: Longest example answer quoted in the report.
MAX_EXAMPLE = 300

#: What a student did, per finding kind ("14 of 40 missed the input derivative in v_K").
PHRASES = {
    "order": "wrote an ODE of the wrong order",
    "missing_term": "left out a term",
    "extra_term": "kept a term that does not belong",
    "coefficient": "wrote a wrong coefficient",
    "sign": "got a sign wrong",
    "input_derivative_missing": "missed the input derivative",
    "forcing": "wrote a wrong right-hand side",
    "unknown_name": "used a name the problem does not have",
    "not_linear": "wrote an equation that is not linear",
    "wrong_output": "wrote the ODE of another variable",
    "initial_value": "started the response at the wrong value",
    "initial_slope": "started the response with the wrong slope",
    "final_value": "settled at the wrong value",
    "time_constant": "had the wrong exponentials",
    "value": "had wrong values",
    "symbolic": "were right in numbers only, not as a formula",
}


def _findings_text(g):
    return "; ".join(f"{f.kind}({f.term})" if f.term else f.kind for f in g.findings)


def _csv(rows):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerows(rows)
    return buf.getvalue()


def _num(x):
    return int(x) if float(x) == int(x) else round(float(x), 6)


def grades_csv(answers, grades):
    """One row per answer, in the answers file's order."""
    rows = [["student", "problem", "output", "verdict", "findings", "score", "kind", "variant",
             "problem_file", "line", "message"]]
    for a, g in zip(answers, grades):
        rows.append([a.student, a.problem, a.output, g.verdict, _findings_text(g), _num(g.score),
                     a.kind, g.variant, g.problem_file, a.line, g.message])
    return _csv(rows)


def students_csv(answers, grades, rubric):
    """One row per student, in order of first appearance."""
    per = {}
    for a, g in zip(answers, grades):
        s = per.setdefault(a.student, {"answers": 0, "right": 0, "wrong": 0, "unreadable": 0,
                                       "other": 0, "score": 0})
        s["answers"] += 1
        s[g.verdict if g.verdict in ("right", "wrong", "unreadable") else "other"] += 1
        s["score"] += g.score
    rows = [["student", "answers", "right", "wrong", "unreadable", "other", "score",
             "max_score"]]
    for student, s in per.items():
        rows.append([student, s["answers"], s["right"], s["wrong"], s["unreadable"], s["other"],
                     _num(s["score"]), _num(s["answers"] * rubric.points)])
    return _csv(rows)


def report_data(answers, grades, rubric):
    """The class report as a dict (report.json)."""
    groups = {}
    for a, g in zip(answers, grades):
        kind = a.kind.strip().lower()
        key = (g.problem or a.problem, a.output, kind)
        groups.setdefault(key, []).append((a, g))
    verdicts = {}
    for g in grades:
        verdicts[g.verdict] = verdicts.get(g.verdict, 0) + 1
    out = []
    for (problem, output, kind), items in groups.items():
        counts = {"right": 0, "wrong": 0, "unreadable": 0, "other": 0}
        other = {}
        for _, g in items:
            if g.verdict in counts:
                counts[g.verdict] += 1
            else:
                counts["other"] += 1
                other[g.verdict] = other.get(g.verdict, 0) + 1
        found = {}
        for a, g in items:
            for f in dict.fromkeys((f.kind, f.term) for f in g.findings):
                if f not in found:
                    first = next(x for x in g.findings if (x.kind, x.term) == f)
                    answer = a.answer if len(a.answer) <= MAX_EXAMPLE else \
                        a.answer[:MAX_EXAMPLE] + "..."
                    # anonymised: the answer and the message, not the student, nor the
                    # variant (with the assignments, a variant can name its student)
                    found[f] = {"kind": f[0], "term": f[1], "count": 0,
                                "example": {"answer": answer, "message": first.message}}
                found[f]["count"] += 1
        top = sorted(found.values(), key=lambda d: -d["count"])[:TOP_FINDINGS]
        n = len(items)
        for d in top:
            d["sentence"] = (f"{d['count']} of {n} {PHRASES.get(d['kind'], d['kind'])} in "
                             f"{output}" + (f" ({d['term']})" if d["term"] and d["term"] != output
                                            else ""))
        scores = [g.score for _, g in items]
        out.append({"problem": problem, "output": output, "kind": kind, "answers": n, **counts,
                    "other_verdicts": other,
                    "mean_score": _num(sum(scores) / n) if n else 0,
                    "findings": top})
    return {"answers": len(grades), "students": len({a.student for a in answers}),
            "verdicts": verdicts, "points": _num(rubric.points), "problems": out}


def report_json(answers, grades, rubric):
    return json.dumps(report_data(answers, grades, rubric), indent=2, ensure_ascii=False) + "\n"


def _code(text):
    """Inline Markdown code for any text (backticks and newlines kept safe)."""
    text = " ".join(str(text).split())
    ticks = "`"
    while ticks in text:
        ticks += "`"
    pad = " " if text.startswith("`") or text.endswith("`") else ""
    return f"{ticks}{pad}{text}{pad}{ticks}"


def _cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def report_md(answers, grades, rubric):
    d = report_data(answers, grades, rubric)
    v = d["verdicts"]
    lines = ["# Class report", "",
             f"{d['answers']} answers from {d['students']} students: "
             + ", ".join(f"{n} {k.replace('_', ' ')}" for k, n in v.items()) + ".", ""]
    for p in d["problems"]:
        what = {"ode": "ODE", "response": "response"}.get(p["kind"], p["kind"])
        lines += [f"## {_cell(p['problem'])}: {_cell(p['output'])}, {_cell(what)}", "",
                  "| answers | right | wrong | unreadable | not graded | mean score |",
                  "|---|---|---|---|---|---|",
                  f"| {p['answers']} | {p['right']} | {p['wrong']} | {p['unreadable']} | "
                  f"{p['other']} | {p['mean_score']:.3g} of {d['points']} |", ""]
        if p["other_verdicts"]:
            lines += ["Not graded: " + ", ".join(f"{n} {k.replace('_', ' ')}"
                                                 for k, n in p["other_verdicts"].items()) + ".",
                      ""]
        if p["findings"]:
            lines += ["Most common mistakes:", ""]
            for f in p["findings"]:
                ex = f["example"]
                lines.append(f"- {_cell(f['sentence'])}. Example: "
                             f"{_code(ex['answer'])}: {_cell(ex['message'])}")
            lines.append("")
    return "\n".join(lines).rstrip("\n") + "\n"


def report_html(markdown):
    """The class report as one self-contained HTML page, from its Markdown
    (every student's answer and message escaped: raw HTML shows as text)."""
    from ..presentation.writers.html_page import html_document, markdown_html

    body, headings = markdown_html(markdown)
    return html_document("Class report", body, [h for h in headings if h[0] == 2])
