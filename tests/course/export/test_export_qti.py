"""symdyn export --to qti: the QTI 1.2 package's manifest and items validated
against the structure IMS QTI 1.2 and Canvas's importer read (an IMS content
package's ``imsmanifest.xml`` with one ``imsqti_xmlv1p2`` resource per
assessment, each file it names in the zip; a ``questestinterop`` of one
``assessment`` whose ``section`` holds ``item`` elements, each with
``itemmetadata/qtimetadata`` naming its Canvas ``question_type``, a
``presentation`` with ``material/mattext``, and for a numerical question a
``response_str/render_fib fibtype="Decimal"`` and a ``resprocessing`` that
sets SCORE 100 on ``varequal`` or ``vargte``/``varlte``), each number compared
with ``symdyn solve --format json`` of the variant's problem file.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
import zipfile

from export_helpers import (COUNT, SEED, close, course, expected_numbers,  # noqa: F401
                            exported, solve_json, values_of)

NS = {"m": "http://www.imsglobal.org/xsd/imsccv1p1/imscp_v1p1",
      "q": "http://www.imsglobal.org/xsd/ims_qtiasiv1p2",
      "c": "http://canvas.instructure.com/xsd/cccv1p0"}


def _package(exported):
    z = zipfile.ZipFile(exported("qti") / "quizzes.zip")
    return z, {n: z.read(n) for n in z.namelist()}


def _meta(el):
    return {f.find("q:fieldlabel", NS).text: f.find("q:fieldentry", NS).text
            for f in el.findall("q:qtimetadata/q:qtimetadatafield", NS)}


def _assessments(exported):
    z, files = _package(exported)
    manifest = ET.fromstring(files["imsmanifest.xml"])
    out = []
    for r in manifest.findall("m:resources/m:resource[@type='imsqti_xmlv1p2']", NS):
        out.append(ET.fromstring(files[r.find("m:file", NS).get("href")]))
    return out


def test_the_manifest_names_every_file(exported):
    z, files = _package(exported)
    manifest = ET.fromstring(files["imsmanifest.xml"])
    assert manifest.tag == f"{{{NS['m']}}}manifest" and manifest.get("identifier")
    assert manifest.find("m:metadata/m:schema", NS).text == "IMS Content"
    resources = manifest.findall("m:resources/m:resource", NS)
    ids = {r.get("identifier") for r in resources}
    assert len(ids) == len(resources)
    quizzes = [r for r in resources if r.get("type") == "imsqti_xmlv1p2"]
    assert len(quizzes) == 1 + COUNT
    for r in resources:
        for f in r.findall("m:file", NS):
            assert f.get("href") in files
        for d in r.findall("m:dependency", NS):
            assert d.get("identifierref") in ids
    for r in quizzes:
        meta = ET.fromstring(files[r.find("m:file", NS).get("href").rsplit("/", 1)[0]
                                   + "/assessment_meta.xml"])
        assert meta.tag == f"{{{NS['c']}}}quiz" and meta.find("c:title", NS).text
    named = {f.get("href") for r in resources for f in r.findall("m:file", NS)}
    assert named | {"imsmanifest.xml"} == set(files)


def test_every_item_is_a_qti_item(exported):
    for a in _assessments(exported):
        assessment = a.find("q:assessment", NS)
        assert a.tag == f"{{{NS['q']}}}questestinterop" and assessment.get("ident")
        items = assessment.findall("q:section/q:item", NS)
        assert _meta(items[0].find("q:itemmetadata", NS))["question_type"] == \
            "text_only_question"
        assert len(items) > 1 and len({i.get("ident") for i in items}) == len(items)
        for item in items[1:]:
            meta = _meta(item.find("q:itemmetadata", NS))
            assert meta["question_type"] == "numerical_question"
            assert meta["points_possible"] == "1"
            assert item.find("q:presentation/q:material/q:mattext", NS).get("texttype") == \
                "text/html"
            fib = item.find("q:presentation/q:response_str/q:render_fib", NS)
            assert fib.get("fibtype") == "Decimal"
            cond = item.find("q:resprocessing/q:respcondition", NS)
            assert cond.find("q:setvar", NS).text == "100"
            eq = float(cond.find("q:conditionvar/q:or/q:varequal", NS).text)
            lo = float(cond.find("q:conditionvar/q:or/q:and/q:vargte", NS).text)
            hi = float(cond.find("q:conditionvar/q:or/q:and/q:varlte", NS).text)
            assert lo < eq < hi


def test_every_number_is_solve_jsons(exported, course, tmp_path):
    from symdyn.course.variants import draw_variants
    from symdyn.model.problem import load_problem
    drawn = {v.id: v.text for v in draw_variants(load_problem(course / "problem1.toml"),
                                                 COUNT, SEED, stem="problem1")}
    for i, a in enumerate(_assessments(exported)):
        title = a.find("q:assessment", NS).get("title")
        m = re.search(r"\(variant (\d+)\)$", title)
        text = drawn[m.group(1)] if m else (course / "hostile.toml").read_text()
        want = expected_numbers(solve_json(text, tmp_path, f"q{i}.toml"), "v_M",
                                values_of(text))
        items = a.findall("q:assessment/q:section/q:item", NS)[1:]
        got = [float(it.find(".//q:varequal", NS).text) for it in items]
        assert len(got) == len(want)
        for w in want.values():
            assert any(close(g, w, 1e-8) for g in got), (title, w)


def test_a_hostile_statement_stays_text(exported):
    a = next(x for x in _assessments(exported)
             if x.find("q:assessment", NS).get("title").startswith("Hostile"))
    assert "<script>" in a.find("q:assessment", NS).get("title")      # an attribute: escaped
    for mt in a.iter(f"{{{NS['q']}}}mattext"):
        assert "<script" not in mt.text and "<b>" not in mt.text and "\\(x" not in mt.text
