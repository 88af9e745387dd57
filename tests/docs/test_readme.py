"""What the README and docs/ claim is true: the README is a short front page
with the two set-up commands at the top, a picture of a sheet, a table of
every command, links that resolve and the package's real dependencies; the
docs' Python blocks run and give each commented value; their TOML blocks are
problem files that solve (or the index and rubric files they say they are);
every synopsis line parses; every path of the package and every dotted module
they name exists; every finding kind is listed."""

from __future__ import annotations

import ast
import re
import shlex
import tomllib

import pytest

from docblocks import DOCS, PAGES, ROOT, blocks

README = ROOT / "README.md"


def _readme():
    return README.read_text(encoding="utf-8")


# --- the front page ------------------------------------------------------------------

def test_readme_is_a_short_front_page():
    assert len(_readme().splitlines()) <= 250
    assert not (ROOT / "README.md.orig").exists()


def test_readme_starts_with_the_two_set_up_commands():
    text = _readme()
    first = blocks(README)[0]
    assert first.lang == "sh" and text.index("```sh") < text.index("\n## ")
    assert first.text.splitlines() == [
        "pip install . && symdyn build examples/ps3 -o key",
        "pip install '.[test]' && python -m pytest -p no:cacheprovider"]
    # the TeX Live explanation: .ci/run installs it, PDF tests are skipped with a reason
    head = text[:text.index("\n## ")]
    for words in (".ci/run", "texlive-latex-base", "skipped", "TeX Live missing"):
        assert words in head, words
    assert "texlive-latex-base" in (ROOT / ".ci" / "run").read_text(encoding="utf-8")


def test_readme_shows_a_sheet():
    links = re.findall(r"!\[[^\]]+\]\(([^)]+)\)", _readme())
    assert links == ["docs/img/sheet.png"]
    png = (ROOT / "docs" / "img" / "sheet.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def _table_commands():
    text = _readme()
    table = text.split("## Commands", 1)[1].split("\n## ", 1)[0]
    return [m for m in re.findall(r"^\| `symdyn ([^`]*)`", table, re.M)]


def test_readme_table_has_every_command_once():
    """One line per command of the parser (and --version), each line's
    command as the parser reads it."""
    from symdyn.cli import _parser

    parser = _parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    rows = _table_commands()
    names = [r.split()[0] for r in rows]
    assert sorted(names) == sorted([*sub.choices, "--version"])
    for row in rows:
        if row == "--version":
            continue
        args = [{"PROBLEM.toml": "p.toml", "N": "3", "S": "1"}.get(a, a)
                for a in shlex.split(row)]
        parser.parse_args(args)


def test_readme_links_resolve():
    for target in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", _readme()):
        assert not target.startswith(("http:", "https:")), target
        assert (ROOT / target).exists(), target
    linked = set(re.findall(r"\]\(docs/([\w-]+\.md)\)", _readme()))
    assert linked == {p.name for p in DOCS.glob("*.md")}


def _names(text):
    return [re.split(r"[<>=!~;\[ ]", x.strip(), maxsplit=1)[0].lower() for x in text]


def _listed(section, lead):
    """The backticked names of the list after ``lead`` in a README section."""
    part = _readme().split(f"## {section}", 1)[1].split("\n## ", 1)[0]
    part = part.split(lead, 1)[1].split("\n\n", 2)[1]
    return [m.lower() for m in re.findall(r"^\* `([\w-]+)`", part, re.M)]


def test_readme_dependencies_are_pyproject_s():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert sorted(_listed("Dependencies", "these packages")) == sorted(
        _names(project["dependencies"]))
    assert sorted(_listed("Dependencies", "The tests add")) == sorted(
        _names(project["optional-dependencies"]["test"]))


# --- the docs' code blocks -----------------------------------------------------------

def _python_blocks():
    return [b for p in PAGES for b in blocks(p, "python")]


def test_every_python_block_runs_and_gives_its_commented_values(monkeypatch):
    """Each line without a comment runs; each line with one is evaluated and
    compared with the comment (a literal, a printed expression, a list that
    ends ``...]`` as a prefix, or the ODE's ``[lhs], {rhs}``)."""
    monkeypatch.chdir(ROOT)
    checked = 0
    found = _python_blocks()
    assert found
    for block in found:
        env: dict = {}
        for line in block.text.splitlines():
            code, _, comment = line.partition("#")
            code, comment = code.strip(), comment.strip()
            if not code:
                continue
            if not comment:
                exec(code, env)  # noqa: S102 - the docs' own example
                continue
            got = eval(code, env)  # noqa: S307
            if isinstance(got, tuple) and len(got) == 2 and hasattr(got[0], "__iter__") \
                    and isinstance(got[1], dict):
                got = ([str(c) for c in got[0]], {k: [str(c) for c in v] for k, v in got[1].items()})
                want = (re.findall(r"\w+", comment.split("]")[0]),
                        {k: v.split(", ") for k, v in
                         re.findall(r'"(\w+)": \[([^\]]*)\]', comment)})
                assert got == want, (line, got)
            elif comment.endswith("...]"):
                prefix = ast.literal_eval(comment.replace(", ...]", "]"))
                assert list(got)[:len(prefix)] == prefix, (line, got)
            else:
                try:
                    want = ast.literal_eval(comment)
                except (ValueError, SyntaxError):
                    want = comment                  # an expression, compared as printed
                if isinstance(want, str) and not isinstance(got, str):
                    got = str(got)
                assert got == want, (line, got, want)
            checked += 1
    assert checked >= 8


def test_every_toml_block_is_what_it_says(tmp_path):
    """A problem file (it has elements) parses, passes the schema and solves,
    verified; an index file (it has [[problem]]) orders a copy of the seed
    set; a rubric (it has [deduct]) is read by grade's reader."""
    import shutil

    import jsonschema

    import symdyn
    from symdyn.course.rubric import read_rubric
    from symdyn.presentation.writers.problem_schema import problem_schema
    from symdyn.presentation.problemset.order import problem_set    # symdyn build's reader

    kinds = []
    for i, block in enumerate(b for p in PAGES for b in blocks(p, "toml")):
        data = tomllib.loads(block.text)
        where = f"{block.page.name}:{block.line}"
        if "element" in data:
            path = tmp_path / f"block{i}.toml"
            path.write_text(block.text, encoding="utf-8")
            jsonschema.validate(data, problem_schema())
            assert symdyn.solve(symdyn.load_problem(path)).outputs, where
            kinds.append("problem")
        elif "problem" in data:
            folder = tmp_path / f"set{i}"
            shutil.copytree(ROOT / "examples" / "ps3", folder)
            (folder / "index.toml").write_text(block.text, encoding="utf-8")
            pset = problem_set(folder)
            listed = [e["file"] for e in data["problem"]]
            assert [p.name for p in pset.paths][:len(listed)] == listed, where
            assert pset.title == data.get("title"), where
            kinds.append("index")
        elif "deduct" in data:
            path = tmp_path / f"rubric{i}.toml"
            path.write_text(block.text, encoding="utf-8")
            read_rubric(path)
            kinds.append("rubric")
        else:
            raise AssertionError(f"{where}: a TOML block that is no problem, index or rubric")
    assert kinds.count("problem") >= 5 and "index" in kinds and "rubric" in kinds


def test_the_shipped_course_files_are_read_by_their_readers():
    from symdyn.course.grade import read_answers
    from symdyn.course.roster import read_roster
    from symdyn.course.rubric import read_rubric

    course = ROOT / "examples" / "course"
    assert len(read_roster(course / "students.csv")) == 6
    answers = read_answers(course / "answers.csv")
    assert {a.kind for a in answers} == {"ode", "response"} and len(answers) == 12
    assert read_rubric(course / "rubric.toml").points == 2


def _synopsis_lines():
    """The ``symdyn`` lines of the ``text`` blocks, continuation lines joined."""
    for page in PAGES:
        for block in blocks(page, "text"):
            line = None
            for raw in block.text.splitlines() + [""]:
                if raw.startswith((" ", "\t")) and line is not None:
                    line += " " + raw.strip()
                    continue
                if line is not None:
                    yield page, line
                line = raw.strip() if raw.startswith("symdyn ") else None


def _concrete(line):
    """A synopsis line with its options taken out, the first of each
    alternative and the placeholders given a value."""
    line = line.split(" # ")[0]
    while re.search(r"\[[^\[\]]*\]", line):
        line = re.sub(r"\[[^\[\]]*\]", "", line)
    line = re.sub(r"\(([^()|]*?)\s*\|[^()]*\)", r"\1", line)
    args = shlex.split(line)[1:]
    values = {"PROBLEM.toml": "p.toml", "KIND": "--ode", "N": "3", "S": "1"}
    return [values.get(a, a) for a in args]


def test_every_synopsis_line_parses():
    from symdyn.cli import _parser

    seen = 0
    for page, line in _synopsis_lines():
        args = _concrete(line)
        if args in (["--version"], ["--help"]):
            continue
        try:
            _parser().parse_args(args)
        except SystemExit:
            raise AssertionError(f"{page.name}: {line!r} does not parse as {args}") from None
        seen += 1
    assert seen >= 15


# --- names the docs use --------------------------------------------------------------

#: architecture.md describes the package's stages as planned (some are coming)
_PLAN = {"architecture.md"}


def _prose(page):
    return page.read_text(encoding="utf-8")


def test_every_package_path_the_docs_name_exists():
    """symdyn/..., tests/..., benchmarks/..., examples/... and templates/ paths
    (not architecture.md, which maps the stages as planned)."""
    missing = []
    for page in PAGES:
        if page.name in _PLAN:
            continue
        for path in re.findall(r"(?<![\w/.-])((?:symdyn|tests|benchmarks|examples|templates)"
                               r"/[\w./-]*[\w/])", _prose(page)):
            if "$" in path or path.startswith("examples/course/") and path.endswith("/"):
                continue
            if not (ROOT / path).exists():
                missing.append(f"{page.name}: {path}")
    assert not missing, missing


def test_every_dotted_module_the_docs_name_imports():
    import importlib

    missing = []
    for page in PAGES:
        if page.name in _PLAN:
            continue
        for name in set(re.findall(r"`(symdyn(?:\.\w+)+)", _prose(page))):
            parts = name.split(".")
            for k in range(len(parts), 0, -1):
                try:
                    obj = importlib.import_module(".".join(parts[:k]))
                except ImportError:
                    continue
                try:
                    for attr in parts[k:]:
                        obj = getattr(obj, attr)
                except AttributeError:
                    missing.append(f"{page.name}: {name}")
                break
            else:
                missing.append(f"{page.name}: {name}")
    assert not missing, missing


def test_every_finding_kind_is_in_the_checking_page():
    from symdyn.checker.verdict import FINDING_KINDS

    table = (DOCS / "checking.md").read_text(encoding="utf-8").split("## The finding kinds")[1]
    listed = re.findall(r"^\| `(\w+)` \|", table, re.M)
    assert sorted(listed) == sorted(FINDING_KINDS)


def test_every_verdict_of_grade_is_in_the_course_page():
    from symdyn.course.grade import VERDICTS

    text = (DOCS / "course.md").read_text(encoding="utf-8")
    for verdict in VERDICTS:
        assert f"`{verdict}`" in text, verdict


def test_every_problem_file_key_is_in_the_problem_file_page():
    from symdyn.presentation.writers.problem_schema import problem_schema

    text = (DOCS / "problem-file.md").read_text(encoding="utf-8")
    schema = problem_schema()
    for key in schema["properties"]:
        assert f"`{key}`" in text or f"`[{key}]`" in text or f"`[[{key}]]`" in text, key
    keys = set()
    for branch in schema["properties"]["element"]["items"]["allOf"]:
        keys |= set(branch["then"]["properties"])
        keys |= set(branch["then"]["properties"]["kind"]["enum"])
    for key in sorted(keys):
        assert f"`{key}`" in text, key


def _fields(page, heading):
    """The backticked names in the first column of the table under a heading."""
    text = (DOCS / page).read_text(encoding="utf-8").split(f"\n## {heading}\n", 1)[1]
    table = text.split("\n#", 1)[0]
    names = []
    for row in re.findall(r"^\| (.+?) \|", table, re.M):
        names += [n.rstrip("[]") for n in re.findall(r"`([\w-]+(?:\[\])?)`", row)]
    return names


def test_the_json_page_has_every_field():
    """docs/json.md's tables name exactly the fields of the key's and the
    student's JSON (top level, each output)."""
    import json

    import symdyn

    problem = symdyn.load_problem(ROOT / "examples" / "ps3" / "problem1.toml")
    sol = symdyn.solve(problem)
    key = symdyn.to_json(sol)
    assert sorted(_fields("json.md", "The whole result")) == sorted(key)
    assert sorted(_fields("json.md", "Each output")) == sorted(key["outputs"][0])
    student = json.loads(symdyn.render_solution(sol, "json", audience="student")[None])
    assert sorted(_fields("json.md", "The student's JSON")) == sorted(student)


def test_the_json_page_has_every_frequency_field():
    """The tables under "The frequency response" name exactly the fields of a
    sinusoidally forced output's frequency_response, and the two beside it."""
    import symdyn

    sol = symdyn.solve(symdyn.load_problem(ROOT / "examples" / "frequency" /
                                           "forced_oscillator.toml"))
    out = symdyn.to_json(sol)["outputs"][0]
    names = _fields("json.md", "The frequency response")
    assert sorted(names) == sorted(list(out["frequency_response"]) +
                                   ["steady_state", "transient"])
    ps3 = symdyn.to_json(symdyn.solve(symdyn.load_problem(ROOT / "examples" / "ps3" /
                                                          "problem1.toml")))
    assert set(out) - set(ps3["outputs"][0]) == {"frequency_response", "steady_state",
                                                 "transient"}
