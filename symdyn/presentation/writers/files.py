"""Writing output files: checked first, then atomically, with the user's umask.

The rules (README, "Limits and safety"):

* an output is a regular file or a new path: an existing folder, device,
  FIFO or socket is refused (``/dev/null`` too: leave out ``-o`` and
  redirect stdout instead); so is a path under a file;
* an output is never one of the inputs (the same file after resolving
  links, :func:`os.path.samefile`);
* every path of a command is checked before the first is written;
* a file is written to a temporary file beside it and renamed over the
  target, so an error or a signal never leaves a partial file (the
  temporary file is removed); a link to a file is followed, so the link
  stays and the file it names is replaced;
* a new file gets ``0666 & ~umask``, like any Unix tool; a replaced file
  keeps its permissions;
* what the operating system refuses (a read-only or full file system, no
  permission) is a :class:`~symdyn.errors.FileError` naming the path and
  the OS's reason.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path

from ...errors import FileError

__all__ = ["write_atomic", "write_files", "check_output", "check_folder"]


def _reason(exc):
    return exc.strerror or type(exc).__name__


def _umask():
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _same(a, b):
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def check_folder(folder):
    """Refuse a folder to write in that is a file, or lies under a file."""
    folder = Path(folder)
    for p in (folder, *folder.parents):
        try:
            st = os.stat(p)
        except (FileNotFoundError, NotADirectoryError):
            continue                    # not there (yet): look further up
        except OSError as exc:
            raise FileError(f"cannot use the folder {folder}: {_reason(exc)}") from None
        if not stat.S_ISDIR(st.st_mode):
            what = folder if p == folder else p
            raise FileError(f"cannot write in {folder}: {what} is a file, not a folder")
        return


def check_output(path, inputs=()):
    """Refuse ``path`` as an output: a folder, a device or FIFO, a path under a
    file, or one of ``inputs`` (the problem files read)."""
    path = Path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        st = None
    except NotADirectoryError:
        st = None                   # a file on the way: check_folder names it
    except OSError as exc:
        raise FileError(f"cannot write {path}: {_reason(exc)}") from None
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise FileError(f"cannot write {path}: it is a folder (give a file name)")
        if not stat.S_ISREG(st.st_mode):
            raise FileError(f"cannot write {path}: it is not a regular file (a device, FIFO "
                            "or socket); symdyn writes regular files only (leave out -o to "
                            "write to stdout)")
        for inp in inputs:
            if _same(path, inp):
                raise FileError(f"cannot write {path}: it is the input file {inp} (give "
                                "another output path)")
    check_folder(path.parent)


def write_atomic(path, data, inputs=()):
    """Write ``data`` (str or bytes) to ``path`` through a temporary file and
    a rename, so an error never leaves a partial file. Checked first with
    :func:`check_output`."""
    path = Path(path)
    check_output(path, inputs)
    target = Path(os.path.realpath(path))     # a link stays; the file it names changes
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FileError(f"cannot create the folder {target.parent}: {_reason(exc)}") from None
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode) & 0o777
    except OSError:
        mode = 0o666 & ~_umask()
    binary = isinstance(data, bytes)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
        with os.fdopen(fd, "wb" if binary else "w",
                       **({} if binary else {"encoding": "utf-8", "newline": "\n"})) as fh:
            os.fchmod(fh.fileno(), mode)
            fh.write(data)
        os.replace(tmp, target)
        tmp = None
    except OSError as exc:
        raise FileError(f"cannot write {path}: {_reason(exc)}") from None
    finally:
        if tmp is not None:                     # an error or a signal: no partial file
            try:
                os.unlink(tmp)
            except OSError:
                pass


def write_files(files, inputs=()):
    """Write ``{path: data}`` (sorted by path); every path is checked before
    the first is written. Returns the paths, as strings."""
    paths = sorted(files, key=str)
    for p in paths:
        check_output(p, inputs)
    for p in paths:
        write_atomic(p, files[p], inputs)
    return [str(p) for p in paths]
