"""Every shell command the README and docs/ show is run, and does what the page
says: exit 0, or the exit code the page gives (``# exits 1``), and for a
transcript (a ``console`` block) exactly the output shown.

Each page runs in a folder of its own holding a copy of examples/, with
``symdyn`` being ``python -m symdyn`` of this interpreter. Two commands of the
README are not run as written: ``pip install X && COMMAND`` runs COMMAND (the
package is installed: these tests run in its environment), and ``python -m
pytest`` is this test suite itself. A page with a command that makes a PDF is
skipped, with the reason, where TeX Live is missing.

For time (most commands are a check of well under a second after the
interpreter's start and sympy's import), a plain ``symdyn ...`` command (no
pipe, redirection or other shell syntax; not ``build``, nor ``--jobs``: no
worker processes) runs in this process, as ``symdyn.cli.main(argv)`` with
argv split as the shell splits it, its stdout and stderr captured and its exit
code returned as the console entry point returns it; every other command runs
in bash. The pages whose commands all need bash (the README's, the
architecture's) run in a thread beside the others.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shlex
import shutil
import stat
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

from docblocks import PAGES, ROOT, commands

_PIP = re.compile(r"^pip install \S+ && (?P<rest>.+)$")
_TIMEOUT = 300


def _needs_tex(cmd):
    if re.search(r"\.pdf\b|--format pdf", cmd):
        return True
    if "symdyn build" in cmd:
        m = re.search(r"--formats\s+(\S+)", cmd)
        return m is None or "pdf" in m[1].split(",")
    return False


def _shim(folder):
    """A ``symdyn`` on PATH that is ``python -m symdyn`` of this interpreter."""
    bin_dir = folder / "bin"
    bin_dir.mkdir()
    exe = bin_dir / "symdyn"
    exe.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m symdyn "$@"\n')
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
    return bin_dir


def _argv(cmd):
    """The argv of a plain ``symdyn ...`` command that can run in this process,
    else None."""
    lexer = shlex.shlex(cmd, posix=True, punctuation_chars=True)
    lexer.whitespace_split = True
    try:
        tokens = list(lexer)
    except ValueError:
        return None
    if not tokens or tokens[0] != "symdyn" or "$" in cmd or "`" in cmd:
        return None
    if any(t and set(t) <= set("();<>|&") for t in tokens):
        return None
    if "build" in tokens[1:2] or any(t.startswith("--jobs") for t in tokens):
        return None
    return shlex.split(cmd)[1:]


def _in_process(argv, work):
    """``(exit code, stdout + stderr)`` of ``symdyn.cli.main(argv)`` run in ``work``."""
    from symdyn.cli import main

    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    os.chdir(work)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as exc:           # argparse: --version, --help, usage errors
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        os.chdir(old)
    return code, out.getvalue() + err.getvalue()


def _run_page(page, base, in_process=True):
    """Run a page's commands in order: ``(workdir, [(Command, run text, rc, output)])``,
    or ``(None, reason)`` when the page cannot be run here."""
    cmds = commands(page)
    if shutil.which("pdflatex") is None:
        tex = [c.text for c in cmds if _needs_tex(c.text)]
        if tex:
            return None, f"TeX Live missing: {page.name} runs {tex[0]!r}"
    work = base / page.stem
    work.mkdir()
    shutil.copytree(ROOT / "examples", work / "examples")
    env = dict(os.environ, PATH=f"{_shim(base / (page.stem + '-tools'))}{os.pathsep}"
               f"{os.environ.get('PATH', '')}")
    done = []
    for c in cmds:
        text = c.text
        m = _PIP.match(text)
        if m:
            text = m["rest"]
        if re.match(r"python3? -m pytest\b", text):
            done.append((c, text, None, "not run: the test suite itself"))
            continue
        argv = _argv(text) if in_process else None
        if argv is not None:
            done.append((c, text, *_in_process(argv, work)))
            continue
        proc = subprocess.run(["bash", "-c", text], cwd=work, env=env, capture_output=True,
                              text=True, timeout=_TIMEOUT)
        done.append((c, text, proc.returncode, proc.stdout + proc.stderr))
    return work, done


@pytest.fixture(scope="module")
def page_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("doc-commands")
    for page in PAGES:
        (base / (page.stem + "-tools")).mkdir()
    beside = [p for p in PAGES if all(_argv(c.text) is None for c in commands(p))]
    beside.sort(key=lambda p: p.name != "architecture.md")      # the longest first
    runs = {}
    with ThreadPoolExecutor(max_workers=1) as pool:
        futures = {p.name: pool.submit(_run_page, p, base, False) for p in beside}
        for page in PAGES:
            if page not in beside:
                runs[page.name] = _run_page(page, base)
        runs.update((name, f.result()) for name, f in futures.items())
    return runs


def _shown(lines):
    while lines and not lines[-1]:
        lines = lines[:-1]
    return "\n".join(lines)


def _got(out):
    return "\n".join(line.rstrip() for line in out.rstrip("\n").splitlines())


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_shell_command_of_the_page_does_what_it_says(page, page_runs):
    work, done = page_runs[page.name]
    if work is None:
        pytest.skip(done)
    faults = []
    for c, text, rc, out in done:
        where = f"{page.name}:{c.line}: {text}"
        if rc is None:
            continue
        if rc != c.exits:
            faults.append(f"{where}\n  exit {rc}, the page says {c.exits}\n  {out.strip()}")
        elif c.output is not None and _got(out) != _shown(c.output):
            faults.append(f"{where}\n  printed:\n{_got(out)}\n  the page shows:\n"
                          f"{_shown(c.output)}")
    assert not faults, "\n\n".join(faults)


def test_the_pages_show_commands():
    """The rule holds for something: the README's two set-up commands, and
    commands on the pages that describe them."""
    counts = {p.name: len(commands(p)) for p in PAGES}
    assert counts["README.md"] == 2
    for name in ("index.md", "commands.md", "checking.md", "course.md", "drawing.md",
                 "architecture.md"):
        assert counts[name] >= 1, name
    assert sum(counts.values()) >= 40


def test_the_readme_first_command_writes_what_it_says(page_runs):
    """README: the first command writes key/answer-key.md, each problem's sheet
    and figures (every key/... path its explanation names)."""
    work, done = page_runs["README.md"]
    if work is None:
        pytest.skip(done)
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    parts = text.split("```", 3)
    first, paragraph = parts[1], parts[2].strip().split("\n\n")[0]
    assert "symdyn build examples/ps3 -o key" in first
    named = re.findall(r"`(key/[^`]+)`", paragraph)
    assert "key/answer-key.md" in named and len(named) >= 4, named
    for rel in named:
        assert (work / rel).is_file(), rel
    sheets = {p.stem for p in (work / "examples" / "ps3").glob("*.toml")} - {"index"}
    for stem in sheets:
        for suffix in (".md", ".tex", ".pdf", "-graph.svg", "-system.svg"):
            assert (work / "key" / f"{stem}{suffix}").is_file(), (stem, suffix)
    assert (work / "key" / "answer-key.pdf").is_file()


def test_the_regenerate_command_writes_solutions_per_folder(page_runs):
    """Architecture: the regenerate command writes solutions/<folder>/, the
    seed set's key as solutions/ps3/answer-key.md."""
    work, done = page_runs["architecture.md"]
    if work is None:
        pytest.skip(done)
    for suffix in (".md", ".json", ".pdf", "-v_M.svg"):
        assert (work / "solutions" / "nonlinear" / f"seed_kinetic_friction{suffix}").is_file()
    for folder in ("ps3", "mechanical", "two-ports", "domains", "nonlinear", "routes",
                   "frequency"):
        sheets = {p.stem for p in (work / "examples" / folder).glob("*.toml")} - {"index"}
        out = work / "solutions" / folder
        assert (out / "answer-key.md").is_file() and (out / "answer-key.pdf").is_file()
        for stem in sheets:
            for suffix in (".md", ".tex", ".pdf", ".json"):
                assert (out / f"{stem}{suffix}").is_file(), (folder, stem, suffix)
