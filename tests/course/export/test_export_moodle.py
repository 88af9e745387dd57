"""symdyn export --to moodle: Moodle XML parsed field by field (docs.moodle.org,
"Moodle XML format": a ``quiz`` of ``question`` elements; a ``category``
question's ``category/text``; an embedded-answers question is
``type="cloze"`` with ``name/text``, ``questiontext format="html"`` and its
``text``, ``generalfeedback`` and its ``text``, ``penalty``, ``hidden``;
files as ``<file name path encoding="base64">`` inside the text element's
parent, referenced as ``@@PLUGINFILE@@/name``; a Cloze field
``{1:NUMERICAL:=answer:tolerance}``), each number compared with ``symdyn solve
--format json`` of the variant's problem file.
"""

from __future__ import annotations

import base64
import re
import xml.etree.ElementTree as ET

from export_helpers import (COUNT, HOSTILE_NODE, close, course, expected_numbers,  # noqa: F401
                            exported, solve_json, values_of)

CLOZE = re.compile(r"\{(\d*):(NUMERICAL|NM):=([-0-9.]+):([0-9.]+)\}")
ANY_CLOZE = re.compile(r"\{\d*:[A-Z_]+:")


def _quiz(exported):
    return ET.parse(exported("moodle") / "questions.xml").getroot()


def test_every_field_moodle_needs(exported):
    quiz = _quiz(exported)
    assert quiz.tag == "quiz"
    questions = quiz.findall("question")
    cats = [q for q in questions if q.get("type") == "category"]
    assert [c.find("category/text").text for c in cats] == [
        "$course$/top/symdyn/hostile", "$course$/top/symdyn/problem1"]
    cloze = [q for q in questions if q.get("type") == "cloze"]
    assert len(cloze) == 1 + COUNT
    assert {q.get("type") for q in questions} == {"category", "cloze"}
    ids = set()
    for q in cloze:
        assert q.find("name/text").text
        qt = q.find("questiontext")
        assert qt.get("format") == "html" and qt.find("text").text
        gf = q.find("generalfeedback")
        assert gf.get("format") == "html" and "<h1>" in gf.find("text").text
        assert 0 <= float(q.find("penalty").text) <= 1
        assert q.find("hidden").text == "0"
        ids.add(q.find("idnumber").text)
        for el in (qt, gf):                      # every @@PLUGINFILE@@ has its file
            files = {f.get("name"): f for f in el.findall("file")}
            for name in re.findall(r"@@PLUGINFILE@@/([^\"]+)\"", el.find("text").text):
                f = files[name]
                assert f.get("encoding") == "base64" and f.get("path") == "/"
                assert base64.b64decode(f.text).lstrip().startswith(b"<svg")
    assert len(ids) == len(cloze)


def _variant_text(course, q, tmp_path):
    """The problem file of a Cloze question's variant (problem1's by its id)."""
    name = q.find("name/text").text
    m = re.search(r"\(variant (\d+)\)$", name)
    if m is None:
        return (course / "hostile.toml").read_text(encoding="utf-8")
    from symdyn.course.variants import draw_variants
    from symdyn.model.problem import load_problem
    from export_helpers import SEED
    vs = draw_variants(load_problem(course / "problem1.toml"), COUNT, SEED, stem="problem1")
    return next(v.text for v in vs if v.id == m.group(1))


def test_every_number_is_solve_jsons(exported, course, tmp_path):
    for i, q in enumerate(e for e in _quiz(exported).findall("question")
                          if e.get("type") == "cloze"):
        text = _variant_text(course, q, tmp_path)
        result = solve_json(text, tmp_path, f"v{i}.toml")
        want = expected_numbers(result, "v_M", values_of(text))
        fields = CLOZE.findall(q.find("questiontext/text").text)
        assert len(fields) == len(want)
        for (_, _, v, tol) in fields:
            assert any(close(float(v), w, 1e-8) for w in want.values()), v
            assert float(tol) > 0
        for w in want.values():
            assert any(close(float(v), w, 1e-8) for _, _, v, _ in fields), w


def test_a_hostile_statement_stays_text(exported):
    q = next(e for e in _quiz(exported).findall("question")
             if e.get("type") == "cloze" and e.find("name/text").text.startswith("Hostile"))
    assert "<script>" in q.find("name/text").text        # plain text: XML escapes it
    html = q.find("questiontext/text").text
    assert "<script" not in html and "<b>" not in html
    assert len(ANY_CLOZE.findall(html)) == len(CLOZE.findall(html))   # no code of the text's
    assert "{1:NUMERICAL:=0:0}" not in html and "&#123;1:NUMERICAL" in html
    assert "\\(x" not in html and "\\input" not in html and "]]>" not in html
    feedback = q.find("generalfeedback/text").text
    assert "<script" not in feedback and "<b>" not in feedback and "\\(x" not in feedback
    assert "n &lt;b&gt;&amp;&#123;1:NUMERICAL:=9:0&#125;" in feedback    # the node, as text
    assert HOSTILE_NODE not in feedback
