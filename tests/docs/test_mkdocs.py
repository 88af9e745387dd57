"""docs/ builds as a site with ``mkdocs build --strict``: a warning (a broken
link or anchor, a page left out of the nav) fails."""

from __future__ import annotations

import subprocess
import sys

import pytest

from docblocks import DOCS, ROOT


def test_mkdocs_builds_strictly(tmp_path):
    pytest.importorskip("mkdocs", reason="mkdocs missing (pip install '.[test]')")
    site = tmp_path / "site"
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f",
                           str(ROOT / "mkdocs.yml"), "-d", str(site)],
                          capture_output=True, text=True, timeout=300, cwd=ROOT)
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, log
    assert "WARNING" not in log, log
    for page in DOCS.glob("*.md"):
        name = "index.html" if page.stem == "index" else f"{page.stem}/index.html"
        assert (site / name).is_file(), page.name
    assert (site / "img" / "sheet.png").is_file()


def test_the_nav_lists_every_page():
    """mkdocs.yml's nav names every page of docs/ once, and nothing else."""
    text = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    nav = text.split("\nnav:\n", 1)[1]
    listed = [line.split(":", 1)[1].strip() for line in nav.splitlines()
              if line.strip().startswith("- ")]
    assert sorted(listed) == sorted(p.name for p in DOCS.glob("*.md"))
    assert len(listed) == len(set(listed))
    assert "strict: true" in text
