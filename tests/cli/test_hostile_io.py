"""Hostile input and faults (issue #19, groups 1, 2 and 6): no leaks, no hangs,
no internal error, nothing lost.

Every hostile input is generated here (no junk files are checked in); every
file lives in ``tmp_path``.
"""

import errno
import os
import re
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from symdyn.presentation.problemset.build import job_count
from symdyn.cli import main
from symdyn.errors import LimitError, RenderError
from symdyn.presentation.text.latex import name_latex
from symdyn.model.problem import MAX_FILE_SIZE, load_problem
from symdyn.presentation.writers.render import render_latex, render_markdown
from symdyn.solution.solve import solve
from symdyn.presentation.writers.tex import run_latex
from symdyn.presentation.text.usertext import md_literal, md_math_text, tex_literal, tex_rich, xml_text

ROOT = Path(__file__).resolve().parents[2]
needs_tex = pytest.mark.skipif(shutil.which("pdflatex") is None, reason="TeX Live missing")
needs_pdftotext = pytest.mark.skipif(shutil.which("pdftotext") is None,
                                     reason="poppler-utils missing")

#: TeX that reads a file, loops, or runs a command, in every spelling of the issue
TEX_ATTACKS = [
    r"$\input{/etc/passwd}$",
    r"\input{/etc/passwd}",
    r"\csname @@input\endcsname /etc/passwd",
    r"\immediate\openin5=/etc/passwd \read5 to \x \x",
    r"^^5cinput{/etc/passwd}",
    r"$\def\x{\x}\x$",
    r"\gdef\y{\y}\y",
    r"\errmessage{\input{/etc/passwd}}",
    r"\immediate\write18{touch pwned}",
]
HTML_ATTACKS = ["<script>alert(1)</script>", '<img src=x onerror="alert(1)">',
                "[click](javascript:alert(1))", "a | b | c", "`code`", "x &amp; y"]
#: node names a problem file may hold (problem.py accepts any string)
ODD_NODES = ["a b", "a|b", "<b>", "$x$", "back\\slash", "50%", "#1", "{", "é ü ß", "Ω",
             "ctl\x01\x0b\x1bz", "new\nline", "amp&", "[x](y)"]


def _toml_str(s):
    """A TOML basic string holding ``s`` exactly."""
    out = []
    for c in s:
        if c == '"':
            out.append('\\"')
        elif c == "\\":
            out.append("\\\\")
        elif c.isprintable():
            out.append(c)
        else:
            out.append(f"\\u{ord(c):04x}" if ord(c) < 0x10000 else f"\\U{ord(c):08x}")
    return '"' + "".join(out) + '"'


def _problem(title="Mass and damper", statement="A step force.", node="1"):
    """A force source, a mass and a damper on node ``node``, as TOML text."""
    n = _toml_str(node)
    return f"""title = {_toml_str(title)}
statement = {_toml_str(statement)}

[parameters]
M = 5
b = 2
F = 10

[[element]]
kind = "force_source"
name = "F"
nodes = ["g", {n}]
input = "step"

[[element]]
kind = "mass"
name = "M"
nodes = [{n}]

[[element]]
kind = "damper"
name = "b"
nodes = [{n}, "g"]

[solve]
outputs = ["v_M"]
"""


def _write(path, text):
    path.write_text(text, encoding="utf-8")
    return path


def _solved(tmp_path, **kw):
    return solve(load_problem(_write(tmp_path / "p.toml", _problem(**kw))))


def _run(argv, capsys):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _assert_one_line_refusal(code, err, *words):
    assert code == 1, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "internal error" not in err and "Traceback" not in err
    for w in words:
        assert w in err, err


# --- 1. LaTeX, Markdown and SVG injection -------------------------------------

_TEX_ALLOWED = re.compile(r"\\textbackslash\{\}|\\textasciitilde\{\}|\\textasciicircum\{\}|"
                          r"\\[&%$#_{}]")


@settings(max_examples=300, deadline=None)
@given(st.text())
def test_no_text_passes_tex_or_markdown_escaping_raw(text):
    """Whatever a name holds, its LaTeX has no TeX special left (no command,
    group, math, comment, parameter, active or control character), its
    Markdown no HTML tag, link or table cell break, its XML only legal text."""
    tex = _TEX_ALLOWED.sub("", tex_literal(text))
    assert not re.search(r"[\\{}$&%#^_~\x00-\x1f\x7f]", tex), tex
    md = md_literal(text)
    assert not re.search(r"<[A-Za-z/!?]|(?<!\\)[|\[\]`]|\n", md.replace("\\\\", "")), md
    ET.fromstring(f"<t a=\"{xml_text(text)}\">{xml_text(text)}</t>")     # well-formed
    mt = md_math_text(text)
    assert "<" not in mt and "$" not in mt.replace("\\$", "") and "\n" not in mt


@pytest.mark.parametrize("attack", TEX_ATTACKS)
def test_title_statement_and_nodes_never_reach_tex_raw(tmp_path, attack):
    sol = _solved(tmp_path, title=f"Title {attack}", statement=f"Statement {attack}",
                  node=f"n {attack}")
    tex = render_latex(sol)
    for raw in (r"\input", r"\csname", r"\openin", r"\read", "^^5c", r"\def", r"\gdef",
                r"\errmessage", r"\write18", r"\x"):
        assert raw not in tex, raw
    # text is shown as typed (escaped), not dropped
    assert r"\textbackslash{}" in tex or "textasciicircum" in tex


def test_math_in_a_title_is_reprinted_by_the_sheet_printer(tmp_path):
    sol = _solved(tmp_path, title="Mass $M$ with $k_1/m$ and $F = M*a$, not $\\frac{1}{2}$")
    tex = render_latex(sol)
    assert r"Mass $M$ with $\frac{k_{1}}{m}$ and $F = M a$, not \$\textbackslash{}frac" in tex
    md = render_markdown(sol, None)[None]
    assert md.startswith(r"# Mass $M$ with $\frac{k_{1}}{m}$ and $F = M a$, not \$\\frac")


@needs_tex
@needs_pdftotext
def test_hostile_pdf_shows_the_text_and_no_file(tmp_path):
    """The issue's attacks typeset as the text they are: nothing of
    /etc/passwd in the PDF, no loop (the run ends well inside TEX_TIMEOUT)."""
    attacks = " ".join(TEX_ATTACKS)
    _write(tmp_path / "p.toml", _problem(title=r"Hostile $\input{/etc/passwd}$ title",
                                         statement=attacks, node=r"n $\input{/etc/passwd}$"))
    start = time.monotonic()
    code = main(["solve", str(tmp_path / "p.toml"), "-o", str(tmp_path / "p.pdf")])
    assert code == 0
    assert time.monotonic() - start < 60
    text = subprocess.run(["pdftotext", str(tmp_path / "p.pdf"), "-"], capture_output=True,
                          text=True, check=True).stdout
    assert r"Hostile $\input{/etc/passwd}$ title" in text
    assert "root:" not in text and not (tmp_path / "pwned").exists()


@needs_tex
def test_tex_is_sandboxed_time_limited_and_reports_one_line(tmp_path, monkeypatch):
    """Even raw TeX (never produced from a problem file) reads no file outside
    its scratch folder, runs no command, and a loop is killed with its whole
    process group; the message is TeX's first ``!`` line, no file content."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    doc = "\\documentclass{article}\\begin{document}%s\\end{document}"
    with pytest.raises(RenderError, match=r"^LaTeX failed: ! .*/etc/passwd") as exc:
        run_latex(doc % r"\input{/etc/passwd}")
    assert "root:" not in str(exc.value)
    with pytest.raises(RenderError) as exc:
        run_latex(doc % r"\immediate\openin5=/etc/passwd \read5 to \x \errmessage{\x}")
    assert "root:" not in str(exc.value) and "\n" not in str(exc.value)
    pdf, log = run_latex(doc % (r"\immediate\write18{touch %s}ok" % (tmp_path / "pwned")))
    assert pdf.startswith(b"%PDF") and not (tmp_path / "pwned").exists()
    start = time.monotonic()
    with pytest.raises(LimitError, match="did not finish within 3 s"):
        run_latex(doc % r"\def\x{\x}\x", timeout=3)
    assert time.monotonic() - start < 20
    time.sleep(0.5)
    left = [p for p in _processes() if _cwd(p).startswith(str(tmp_path))]
    assert not left, left                       # no TeX still spinning in the scratch folder
    assert not list(tmp_path.glob("symdyn-*"))  # scratch folders removed


def test_markdown_escapes_html_links_and_table_cells(tmp_path):
    attack = " ".join(HTML_ATTACKS)
    sol = _solved(tmp_path, title=f"T {attack}", statement=f"S {attack}\n# heading\n- item",
                  node=f"n {attack}")
    files = render_markdown(sol, str(tmp_path / "p.md"))
    md = files[tmp_path / "p.md"]
    assert "<script" not in md and "<img" not in md
    assert not re.search(r"(?<!\\)\]\(javascript:", md)          # "\]" is an escaped bracket
    assert "\n# heading" not in md and "\n- item" not in md
    rows = [ln for ln in md.splitlines() if ln.startswith("| ") and "source" in ln]
    assert rows
    for row in rows:     # 7 columns: 8 unescaped bars, whatever the node is called
        assert len(re.findall(r"(?<!\\)\|", row)) == 8, row
    for p, data in files.items():
        if str(p).endswith(".svg"):
            ET.fromstring(data)


@pytest.mark.parametrize("node", ODD_NODES)
def test_odd_node_names_in_every_format(tmp_path, node):
    sol = _solved(tmp_path, node=node)
    files = render_markdown(sol, str(tmp_path / "p.md"))
    for p, data in files.items():
        if str(p).endswith(".svg"):
            ET.fromstring(data)               # well-formed XML, whatever the name
    md = files[tmp_path / "p.md"]
    assert not re.search(r"[\x00-\x08\x0b-\x1f\x7f]", md)
    for row in [ln for ln in md.splitlines() if ln.startswith("| F |")]:
        assert len(re.findall(r"(?<!\\)\|", row)) == 8, row
    tex = render_latex(sol)
    assert not re.search(r"[\x00-\x08\x0b-\x1f\x7f]", tex)
    body = tex.split("\\begin{document}", 1)[1]
    assert body.count("{") - body.count("\\{") == body.count("}") - body.count("\\}")


def test_names_that_are_no_identifier_still_print_safely():
    # problem.py's name check accepts a trailing newline ("M\n"); it prints as M
    assert name_latex("M\n") == "M" and name_latex("v_M\n") == "v_{M}"
    assert tex_rich("a\x01b") == "a?b"


# --- 2. Paths and output files --------------------------------------------------

def test_output_that_is_the_input_is_refused(tmp_path, capsys):
    prob = _write(tmp_path / "self.toml", _problem())
    before = prob.read_bytes()
    code, _, err = _run(["solve", prob, "-o", prob], capsys)
    _assert_one_line_refusal(code, err, "input file")
    (tmp_path / "link.md").symlink_to(prob)
    code, _, err = _run(["solve", prob, "-o", tmp_path / "link.md"], capsys)
    _assert_one_line_refusal(code, err, "input file")
    assert prob.read_bytes() == before


def test_outputs_that_are_no_regular_file_are_refused(tmp_path, capsys):
    prob = _write(tmp_path / "p.toml", _problem())
    code, _, err = _run(["solve", prob, "-o", os.devnull], capsys)
    _assert_one_line_refusal(code, err, "not a regular file")
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)          # never replaced
    os.mkfifo(tmp_path / "fifo.md")
    code, _, err = _run(["solve", prob, "-o", tmp_path / "fifo.md"], capsys)
    _assert_one_line_refusal(code, err, "not a regular file")
    (tmp_path / "dir.md").mkdir()
    code, _, err = _run(["solve", prob, "-o", tmp_path / "dir.md"], capsys)
    _assert_one_line_refusal(code, err, "is a folder")
    for under in (prob / "x.md", prob / "a" / "b" / "x.md"):
        code, _, err = _run(["solve", prob, "-o", under], capsys)
        _assert_one_line_refusal(code, err, "is a file, not a folder")
    code, _, err = _run(["build", tmp_path, "-o", prob, "--formats", "md"], capsys)
    _assert_one_line_refusal(code, err, "is a file, not a folder")


@pytest.mark.parametrize("mask", [0o022, 0o027, 0o077])
def test_new_files_follow_the_umask(tmp_path, capsys, mask):
    prob = _write(tmp_path / "p.toml", _problem())
    old = os.umask(mask)
    try:
        code, _, err = _run(["solve", prob, "-o", tmp_path / "out.md"], capsys)
    finally:
        os.umask(old)
    assert code == 0, err
    for p in tmp_path.glob("out*"):
        assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~mask, p


def test_figure_links_survive_odd_file_names(tmp_path, capsys):
    prob = _write(tmp_path / "p.toml", _problem())
    out = tmp_path / "my sheet\n(1).md"
    code, _, err = _run(["solve", prob, "-o", out], capsys)
    assert code == 0, err
    md = out.read_text(encoding="utf-8")
    links = re.findall(r"!\[[^\]]*\]\(([^)\s]+)\)", md)
    assert links and all((tmp_path / _unquote(x)).is_file() for x in links), links


def _unquote(x):
    import urllib.parse
    return urllib.parse.unquote(x)


def test_build_refuses_a_problem_named_like_the_key(tmp_path, capsys):
    src = tmp_path / "set"
    src.mkdir()
    _write(src / "answer-key.toml", _problem())
    _write(src / "other.toml", _problem())
    code, _, err = _run(["build", src, "-o", tmp_path / "out", "--formats", "md"], capsys)
    _assert_one_line_refusal(code, err, "answer-key.toml", "answer key")
    assert not (tmp_path / "out").exists()


def test_problem_files_are_read_only_when_regular_and_small(tmp_path, capsys):
    sparse = tmp_path / "sparse.toml"
    with open(sparse, "wb") as fh:
        fh.truncate(3 * 1024 ** 3)              # 3 GB, sparse: must not be read
    for path, words in ((os.devnull, ["not a regular file"]), ("/dev/zero", ["not a regular"]),
                        (tmp_path, ["not a regular file"]),
                        (sparse, [f"larger than {MAX_FILE_SIZE}"])):
        if not os.path.exists(path):
            continue
        start = time.monotonic()
        code, _, err = _run(["solve", path], capsys)
        _assert_one_line_refusal(code, err, *words)
        assert time.monotonic() - start < 10
    os.mkfifo(tmp_path / "fifo.toml")               # a FIFO must not block: a subprocess
    proc = subprocess.run([sys.executable, "-m", "symdyn", "solve", str(tmp_path / "fifo.toml")],
                          capture_output=True, text=True, timeout=60, env=_env(tmp_path))
    _assert_one_line_refusal(proc.returncode, proc.stderr, "not a regular file")


@pytest.mark.parametrize("template, words", [
    ("ok\n{% if %}\n", ["sheet.md.j2:2", "template error"]),
    ("a\nb\n{{ nothing.here }}\n", ["sheet.md.j2:3", "'nothing' is undefined"]),
    ("{% include '../../etc/passwd' %}\n", ["sheet.md.j2:1", "not found", "template folders"]),
    ("{% include '/etc/passwd' %}\n", ["sheet.md.j2:1", "not found"]),
    ("{{ 1 / 0 }}\n", ["sheet.md.j2:1", "ZeroDivisionError"]),
])
def test_template_faults_name_the_template_and_line(tmp_path, capsys, template, words):
    prob = _write(tmp_path / "p.toml", _problem())
    (tmp_path / "tpl").mkdir()
    _write(tmp_path / "tpl" / "sheet.md.j2", template)
    code, out, err = _run(["solve", prob, "--templates", tmp_path / "tpl"], capsys)
    _assert_one_line_refusal(code, err, *words)
    assert "root:" not in out + err


def test_file_system_faults_are_one_line_and_leave_nothing(tmp_path, capsys, monkeypatch):
    import symdyn.presentation.writers.files
    prob = _write(tmp_path / "p.toml", _problem())

    def full(*a, **k):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    monkeypatch.setattr(symdyn.presentation.writers.files.os, "replace", full)
    code, _, err = _run(["solve", prob, "-o", tmp_path / "out.md"], capsys)
    _assert_one_line_refusal(code, err, "out", "No space left on device")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.toml"]    # no temporary file

    def read_only(*a, **k):
        raise OSError(errno.EROFS, os.strerror(errno.EROFS))
    monkeypatch.setattr(symdyn.presentation.writers.files.tempfile, "mkstemp", read_only)
    code, _, err = _run(["solve", prob, "-o", tmp_path / "out.md"], capsys)
    _assert_one_line_refusal(code, err, "out", "Read-only file system")


# --- 6. Signals and interrupted builds -----------------------------------------

def _env(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    tmp = tmp_path / "tmp"
    tmp.mkdir(exist_ok=True)
    env["TMPDIR"] = str(tmp)                  # the build's scratch folders land here
    return env


def _processes():
    return [int(p) for p in os.listdir("/proc") if p.isdigit()]


def _cwd(pid):
    try:
        return os.readlink(f"/proc/{pid}/cwd")
    except OSError:
        return ""


def _stat(pid):
    """``(ppid, state, start time)`` of a process, or None."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return int(fields[1]), fields[0], fields[19]


def _descendants(root):
    """``{pid: start time}`` of every live descendant of ``root``."""
    children = {}
    for pid in _processes():
        s = _stat(pid)
        if s:
            children.setdefault(s[0], []).append((pid, s[2]))
    out, todo = {}, [root]
    while todo:
        for pid, start in children.get(todo.pop(), []):
            out[pid] = start
            todo.append(pid)
    return out


def _chain(n, i):
    """A chain of n masses with springs and dampers, a step force on the first."""
    lines = [f'title = "Chain {i}"', "[parameters]", "F = 1"]
    for k in range(1, n + 1):
        lines += [f"m{k} = {k + i}", f"k{k} = {2 * k + 1}", f'b{k} = "{k}/{i + 2}"']
    els = [("force_source", "F", ["g", "1"], 'input = "step"')]
    for k in range(1, n + 1):
        nxt = str(k + 1) if k < n else "g"
        els += [("mass", f"m{k}", [str(k)], ""), ("spring", f"k{k}", [str(k), nxt], ""),
                ("damper", f"b{k}", [str(k), nxt], "")]
    for kind, name, nodes, extra in els:
        lines += ["[[element]]", f'kind = "{kind}"', f'name = "{name}"',
                  "nodes = [" + ", ".join(f'"{x}"' for x in nodes) + "]", extra]
    return "\n".join(lines + ["[solve]", f'outputs = ["x_m{n}"]']) + "\n"


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="needs /proc")
@pytest.mark.parametrize("sig, code, jobs", [(signal.SIGTERM, 143, 2), (signal.SIGINT, 130, 2),
                                             (signal.SIGTERM, 143, 1)])
def test_interrupted_build_cleans_up(tmp_path, sig, code, jobs):
    """SIGTERM/SIGINT in the middle of `build`: exit 128 + signal, workers and
    their TeX gone, no temporary file or scratch folder left, an existing
    output untouched."""
    src, out = tmp_path / "set", tmp_path / "out"
    src.mkdir()
    out.mkdir()
    fmt = "md,pdf" if shutil.which("pdflatex") else "md"
    for i in range(8 if "pdf" in fmt else 24):
        _write(src / f"p{i}.toml", _chain(3, i))
    (out / "p0.md").write_text("an earlier sheet\n")
    env = _env(tmp_path)
    proc = subprocess.Popen([sys.executable, "-m", "symdyn", "build", str(src), "-o", str(out),
                             "--formats", fmt, "--jobs", str(jobs)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_sigint)
    seen, deadline = {}, time.monotonic() + 60
    want = "pdflatex" if "pdf" in fmt else None
    ready_at = None
    while time.monotonic() < deadline and proc.poll() is None:
        seen.update(_descendants(proc.pid))
        # interrupted while TeX runs, or (Markdown only) while problems are solved
        busy = any(want in _cmdline(p) for p in seen) if want else \
            sum(_cpu_seconds(p) for p in [proc.pid, *seen]) > 2.5
        if busy and ready_at is None:
            ready_at = time.monotonic() + 0.3
        if ready_at is not None and time.monotonic() >= ready_at:
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the build ended before it could be interrupted"
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    assert "Traceback" not in err and "internal error" not in err
    # the workers are stopped, not orphaned: they are gone within a few
    # seconds of the command's exit (a loaded machine reaps them slowly)
    until = time.monotonic() + 5
    while True:
        alive = [p for p, start in seen.items()
                 if (s := _stat(p)) and s[2] == start and s[1] != "Z"]
        if not alive and not list(Path(env["TMPDIR"]).iterdir()) or time.monotonic() > until:
            break
        time.sleep(0.1)
    assert not alive, [(p, _cmdline(p)) for p in alive]
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]
    assert not list(Path(env["TMPDIR"]).iterdir())
    assert (out / "p0.md").read_text() == "an earlier sheet\n"


def _default_sigint():
    """In the child: SIGINT as a terminal sends it (a shell may have ignored it)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _cpu_seconds(pid):
    try:
        with open(f"/proc/{pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _cmdline(pid):
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as fh:
            return fh.read().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def test_jobs_are_capped(tmp_path, capsys):
    assert job_count(100000) <= min(os.cpu_count() or 1, 64)
    assert job_count(100000, 3) <= 3 and job_count(1) == 1
    src = tmp_path / "set"
    src.mkdir()
    for i in range(2):
        _write(src / f"p{i}.toml", _problem(title=f"P{i}"))
    start = time.monotonic()
    code, _, err = _run(["build", src, "-o", tmp_path / "out", "--formats", "md",
                         "--jobs", "100000"], capsys)
    assert code == 0, err
    assert time.monotonic() - start < 120
    if (os.cpu_count() or 1) < 100000:
        assert "capped" in err
    code, _, err = _run(["build", src, "-o", tmp_path / "out", "--jobs", "0"], capsys)
    assert code == 2


def test_an_answer_file_that_is_a_fifo_is_refused_not_waited_on(tmp_path, capsys):
    """`check --state-equations @FILE`: a FIFO would block a plain open()
    for ever; it is refused unopened, like a problem file."""
    fifo = tmp_path / "answer"
    os.mkfifo(fifo)
    problem = Path(__file__).resolve().parents[2] / "examples" / "ps3/problem1.toml"
    code = subprocess.run([sys.executable, "-m", "symdyn", "check", str(problem),
                           "--state-equations", f"@{fifo}"], capture_output=True, text=True,
                          timeout=60)
    assert code.returncode == 2
    assert "not a regular file" in code.stderr and str(fifo) in code.stderr
    big = tmp_path / "big.txt"
    big.write_text("x" * 30_000)
    code = subprocess.run([sys.executable, "-m", "symdyn", "check", str(problem),
                           "--state-equations", f"@{big}"], capture_output=True, text=True,
                          timeout=60)
    assert code.returncode == 2 and "larger than" in code.stderr
