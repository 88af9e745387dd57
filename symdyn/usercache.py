"""symdyn's cache in the user's cache folder: reads and writes files under
``$XDG_CACHE_HOME/symdyn`` (else ``~/.cache/symdyn``; ``SYMDYN_CACHE`` an
absolute path puts it there instead, ``SYMDYN_CACHE=off`` turns it off).

Each part of symdyn keeps its entries in a folder of its own (``templates``,
``tex``, ``tex-formats``), created private to the user (mode 0700; a folder
that is not the user's own and private is not used). An entry is a file
named by a digest of what it was made from *and* of symdyn's version
(:func:`entry_key`), so another version never reads it. It is written to a
scratch file beside it and renamed into place (a reader never sees half an
entry; the file's mode follows the user's umask), and it carries a SHA-256
of its contents: an entry that is truncated, corrupt or unreadable is
ignored, removed and made again, never trusted. Any failure of the cache (no
home, a read-only or full disk) only means the work is done again. Each
folder holds at most :data:`MAX_ENTRIES` entries (the least recently written
go first).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import secrets
import stat
from pathlib import Path

from .version import __version__

__all__ = ["cache_root", "cache_folder", "private_folder", "entry_key", "read_entry", "write_entry",
           "MAX_ENTRIES", "OFF_VALUES"]

#: Most entries one folder keeps.
MAX_ENTRIES = 500
#: ``SYMDYN_CACHE`` values that turn the cache off.
OFF_VALUES = frozenset({"0", "off", "no", "false", "none"})
_MAGIC = b"symdyn-cache-1\n"
_DIGEST = 32


def cache_root():
    """The cache's root folder (not created), or None when it is off."""
    given = os.environ.get("SYMDYN_CACHE", "").strip()
    if given.lower() in OFF_VALUES:
        return None
    if given and os.path.isabs(given):
        return Path(given)
    base = os.environ.get("XDG_CACHE_HOME") or ""
    try:
        return (Path(base) if os.path.isabs(base) else Path.home() / ".cache") / "symdyn"
    except (OSError, RuntimeError):     # no home
        return None


def cache_folder(name):
    """The folder ``name`` of the cache, created private to the user; None
    when there is none to be had (the cache off, no home, not the user's)."""
    root = cache_root()
    return None if root is None else private_folder(root / name)


def private_folder(folder):
    """``folder``, created private to the user (0700); None when it cannot be
    made or is not a private folder of this user's."""
    try:
        folder.mkdir(parents=True, mode=0o700, exist_ok=True)
        st = os.lstat(folder)
    except (OSError, RuntimeError):
        return None
    if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.getuid() or \
            stat.S_IMODE(st.st_mode) & 0o077:
        return None                     # not a private folder of this user's
    return folder


def entry_key(*parts):
    """The hex digest naming an entry: symdyn's version and ``parts`` (str or bytes)."""
    h = hashlib.sha256(f"symdyn {__version__}\0".encode())
    for p in parts:
        b = p if isinstance(p, bytes) else str(p).encode("utf-8")
        h.update(len(b).to_bytes(8, "big"))
        h.update(b)
    return h.hexdigest()


def read_entry(name, key):
    """The bytes stored under ``key`` in the folder ``name``, or None (none, the
    cache off, or an entry that does not check out: that one is removed)."""
    folder = cache_folder(name)
    if folder is None:
        return None
    path = folder / key
    try:
        raw = path.read_bytes()
    except OSError:
        return None
    head = len(_MAGIC) + _DIGEST
    data = raw[head:]
    if raw[:len(_MAGIC)] != _MAGIC or hashlib.sha256(data).digest() != raw[len(_MAGIC):head]:
        with contextlib.suppress(OSError):
            path.unlink()               # corrupt: made again by the caller
        return None
    return data


def write_entry(name, key, data):
    """Store ``data`` (bytes) under ``key`` in the folder ``name``; True when
    written (False: no cache to be had, or the disk refused)."""
    folder = cache_folder(name)
    if folder is None:
        return False
    scratch = folder / f".{key}.{os.getpid()}.{secrets.token_hex(4)}.tmp"
    try:
        fd = os.open(scratch, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)   # the umask applies
        with os.fdopen(fd, "wb") as fh:
            fh.write(_MAGIC + hashlib.sha256(data).digest() + data)
        os.replace(scratch, folder / key)
    except OSError:
        with contextlib.suppress(OSError):
            scratch.unlink()
        return False
    _prune(folder)
    return True


def _prune(folder, keep=None):
    """At most ``keep`` (:data:`MAX_ENTRIES`) entries in ``folder``: the oldest go."""
    keep = MAX_ENTRIES if keep is None else keep
    try:
        entries = [e for e in os.scandir(folder) if e.is_file() and not e.name.startswith(".")]
        if len(entries) <= keep:
            return
        entries.sort(key=lambda e: e.stat().st_mtime_ns)
        for e in entries[:len(entries) - keep]:
            with contextlib.suppress(OSError):
                os.unlink(e.path)
    except OSError:
        pass
