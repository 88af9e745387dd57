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
"""

from __future__ import annotations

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

__all__ = ["MAX_PASSES", "TEX_TIMEOUT", "run_latex", "first_error", "needs_rerun"]

TEX_TIMEOUT = 60         #: seconds one PDF may take (every pdflatex pass together)
MAX_PASSES = 4           #: most pdflatex passes over one document
_JOB = "sheet"
_MAX_MESSAGE = 160
_SCRATCH_NAME = re.compile(r"[a-z][a-z0-9-]*\.[a-z]+")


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
    timeout = TEX_TIMEOUT if timeout is None else timeout
    deadline = time.monotonic() + timeout
    with tempfile.TemporaryDirectory(prefix="symdyn-") as tmp:
        (Path(tmp) / f"{_JOB}.tex").write_text(tex, encoding="utf-8")
        for name, data in (files or {}).items():
            if not _SCRATCH_NAME.fullmatch(name) or name.startswith(_JOB + "."):
                raise ValueError(f"not a scratch file name: {name!r}")
            (Path(tmp) / name).write_bytes(data)
        env = dict(os.environ, SOURCE_DATE_EPOCH="0", FORCE_SOURCE_DATE="1",
                   openin_any="p", openout_any="p", shell_escape="f", TEXMFOUTPUT=tmp)
        cmd = [exe, "-interaction=nonstopmode", "-halt-on-error", "-no-shell-escape",
               f"{_JOB}.tex"]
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
