"""Moodle: a Moodle XML question file (``symdyn export --to moodle``).

``OUT/questions.xml`` holds, per problem, a category question
(``$course$/top/symdyn/<problem>``) and one embedded-answers (Cloze) question
per variant: the statement and the drawing of the system, then a
``{1:NUMERICAL:=value:tolerance}`` field for each numeric answer of each
output (the ODE's coefficients at the variant's values with the highest
derivative's coefficient 1, the values at 0+, the key figures); the general
feedback is the variant's worked solution in HTML (formulas in ``\\(...\\)``
for Moodle's MathJax filter), its figures attached as ``@@PLUGINFILE@@``
files in base64. One Cloze question per variant keeps a variant's parts
together: a quiz's "random question from category" then gives each student
one variant.

Moodle grades the numbers itself (no symdyn on its server); the formulas
(ODE, response, transfer function) are graded by PrairieLearn or
Gradescope, which run the checker.
"""

from __future__ import annotations

import base64
import xml.etree.ElementTree as ET

from ...presentation.text.usertext import html_literal, html_rich, html_text, plain_text
from .html import sheet_html

__all__ = ["moodle_files", "cloze_number", "number_text", "PENALTY"]

#: The share of a field's mark lost per wrong try (in an adaptive quiz).
PENALTY = "0.3333333"


def number_text(v):
    """A number as Moodle and QTI read it: plain decimal, 10 significant figures.

    >>> number_text(0.5), number_text(1.956011502714073), number_text(2e-07)
    ('0.5', '1.956011503', '0.0000002')
    """
    from decimal import Decimal
    text = format(Decimal(f"{v:.10g}"), "f")
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def cloze_number(value, tolerance):
    """A Cloze NUMERICAL field of one mark."""
    return f"{{1:NUMERICAL:={number_text(value)}:{number_text(tolerance)}}}"


def _text(parent, tag, content, fmt=None):
    el = ET.SubElement(parent, tag, **({"format": fmt} if fmt else {}))
    ET.SubElement(el, "text").text = content
    return el


def _attach(el, files):
    for name in sorted(files):
        f = ET.SubElement(el, "file", name=name, path="/", encoding="base64")
        f.text = base64.b64encode(files[name].encode("utf-8")).decode("ascii")


def _question_text(q, it):
    parts = [html_rich(it.statement)]
    if q.schematic:
        parts.append('<p><img src="@@PLUGINFILE@@/system.svg" alt="The system"></p>')
    parts.append("<p>Give each number to 3 significant figures or more (1 % is accepted). "
                 "Write each ODE with its highest derivative's coefficient 1.</p>")
    for y in q.outputs:
        a = it.answers[y]
        parts.append(f"<p><strong>{html_literal(y)}</strong></p><ul>")
        for n in a["numbers"]:
            unit = f" ({html_text(n['unit'])})" if n["unit"] else ""
            parts.append(f"<li>{html_text(n['label'])}{unit}: "
                         f"{cloze_number(n['value'], n['tolerance'])}</li>")
        parts.append("</ul>")
    return "\n".join(parts)


def _feedback(it):
    md_name = next((k for k in it.solution_md if k.endswith(".md")), None)
    if md_name is None:
        return "", {}
    figures = {k: v for k, v in it.solution_md.items() if k.endswith(".svg")}
    used = set()

    def src(name):
        used.add(name)
        return f"@@PLUGINFILE@@/{name}"

    html = sheet_html(it.solution_md[md_name], src)
    return html, {k: figures[k] for k in used if k in figures}


def moodle_files(questions):
    """``{"questions.xml": bytes}``."""
    quiz = ET.Element("quiz")
    for q in questions:
        cat = ET.SubElement(quiz, "question", type="category")
        _text(cat, "category", f"$course$/top/symdyn/{q.stem}")
        _text(cat, "info", f"{q.count} variants of {q.stem}.toml (seed {q.seed}), written by "
                           "symdyn export", "html")
        for it in q.items:
            el = ET.SubElement(quiz, "question", type="cloze")
            name = it.title         # a variant's title names it: "... (variant 01)"
            _text(el, "name", plain_text(name))
            qt = _text(el, "questiontext", _question_text(q, it), "html")
            if q.schematic:
                _attach(qt, {"system.svg": q.schematic})
            html, figures = _feedback(it)
            gf = _text(el, "generalfeedback", html, "html")
            _attach(gf, figures)
            ET.SubElement(el, "penalty").text = PENALTY
            ET.SubElement(el, "hidden").text = "0"
            ET.SubElement(el, "idnumber").text = f"symdyn-{q.stem}-{q.seed}-{it.id}"
    ET.indent(quiz)
    data = ET.tostring(quiz, encoding="utf-8", xml_declaration=True)
    return {"questions.xml": data + b"\n"}
