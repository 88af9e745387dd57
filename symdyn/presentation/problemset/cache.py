"""``symdyn build``'s record of what it wrote: rebuild only what changed.

Beside the outputs, ``OUTDIR/.symdyn-build.json`` holds, for each problem,
a content hash of everything its outputs depend on (:func:`problem_key`:
the problem file's bytes, the formats and method asked for, every template
file, symdyn's version and its source files) and the SHA-256 of every file
it wrote, with the problem's parts of the combined key (its Markdown and
LaTeX, title, page count, notes and warnings). A later ``build`` reuses a
problem only when its hash is the same *and* each recorded output still
exists with the recorded content; otherwise (or with ``--force``) it is
solved again. Timestamps are never used. The combined key is rebuilt when
any problem was, or when its own record does not match.

A record that cannot be read (missing, damaged, another layout) is an
empty one: everything is rebuilt.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

__all__ = ["CACHE_NAME", "LAYOUT", "inputs_digest", "problem_key", "key_digest", "load_cache",
           "reuse", "record", "cache_text", "cache_changed", "file_digest"]

CACHE_NAME = ".symdyn-build.json"
LAYOUT = 1            #: the record's layout (another one is not read)


def _sha(data):
    return hashlib.sha256(data if isinstance(data, bytes) else data.encode("utf-8")).hexdigest()


def file_digest(data):
    """The SHA-256 of an output as written (text as UTF-8)."""
    return _sha(data)


def _folder_digest(h, folder, label):
    for p in sorted(Path(folder).rglob("*")):
        if p.is_file():
            h.update(f"{label}:{p.relative_to(folder).as_posix()}\0".encode())
            h.update(hashlib.sha256(p.read_bytes()).digest())


def inputs_digest(templates=None):
    """The hash of what every problem's outputs depend on besides its own
    file: symdyn's version and source files, the shipped templates and the
    user's template folder (``templates``), by content."""
    from ...version import __version__
    from ..writers.render import shipped_templates

    h = hashlib.sha256(f"symdyn {__version__}\0layout {LAYOUT}\0".encode())
    package = Path(__file__).resolve().parents[2]
    for p in sorted(package.rglob("*.py")):
        h.update(f"src:{p.relative_to(package).as_posix()}\0".encode())
        h.update(hashlib.sha256(p.read_bytes()).digest())
    _folder_digest(h, shipped_templates(), "shipped")
    if templates:
        _folder_digest(h, Path(templates), "user")
    return h.hexdigest()


def problem_key(path, common, formats, method):
    """The hash a problem's outputs are recorded under."""
    h = hashlib.sha256(common.encode())
    h.update(f"\0formats {','.join(sorted(formats))}\0method {method}\0".encode())
    h.update(Path(path).read_bytes())
    return h.hexdigest()


def key_digest(common, title, formats, keys):
    """The hash of the combined key: its title, formats and every problem's
    hash, in order."""
    return _sha("\0".join([common, title, ",".join(sorted(formats)), *keys]))


def load_cache(outdir):
    """The record in ``outdir`` (``{"problems": {...}, "key": {...}}``), or an
    empty one when it is missing or cannot be read."""
    try:
        data = json.loads((Path(outdir) / CACHE_NAME).read_text(encoding="utf-8"))
    except (OSError, ValueError, UnicodeDecodeError):
        return {"problems": {}, "key": None}
    if not isinstance(data, dict) or data.get("layout") != LAYOUT:
        return {"problems": {}, "key": None}
    problems = data.get("problems")
    return {"problems": problems if isinstance(problems, dict) else {},
            "key": data.get("key") if isinstance(data.get("key"), dict) else None}


def _outputs_match(outdir, outputs):
    """Every recorded output exists as a regular file with the recorded content."""
    if not isinstance(outputs, dict) or not outputs:
        return False
    for name, digest in outputs.items():
        p = Path(outdir) / name
        if Path(name).name != name or not p.is_file() or p.is_symlink():
            return False
        try:
            if _sha(p.read_bytes()) != digest:
                return False
        except OSError:
            return False
    return True


def reuse(entry, key, outdir):
    """The recorded entry if it was made under ``key`` and its outputs are
    all there unchanged, else None."""
    if not isinstance(entry, dict) or entry.get("key") != key:
        return None
    if not _outputs_match(outdir, entry.get("outputs")):
        return None
    return entry


def record(key, files, **parts):
    """A record's entry: ``key``, the outputs ``{path: data}`` by name and
    SHA-256, and the problem's ``parts`` (JSON values)."""
    return dict(parts, key=key, outputs={Path(f).name: _sha(d) for f, d in files.items()})


def cache_changed(outdir, text):
    """Whether the record in ``outdir`` differs from ``text`` (or is missing)."""
    try:
        return (Path(outdir) / CACHE_NAME).read_text(encoding="utf-8") != text
    except (OSError, UnicodeDecodeError):
        return True


def cache_text(problems, key_entry):
    """The record as JSON text (sorted, so the same build writes the same bytes)."""
    return json.dumps({"layout": LAYOUT, "problems": problems, "key": key_entry},
                      indent=1, sort_keys=True, ensure_ascii=False) + "\n"
