"""The compiled templates kept between runs: jinja2's own bytecode cache
(``jinja2.FileSystemBytecodeCache``, in the user's private temporary folder
``_jinja2-cache-UID``, mode 0700, that jinja2 creates and checks), so a
process renders a sheet without compiling its templates again. A cached
template is used only while its source is unchanged (jinja2 compares a
checksum of the source; a user's own template folder is cached the same
way), and the files' names carry a digest of symdyn's version and the
environment's options, so another symdyn never reads them. Any failure of
the cache (no private folder, a full or read-only disk) only means the
templates are compiled."""

from __future__ import annotations

import hashlib

__all__ = ["bytecode_cache"]


def bytecode_cache(options):
    """A bytecode cache for an environment with ``options`` (a string naming
    its settings and filters), or None when none can be had."""
    import jinja2

    from .. import __version__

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

    digest = hashlib.sha256(f"{__version__}\0{options}".encode()).hexdigest()[:16]
    try:
        return _Quiet(pattern=f"__symdyn_{digest}_%s.cache")
    except (OSError, RuntimeError):
        return None
