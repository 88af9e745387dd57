"""Running TeX: sandboxed, time-limited, in a scratch folder.

The LaTeX of a sheet holds no raw text from the problem file (see
:mod:`symdyn.presentation.text.usertext`); TeX is still run as if it did:

* with shell escape off (``-no-shell-escape``, ``shell_escape=f``) and
  kpathsea's ``openin_any=p`` / ``openout_any=p``: no file outside the
  scratch folder (no absolute path, no ``..``, no dot file) is read or
  written by ``\\input``, ``\\openin`` or ``\\openout``;
* in a fresh scratch folder, the source always named ``sheet.tex`` (a
  problem's file name never becomes a command-line argument), with
  ``pdflatex`` itself (no latexmk, no rc file): one pass, and another
  only when TeX's log asks for it (a cross-reference or label changed; at
  most :data:`MAX_PASSES`);
* in its own process group, killed whole (``os.killpg``) when it takes more
  than :data:`TEX_TIMEOUT` seconds or when symdyn is interrupted, and
  killed by the kernel when the process running it dies, even by SIGKILL
  (:func:`~symdyn.interrupt.die_with_parent`, Linux); the scratch folder
  is removed in every case;
* a failure is reported by TeX's first ``!`` line, cut to one short line;
  nothing else TeX printed (which could quote a file) is shown.

What TeX made is kept in the user's cache (:mod:`symdyn.usercache`, off with
``SYMDYN_CACHE=off``): each document's PDF and log, named by a digest of
its LaTeX, the files beside it, TeX (:func:`tex_identity`) and symdyn's
version, so that a document compiled before is not compiled again (TeX's
output is deterministic: the cached bytes are a run's); and the sheets'
common preamble (up to :data:`PREAMBLE_END`), dumped once into a format
file with mylatexformat, from which each run starts. A format TeX refuses
is removed and the document compiled without it.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import re
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path

from ...errors import LimitError, RenderError
from ...interrupt import die_with_parent
from ...usercache import cache_folder, entry_key, read_entry, write_entry

__all__ = ["MAX_PASSES", "TEX_TIMEOUT", "run_latex", "first_error", "needs_rerun", "PREAMBLE_END",
           "tex_identity", "keeps_outputs"]

TEX_TIMEOUT = 60         #: seconds one PDF may take (every pdflatex pass together)
MAX_PASSES = 4           #: most pdflatex passes over one document
_JOB = "sheet"
_MAX_MESSAGE = 160
_SCRATCH_NAME = re.compile(r"[a-z][a-z0-9-]*\.[a-z]+")
#: The last line of the sheets' common preamble (templates/preamble.tex.j2):
#: everything up to it is dumped into a format file, once per preamble.
PREAMBLE_END = "\\ifdefined\\pdftrailerid\\pdftrailerid{}\\fi\n"
#: mylatexformat's mark: the format holds what precedes it (pdfTeX's trailer ID,
#: which no format keeps, set again after it).
_MARK = "\\csname endofdump\\endcsname\n" + PREAMBLE_END
#: The cache's folders: TeX's outputs, the format files.
OUTPUTS, FORMATS = "tex", "tex-formats"
#: Most format files kept (each some 7 MB).
MAX_FORMATS = 6


def first_error(log):
    """TeX's first ``!`` line in a log, as one short printable line (or None).

    >>> first_error("This is pdfTeX\\n! Undefined control sequence.\\nl.3 ...")
    '! Undefined control sequence.'
    """
    for line in log.splitlines():
        if line.startswith("!"):
            line = re.sub(r"[^\x20-\x7e\u00a0-\uffff]", "?", line.strip())
            return line if len(line) <= _MAX_MESSAGE else line[:_MAX_MESSAGE - 3] + "..."
    return None


_RERUN = re.compile(r"Rerun to get|Label\(s\) may have changed|There were undefined references|"
                    r"Rerun LaTeX|Please rerun LaTeX|No file [^\n]*\.toc\.")


def needs_rerun(log):
    """Whether TeX's log asks for another pass (a reference, label or
    contents list not yet resolved).

    >>> needs_rerun("LaTeX Warning: Label(s) may have changed. Rerun to get cross-references right.")
    True
    >>> needs_rerun("No file texput.toc.")         # a first pass over \\tableofcontents
    True
    >>> needs_rerun("Output written on sheet.pdf (2 pages, 1000 bytes).")
    False
    """
    return bool(_RERUN.search(log))


def _kill_group(proc):
    """Kill the process group that ``proc`` leads (pdflatex).
    Only while ``proc`` is not reaped: its pid (the group's id) is still ours."""
    if proc.returncode is not None:
        return
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    try:
        proc.wait(timeout=5)
    except subprocess.TimeoutExpired:   # pragma: no cover - SIGKILL does not wait
        pass


def run_latex(tex, timeout=None, files=None):
    """Compile ``tex`` with pdflatex; returns ``(pdf_bytes, log_text)``.

    One pass, and another while the log asks for one (:func:`needs_rerun`,
    at most :data:`MAX_PASSES`), all within ``timeout``. ``files``
    ``{name: bytes}``: files the LaTeX reads, put beside it in the scratch
    folder (plain names of symdyn's own choosing, e.g. ``body.pdf``).

    A document compiled before (the same LaTeX, files, TeX and symdyn) is
    not compiled again: its PDF and log come from the user's cache
    (:mod:`symdyn.usercache`; TeX's output is
    deterministic, so they are the bytes a run would give). Otherwise the
    preamble comes from a format file dumped once per preamble where that
    can be had.

    Raises
    ------
    RenderError
        TeX is missing, or failed (its first ``!`` line).
    LimitError
        TeX took longer than ``timeout`` (default :data:`TEX_TIMEOUT`) seconds.
    """
    exe = shutil.which("pdflatex")
    if exe is None:
        raise RenderError("PDF needs pdflatex (TeX Live); install it, e.g. "
                          "apt-get install texlive-latex-base texlive-latex-extra "
                          "texlive-pictures lmodern")
    for name in files or {}:
        if not _SCRATCH_NAME.fullmatch(name) or name.startswith(_JOB + "."):
            raise ValueError(f"not a scratch file name: {name!r}")
    timeout = TEX_TIMEOUT if timeout is None else timeout
    deadline = time.monotonic() + timeout
    key = _output_key(exe, tex, files)
    got = _read_output(key)
    if got is not None:
        return got
    fmt = _format(exe, tex, deadline, timeout)
    try:
        out = _compile(exe, _with_marker(tex) if fmt else tex, files, deadline, timeout, fmt)
    except RenderError:
        if fmt is None:
            raise
        out = _compile(exe, tex, files, deadline, timeout)   # plain: TeX's own error if any
        _drop_format(fmt)           # the document compiles without it: the format is at fault
    _write_output(key, *out)
    return out


def _env(tmp, formats=None):
    """pdflatex's environment: deterministic dates, no file outside ``tmp``
    (``formats``: the folder of symdyn's format files, searched first)."""
    env = dict(os.environ, SOURCE_DATE_EPOCH="0", FORCE_SOURCE_DATE="1",
               openin_any="p", openout_any="p", shell_escape="f", TEXMFOUTPUT=str(tmp))
    if formats is not None:
        env["TEXFORMATS"] = f"{formats}:"       # then TeX's own (the trailing colon)
    return env


def _compile(exe, tex, files, deadline, timeout, fmt=None):
    """The passes of one document in a fresh scratch folder (``fmt``:
    ``(folder, name)`` of the format file its preamble is in)."""
    with tempfile.TemporaryDirectory(prefix="symdyn-") as tmp:
        (Path(tmp) / f"{_JOB}.tex").write_text(tex, encoding="utf-8")
        for name, data in (files or {}).items():
            (Path(tmp) / name).write_bytes(data)
        env = _env(tmp, fmt[0] if fmt else None)
        cmd = [exe, "-interaction=nonstopmode", "-halt-on-error", "-no-shell-escape",
               *([f"&{fmt[1]}"] if fmt else []), f"{_JOB}.tex"]
        log_file, pdf = Path(tmp) / f"{_JOB}.log", Path(tmp) / f"{_JOB}.pdf"
        for _ in range(MAX_PASSES):
            code = _one_pass(cmd, tmp, env, deadline, timeout)
            log = log_file.read_text(encoding="utf-8", errors="replace") \
                if log_file.is_file() else ""
            if code != 0 or not pdf.is_file():
                err = first_error(log)
                raise RenderError("LaTeX failed: " + (err or f"pdflatex exited with status "
                                                      f"{code} and no TeX error"))
            if not needs_rerun(log):
                break
        return pdf.read_bytes(), log


def _one_pass(cmd, tmp, env, deadline, timeout):
    """One pdflatex run in its own process group; its exit status."""
    proc = subprocess.Popen(cmd, cwd=tmp, env=env, stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True, preexec_fn=die_with_parent)
    try:
        return proc.wait(timeout=max(0.0, deadline - time.monotonic()))
    except subprocess.TimeoutExpired:
        _kill_group(proc)
        raise LimitError(f"LaTeX did not finish within {timeout} s and was stopped "
                         "(TEX_TIMEOUT)") from None
    except BaseException:           # interrupted: TeX must not outlive us
        _kill_group(proc)
        raise


# --- what TeX made before: the outputs and the format files (the user's cache) ----------

@functools.lru_cache(maxsize=4)
def tex_identity(exe):
    """A string naming this TeX: pdflatex's file, its own format file,
    mylatexformat's and the trees' file lists (``ls-R``: their sizes and
    times change when TeX Live or a package is installed or upgraded), and
    the TEX* variables of the environment; None when kpsewhich cannot say
    (then nothing is cached)."""
    try:
        found = subprocess.run(["kpsewhich", "-all", "-engine=pdftex", "pdflatex.fmt",
                                "mylatexformat.ltx", "ls-R"], capture_output=True, text=True,
                               timeout=10, stdin=subprocess.DEVNULL).stdout.split("\n")
        parts = [exe]
        for f in [exe, *[f for f in found if f]]:
            st = os.stat(f)
            parts.append(f"{os.path.realpath(f)}:{st.st_size}:{st.st_mtime_ns}")
    except (OSError, subprocess.SubprocessError):
        return None
    if not any(f.endswith("pdflatex.fmt") for f in found):
        return None
    parts += sorted(f"{k}={v}" for k, v in os.environ.items() if k.startswith("TEX")
                    and k != "TEXMFOUTPUT")
    return "\0".join(parts) + ("\0mylatexformat" if any(f.endswith("mylatexformat.ltx")
                                                      for f in found) else "")


def keeps_outputs():
    """Whether TeX's outputs are kept in the user's cache (pdflatex there,
    the cache not off, its folder to be had)."""
    exe = shutil.which("pdflatex")
    return exe is not None and tex_identity(exe) is not None and \
        cache_folder(OUTPUTS) is not None


def _output_key(exe, tex, files):
    ident = tex_identity(exe)
    if ident is None or cache_folder(OUTPUTS) is None:
        return None
    named = [f"{n}:{hashlib.sha256(d).hexdigest()}" for n, d in sorted((files or {}).items())]
    return entry_key("pdflatex output", ident, tex, *named)


def _read_output(key):
    """``(pdf, log)`` cached under ``key``, or None."""
    raw = read_entry(OUTPUTS, key) if key else None
    if raw is None or len(raw) < 8:
        return None
    n = int.from_bytes(raw[:8], "big")
    pdf = raw[8:8 + n]
    if len(pdf) != n or not pdf.startswith(b"%PDF"):
        return None
    return pdf, raw[8 + n:].decode("utf-8", errors="replace")


def _write_output(key, pdf, log):
    if key:
        write_entry(OUTPUTS, key, len(pdf).to_bytes(8, "big") + pdf + log.encode("utf-8"))


def _with_marker(tex):
    """``tex`` with mylatexformat's mark after its common preamble."""
    return tex.replace(PREAMBLE_END, PREAMBLE_END + _MARK, 1)


def _format(exe, tex, deadline, timeout):
    """``(folder, name)`` of the format file holding ``tex``'s common preamble,
    dumped now when there is none yet; None when there is no common preamble
    (a template of the user's), no mylatexformat, no cache, or the dump failed."""
    ident = tex_identity(exe)
    if ident is None or not ident.endswith("mylatexformat") or PREAMBLE_END not in tex \
            or _MARK in tex:
        return None
    folder = cache_folder(FORMATS)
    if folder is None:
        return None
    preamble = tex[:tex.index(PREAMBLE_END) + len(PREAMBLE_END)]
    name = "symdyn-" + entry_key("pdflatex format", ident, preamble)[:32]
    if (folder / f"{name}.fmt").is_file():
        return folder, name
    if (folder / f"{name}.failed").is_file():
        return None
    with tempfile.TemporaryDirectory(prefix="symdyn-") as tmp:
        (Path(tmp) / f"{name}.tex").write_text(
            preamble + _MARK + "\\begin{document}\\end{document}\n", encoding="utf-8")
        cmd = [exe, "-ini", "-interaction=batchmode", "-halt-on-error", "-no-shell-escape",
               f"-jobname={name}", "&pdflatex", "mylatexformat.ltx", f"{name}.tex"]
        made = Path(tmp) / f"{name}.fmt"
        try:
            code = _one_pass(cmd, tmp, _env(tmp), deadline, timeout)
        except LimitError:
            return None
        scratch = folder / f".{name}.{os.getpid()}.tmp"
        try:
            if code != 0 or not made.is_file():
                (folder / f"{name}.failed").touch()
                return None
            shutil.copyfile(made, scratch)
            os.replace(scratch, folder / f"{name}.fmt")
        except OSError:
            with contextlib.suppress(OSError):
                scratch.unlink()
            return None
    _prune_formats(folder)
    return folder, name


def _drop_format(fmt):
    folder, name = fmt
    with contextlib.suppress(OSError):
        (folder / f"{name}.fmt").unlink()
    with contextlib.suppress(OSError):
        (folder / f"{name}.failed").touch()


def _prune_formats(folder):
    try:
        fmts = sorted(folder.glob("symdyn-*.fmt"), key=lambda f: f.stat().st_mtime_ns)
        for f in fmts[:max(0, len(fmts) - MAX_FORMATS)]:
            f.unlink()
    except OSError:
        pass
