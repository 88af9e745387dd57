"""The compiled templates kept between runs: jinja2's own bytecode cache
(``jinja2.FileSystemBytecodeCache``) in the user's cache folder,
``$XDG_CACHE_HOME/symdyn/templates`` (else ``~/.cache/symdyn/templates``),
mode 0700, so a process renders a sheet without compiling its templates
again. A cached template is used only while its source is unchanged (jinja2
compares a checksum of the source; a user's own template folder is cached
the same way), and the files' names carry a digest of symdyn's version and
the environment's options, so another symdyn never reads them. Any failure
of the cache (no home, a folder that is not the user's, a full or read-only
disk) only means the templates are compiled."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from ...usercache import private_folder

__all__ = ["bytecode_cache", "cache_folder"]


def cache_folder():
    """The folder of the compiled templates, created private to the user;
    None when there is none to be had."""
    base = os.environ.get("XDG_CACHE_HOME") or ""
    try:
        root = Path(base) if os.path.isabs(base) else Path.home() / ".cache"
    except RuntimeError:                # no home to be had
        return None
    return private_folder(root / "symdyn" / "templates")


def bytecode_cache(options):
    """A bytecode cache for an environment with ``options`` (a string naming
    its settings and filters), or None when none can be had."""
    import jinja2

    from ...version import __version__

    class _Quiet(jinja2.FileSystemBytecodeCache):
        def load_bytecode(self, bucket):
            try:
                super().load_bytecode(bucket)
            except (OSError, EOFError, ValueError, TypeError):
                bucket.reset()          # unreadable: compiled again

        def dump_bytecode(self, bucket):
            try:
                super().dump_bytecode(bucket)
            except OSError:
                pass

    folder = cache_folder()
    if folder is None:
        return None
    digest = hashlib.sha256(f"{__version__}\0{options}".encode()).hexdigest()[:16]
    return _Quiet(str(folder), pattern=f"__symdyn_{digest}_%s.cache")
