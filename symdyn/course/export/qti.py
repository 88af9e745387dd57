"""Canvas: a QTI 1.2 package (``symdyn export --to qti``).

``OUT/quizzes.zip`` is an IMS content package, laid out as Canvas exports
quizzes (and as text2qti writes them)::

    imsmanifest.xml                  one imsqti_xmlv1p2 resource per quiz, its meta file
                                     and figures as dependencies
    <quiz>/<quiz>.xml                the assessment: a text item (statement and figure),
                                     then one numerical_question per numeric answer
    <quiz>/assessment_meta.xml       Canvas's quiz settings (title, description, points)
    <quiz>/system.svg                the drawing of the system

One quiz per variant (Canvas has no per-student variant of a quiz: assign
each quiz to its students, ``assignments.csv`` of ``symdyn variants
--roster`` says whose it is). A numerical answer is right within its
tolerance (``vargte``/``varlte``, or exactly ``varequal``). The XML is
written with :mod:`xml.etree.ElementTree` (every text escaped by it), not
text2qti, whose own Markdown-like input would have to be made safe from the
problem file's text first.
"""

from __future__ import annotations

import hashlib
import xml.etree.ElementTree as ET

from ...presentation.text.usertext import html_literal, html_rich, html_text, plain_text
from .gradescope import zip_bytes
from .moodle import number_text

__all__ = ["qti_files", "QTI_NS", "MANIFEST_NS"]

QTI_NS = "http://www.imsglobal.org/xsd/ims_qtiasiv1p2"
MANIFEST_NS = "http://www.imsglobal.org/xsd/imsccv1p1/imscp_v1p1"
CANVAS_NS = "http://canvas.instructure.com/xsd/cccv1p0"
QTI_XSD = "http://www.imsglobal.org/xsd/ims_qtiasiv1p2p1.xsd"
_XSI = "http://www.w3.org/2001/XMLSchema-instance"


def _ident(*parts):
    """A stable identifier (Canvas keeps one per quiz and item across imports)."""
    return "g" + hashlib.sha256("\x00".join(map(str, parts)).encode("utf-8")).hexdigest()[:32]


def _meta(parent, fields):
    md = ET.SubElement(parent, "qtimetadata")
    for label, entry in fields:
        f = ET.SubElement(md, "qtimetadatafield")
        ET.SubElement(f, "fieldlabel").text = label
        ET.SubElement(f, "fieldentry").text = entry
    return md


def _item(section, ident, title, html, qtype, answer=None):
    item = ET.SubElement(section, "item", ident=ident, title=plain_text(title))
    im = ET.SubElement(item, "itemmetadata")
    _meta(im, [("question_type", qtype), ("points_possible", "0" if answer is None else "1"),
               ("assessment_question_identifierref", ident + "q")])
    pres = ET.SubElement(item, "presentation")
    mat = ET.SubElement(pres, "material")
    ET.SubElement(mat, "mattext", texttype="text/html").text = html
    if answer is None:
        return item
    value, tol = answer
    rs = ET.SubElement(pres, "response_str", ident="response1", rcardinality="Single")
    fib = ET.SubElement(rs, "render_fib", fibtype="Decimal")
    ET.SubElement(fib, "response_label", ident="answer1")
    rp = ET.SubElement(item, "resprocessing")
    out = ET.SubElement(rp, "outcomes")
    ET.SubElement(out, "decvar", maxvalue="100", minvalue="0", varname="SCORE",
                  vartype="Decimal")
    cond = ET.SubElement(rp, "respcondition", {"continue": "No"})
    cv = ET.SubElement(cond, "conditionvar")
    either = ET.SubElement(cv, "or")
    ET.SubElement(either, "varequal", respident="response1").text = number_text(value)
    both = ET.SubElement(either, "and")
    ET.SubElement(both, "vargte", respident="response1").text = number_text(value - tol)
    ET.SubElement(both, "varlte", respident="response1").text = number_text(value + tol)
    ET.SubElement(cond, "setvar", action="Set", varname="SCORE").text = "100"
    return item


def _xml(root):
    ET.indent(root)
    return ET.tostring(root, encoding="utf-8", xml_declaration=True) + b"\n"


def _assessment(q, it, quiz):
    title = it.title                # a variant's title names it: "... (variant 01)"
    root = ET.Element("questestinterop", {"xmlns": QTI_NS, "xmlns:xsi": _XSI,
                                          "xsi:schemaLocation": f"{QTI_NS} {QTI_XSD}"})
    a = ET.SubElement(root, "assessment", ident=quiz, title=plain_text(title))
    _meta(a, [("cc_maxattempts", "1")])
    sec = ET.SubElement(a, "section", ident="root_section")
    intro = html_rich(it.statement)
    if q.schematic:
        intro += f'\n<p><img src="$IMS-CC-FILEBASE$/{quiz}/system.svg" alt="The system"></p>'
    _item(sec, _ident(quiz, "statement"), "The problem", intro, "text_only_question")
    points = 0
    for y in q.outputs:
        for n in it.answers[y]["numbers"]:
            unit = f" ({html_text(n['unit'])})" if n["unit"] else ""
            html = (f"<p>{html_literal(y)}: {html_text(n['label'])}{unit}. Give 3 significant "
                    "figures or more (1 % is accepted).</p>")
            _item(sec, _ident(quiz, y, n["key"]), f"{y}: {n['key']}", html,
                  "numerical_question", (n["value"], n["tolerance"]))
            points += 1
    return _xml(root), points, title


def _assessment_meta(quiz, title, points, statement_html):
    root = ET.Element("quiz", {"xmlns": CANVAS_NS, "identifier": quiz})
    for tag, text in (("title", plain_text(title)), ("description", statement_html),
                      ("shuffle_answers", "false"), ("scoring_policy", "keep_highest"),
                      ("quiz_type", "assignment"), ("points_possible", str(points)),
                      ("allowed_attempts", "1")):
        ET.SubElement(root, tag).text = text
    return _xml(root)


def _manifest(quizzes):
    root = ET.Element("manifest", {"xmlns": MANIFEST_NS, "identifier": _ident(
        "manifest", *(k for k, _, _ in quizzes))})
    meta = ET.SubElement(root, "metadata")
    ET.SubElement(meta, "schema").text = "IMS Content"
    ET.SubElement(meta, "schemaversion").text = "1.1.3"
    ET.SubElement(root, "organizations")
    res = ET.SubElement(root, "resources")
    for quiz, title, extra in quizzes:
        r = ET.SubElement(res, "resource", identifier=quiz, type="imsqti_xmlv1p2")
        ET.SubElement(r, "file", href=f"{quiz}/{quiz}.xml")
        ET.SubElement(r, "dependency", identifierref=quiz + "m")
        for name in extra:
            ET.SubElement(r, "dependency", identifierref=_ident(quiz, name))
        meta_r = ET.SubElement(res, "resource", identifier=quiz + "m",
                               type="associatedcontent/imscc_xmlv1p1/"
                                    "learning-application-resource",
                               href=f"{quiz}/assessment_meta.xml")
        ET.SubElement(meta_r, "file", href=f"{quiz}/assessment_meta.xml")
        for name in extra:
            w = ET.SubElement(res, "resource", identifier=_ident(quiz, name),
                              type="webcontent", href=f"{quiz}/{name}")
            ET.SubElement(w, "file", href=f"{quiz}/{name}")
    return _xml(root)


def qti_files(questions):
    """``{"quizzes.zip": bytes}``."""
    inner, quizzes = {}, []
    for q in questions:
        for it in q.items:
            quiz = _ident("symdyn", q.stem, q.seed, it.id)
            xml, points, title = _assessment(q, it, quiz)
            inner[f"{quiz}/{quiz}.xml"] = xml
            inner[f"{quiz}/assessment_meta.xml"] = _assessment_meta(
                quiz, title, points, html_rich(it.statement))
            extra = []
            if q.schematic:
                inner[f"{quiz}/system.svg"] = q.schematic
                extra.append("system.svg")
            quizzes.append((quiz, title, extra))
    inner["imsmanifest.xml"] = _manifest(quizzes)
    return {"quizzes.zip": zip_bytes(inner)}
