"""The copy of symdyn that an export ships with its graders.

PrairieLearn's ``server.py`` imports from the course's ``serverFilesCourse``
(nothing is installed on its servers), Gradescope's ``setup.sh`` installs
the copy in the autograder zip with pip. The copy is the package's Python
files (the checker, and the stages it reads problems with; no templates, no
caches), the same version as the ``symdyn`` that exported.
"""

from __future__ import annotations

from pathlib import Path

from ...version import __version__

__all__ = ["package_files", "pyproject_text", "DEPENDENCIES"]

#: What the checker needs installed (pyproject.toml's dependencies that grading imports).
DEPENDENCIES = ("sympy>=1.12", "networkx>=3.0", "numpy>=1.24", "pint>=0.23")


def package_files():
    """``{"symdyn/...py": bytes}``: every Python file of the package, sorted."""
    root = Path(__file__).resolve().parents[2]          # symdyn/
    out = {}
    for p in sorted(root.rglob("*.py")):
        rel = p.relative_to(root)
        if "__pycache__" in rel.parts or "templates" in rel.parts:
            continue
        out[f"symdyn/{rel.as_posix()}"] = p.read_bytes()
    return out


def pyproject_text():
    """A ``pyproject.toml`` that pip installs the copy with (setuptools, the
    checker's dependencies)."""
    deps = ", ".join(f'"{d}"' for d in DEPENDENCIES)
    return ("[build-system]\nrequires = [\"setuptools>=61\"]\n"
            "build-backend = \"setuptools.build_meta\"\n\n"
            f"[project]\nname = \"symdyn\"\nversion = \"{__version__}\"\n"
            "requires-python = \">=3.11\"\n"
            f"dependencies = [{deps}]\n\n"
            "[tool.setuptools.packages.find]\ninclude = [\"symdyn*\"]\n")
