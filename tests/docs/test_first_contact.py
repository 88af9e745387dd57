"""Issue #21, first contact: the version, what a command wrote, a build's
progress and summary (and --quiet, --list), the version in the JSON; as
docs/commands.md ("What every command shares", "symdyn build") and
docs/index.md ("One problem, one sheet") say."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import symdyn

EX = Path(__file__).resolve().parents[2] / "examples"


def _run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "symdyn", *map(str, args)], capture_output=True,
                          text=True, timeout=300, cwd=cwd)


def test_version():
    proc = _run("--version")
    assert proc.returncode == 0 and proc.stdout.strip() == f"symdyn {symdyn.__version__}"
    assert symdyn.__version__ in _run("--help").stdout


def test_solve_says_what_it_wrote(tmp_path):
    out = tmp_path / "p1.md"
    proc = _run("solve", EX / "ps3/problem1.toml", "-o", out)
    assert proc.returncode == 0
    line, = proc.stderr.strip().splitlines()
    assert line == (f"symdyn: wrote {out} and its figures {tmp_path / 'p1-system.svg'}, "
                    f"{tmp_path / 'p1-graph.svg'}, {tmp_path / 'p1-v_M.svg'}")
    assert proc.stdout == ""
    quiet = _run("solve", EX / "ps3/problem1.toml", "-o", out, "-q")
    assert quiet.returncode == 0 and quiet.stderr == ""


def test_build_shows_progress_and_a_summary(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    for name in ("ps3/problem1", "ps3/problem2"):
        shutil.copy(EX / f"{name}.toml", src)
    proc = _run("build", src, "-o", tmp_path / "key", "--formats", "md")
    assert proc.returncode == 0 and proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert lines[:2] == ["symdyn: [1/2] problem1", "symdyn: [2/2] problem2"]
    written = sorted(p.name for p in (tmp_path / "key").iterdir())
    assert lines[2] == (f"symdyn: wrote {len(written)} files to {tmp_path / 'key'} "
                        "(the answer key, 2 sheets and their figures)")
    listed = _run("build", src, "-o", tmp_path / "key", "--formats", "md", "-q", "--list",
                  "--force")
    assert listed.stderr == ""
    assert sorted(Path(x).name for x in listed.stdout.split()) == written
    # nothing changed: nothing solved or written again
    again = _run("build", src, "-o", tmp_path / "key", "--formats", "md", "--list")
    assert again.returncode == 0 and again.stdout == ""
    assert again.stderr.strip() == (
        f"symdyn: nothing to rebuild in {tmp_path / 'key'} (2 problems unchanged since their "
        "outputs were written; --force rebuilds them)")


def test_the_json_result_names_the_version(tmp_path):
    proc = _run("solve", EX / "ps3/problem1.toml", "--format", "json")
    assert json.loads(proc.stdout)["symdyn_version"] == symdyn.__version__


def test_without_tex_live_a_pdf_build_says_so_and_writes_nothing(tmp_path):
    """README: the PDFs need TeX Live; without it the build stops with a
    message saying so and writes nothing (--formats md still works)."""
    import os

    src = tmp_path / "src"
    src.mkdir()
    shutil.copy(EX / "ps3/problem1.toml", src)
    bare = tmp_path / "bin"               # a PATH holding no pdflatex
    bare.mkdir()
    env = dict(os.environ, PATH=str(bare))
    proc = subprocess.run([sys.executable, "-m", "symdyn", "build", str(src), "-o",
                           str(tmp_path / "key")], capture_output=True, text=True, timeout=300,
                          env=env)
    assert proc.returncode == 1
    assert "PDF needs pdflatex (TeX Live)" in proc.stderr.splitlines()[-1]
    assert not (tmp_path / "key").exists()
    md = subprocess.run([sys.executable, "-m", "symdyn", "build", str(src), "-o",
                         str(tmp_path / "key"), "--formats", "md", "-q"], capture_output=True,
                        text=True, timeout=300, env=env)
    assert md.returncode == 0 and (tmp_path / "key" / "answer-key.md").is_file()


def test_help_lists_every_command():
    """docs/commands.md: symdyn --help names the version and every command."""
    out = _run("--help").stdout
    for name in ("solve", "check", "build", "variants", "grade", "draw", "schema"):
        assert name in out, name
