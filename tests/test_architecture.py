"""The package's map: one folder per stage and per product, the stages and
presentation's products layered, no import circles at any depth (import-linter's
contracts in pyproject.toml, checked here), every package saying what it reads and
writes, no module over its size or hiding behind an underscore name."""

from __future__ import annotations

import ast
import os
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "symdyn"

#: The modules the package's top may hold beside its stage packages.
TOP = {"__init__.py", "__main__.py", "cli.py", "errors.py", "interrupt.py", "lazyimport.py",
       "terminal.py", "usercache.py", "version.py"}
MAX_MODULES = 15
MAX_LINES = 500


def test_import_linter_contracts_are_kept(monkeypatch):
    """`lint-imports` (import-linter) finds every contract kept: the stages import
    only earlier stages, presentation's sub-packages only the ones below them, and
    no two siblings import each other (directly or round a circle) at any depth."""
    from importlinter.cli import lint_imports

    contracts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    kinds = sorted(c["type"] for c in contracts["contracts"])
    assert kinds == ["acyclic_siblings", "layers", "layers"]
    monkeypatch.chdir(ROOT)
    monkeypatch.setenv("GRIMP_CACHE_DIR", os.devnull)
    assert lint_imports(config_filename=str(ROOT / "pyproject.toml"), no_cache=True) == 0


def test_every_stage_is_in_the_layers():
    """A new stage package must be placed in the layers (else it escapes them)."""
    contracts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    layered = set()
    for c in contracts["contracts"]:
        if c["type"] == "layers" and c["containers"] == ["symdyn"]:
            for layer in c["layers"]:
                layered |= {n.strip() for n in layer.split("|")}
    stages = {p.parent.name for p in PACKAGE.glob("*/__init__.py")}
    modules = {p.stem for p in PACKAGE.glob("*.py")} - {"__init__", "__main__"}
    assert stages | modules == layered


def test_no_folder_holds_more_than_fifteen_modules():
    for folder in [PACKAGE, *(p.parent for p in PACKAGE.rglob("__init__.py"))]:
        modules = [p for p in folder.glob("*.py") if p.name != "__init__.py"]
        if folder == PACKAGE:
            assert {p.name for p in folder.glob("*.py")} <= TOP, folder
            continue
        assert len(modules) <= MAX_MODULES, f"{folder.relative_to(ROOT)}: {len(modules)} modules"


def test_every_module_is_small_and_named_for_what_it_holds():
    over = []
    for path in PACKAGE.rglob("*.py"):
        assert not path.name.startswith("_") or path.name in ("__init__.py", "__main__.py"), path
        if len(path.read_text().splitlines()) > MAX_LINES:
            over.append(path.relative_to(PACKAGE).as_posix())
    assert not over, f"modules over {MAX_LINES} lines: {over}"


@pytest.mark.parametrize("init", sorted(p.relative_to(PACKAGE).as_posix()
                                        for p in PACKAGE.rglob("__init__.py")))
def test_every_package_says_what_it_reads_and_writes(init):
    doc = ast.get_docstring(ast.parse((PACKAGE / init).read_text()))
    assert doc and len(doc.split()) >= 25, init
    if init != "__init__.py":
        assert any(w in doc for w in ("Reads", "Takes", "reads")), init


def test_solving_leaves_no_global_state():
    """mpmath's working precision and the collector are a caller's: a solve
    (numeric roots, special functions) leaves them as it found them."""
    import gc

    import mpmath

    import symdyn
    root = PACKAGE.parent / "examples"
    before = mpmath.mp.dps
    for name in ("mechanical/quarter_car.toml", "ps3/problem3.toml"):
        symdyn.solve(symdyn.load_problem(root / name))
    assert mpmath.mp.dps == before
    assert gc.isenabled() and gc.get_freeze_count() == 0


def test_no_script_on_a_test_path_shadows_a_standard_module():
    """Tests put benchmarks/ and test folders on sys.path to import their helpers;
    a script there named as a standard module (benchmarks/html.py once did) makes
    a later ``import html.entities`` (networkx's) fail in whatever test runs next."""
    stdlib = set(sys.stdlib_module_names)
    folders = [ROOT / "benchmarks", *(p for p in (ROOT / "tests").rglob("*") if p.is_dir())]
    shadows = [str(p.relative_to(ROOT)) for folder in folders for p in folder.glob("*.py")
               if p.stem in stdlib]
    assert shadows == []
