"""The package's shape is its pipeline: each stage imports only earlier ones."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "symdyn"

#: Stages in pipeline order; a module may import its own stage and earlier ones.
ORDER = ["errors", "interrupt", "parsing", "model", "derivation", "solution", "checker", "presentation",
         "cli"]


def _stage(module):
    """``symdyn.derivation.ode`` -> ``derivation``; top-level modules are their own stage."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _imports(path):
    """Every symdyn module a file imports (module level and inside functions)."""
    me = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    package = me.rsplit(".", 1)[0] if path.name != "__init__.py" else me.rsplit(".", 1)[0]
    if path.name == "__init__.py":
        package = me.rsplit(".", 1)[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.startswith("symdyn"):
                out.append((node.lineno, target))
        elif isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names if a.name.startswith("symdyn")]
    return me, out


def test_stages_import_only_earlier_stages():
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        me, imports = _imports(path)
        mine = _stage(me)
        if mine not in ORDER:          # symdyn/__init__, __main__, _lazy: the entry points
            continue
        for line, target in imports:
            theirs = _stage(target)
            if theirs in ORDER and ORDER.index(theirs) > ORDER.index(mine):
                bad.append(f"{me}:{line} imports {target}")
    assert not bad, "a stage imports a later one:\n" + "\n".join(bad)


#: A module's size limit, and the modules still over it (each to be split at
#: its seams; the list may only shrink).
MAX_LINES = 500
NOT_YET_SPLIT = set()


def test_every_module_is_in_a_stage_and_small():
    top = {p.name for p in PACKAGE.glob("*.py")}
    assert top <= {"__init__.py", "__main__.py", "errors.py", "cli.py", "interrupt.py",
                   "_lazy.py"}, top
    over = set()
    for path in PACKAGE.rglob("*.py"):
        assert not path.name.startswith("_") or path.name in ("__init__.py", "__main__.py",
                                                               "_lazy.py"), path
        if len(path.read_text().splitlines()) > MAX_LINES:
            over.add(path.relative_to(PACKAGE).as_posix())
    assert over <= NOT_YET_SPLIT, f"modules over {MAX_LINES} lines: {over - NOT_YET_SPLIT}"
    assert NOT_YET_SPLIT <= over, f"split already, drop from the list: {NOT_YET_SPLIT - over}"


def test_the_stage_packages_say_what_they_take_and_return():
    for stage in ("parsing", "model", "derivation", "solution", "checker", "presentation"):
        doc = ast.get_docstring(ast.parse((PACKAGE / stage / "__init__.py").read_text()))
        assert doc and ("Takes" in doc or "read here" in doc), stage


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
