"""Errors raised by symdyn.

Every error symdyn raises for bad input derives from :class:`SymdynError`.
Each carries *where* the fault is (file, line, element, key) as fields and
builds its message in ``__str__``, so the command line can print one clear
line and exit non-zero without a traceback.

>>> str(ProblemError("bad value", file="p.toml", element="M", key="value"))
'p.toml: element M: key value: bad value'
"""

from __future__ import annotations

__all__ = [
    "one_line",
    "SymdynError",
    "ProblemError",
    "ProblemErrors",
    "ExpressionError",
    "TopologyError",
    "IllPosedError",
    "SolveError",
    "UnknownOutputError",
    "VerificationError",
    "RouteError",
    "RenderError", "DrawError",
    "LimitError",
    "FileError",
]


def one_line(text):
    r"""``text`` on one line: a newline, a tab or another control character
    (in a key, a node name or a value read from a file) is shown escaped,
    as ``\n``, ``\t`` or ``\x01``, so that one fault is one line.

    >>> one_line("key initial.v_M\n: bad")
    'key initial.v_M\\n: bad'
    """
    text = str(text)
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class SymdynError(Exception):
    """Base class of every error symdyn reports to a user.

    Parameters
    ----------
    message : str
        What is wrong, in words.
    file, element, key : str, optional
        Where it is: the problem file, the element's name, the key.
    line : int, optional
        The line in the file, where the parser knows it.
    hint : str, optional
        What to do about it.
    """

    def __init__(self, message, *, file=None, element=None, key=None,
                 line=None, hint=None):
        super().__init__(message)
        self.message = message
        self.file = file
        self.element = element
        self.key = key
        self.line = line
        self.hint = hint

    def where(self):
        """The location prefix, e.g. ``'p.toml:12: element M: key value'``."""
        parts = []
        if self.file:
            parts.append(f"{self.file}:{self.line}" if self.line else str(self.file))
        elif self.line:
            parts.append(f"line {self.line}")
        if self.element:
            parts.append(f"element {self.element}")
        if self.key:
            parts.append(f"key {self.key}")
        return ": ".join(parts)

    def __str__(self):
        where = self.where()
        text = f"{where}: {self.message}" if where else self.message
        if self.hint:
            text += f" ({self.hint})"
        return one_line(text)


class ProblemError(SymdynError, ValueError):
    """A fault in a problem file or a problem built in code."""


class ProblemErrors(ProblemError):
    """Several faults of one problem, reported together.

    ``errors`` holds the individual :class:`ProblemError` objects.
    """

    def __init__(self, errors, *, file=None):
        self.errors = list(errors)
        super().__init__(f"{len(self.errors)} problems found", file=file)

    def __str__(self):
        return "\n".join(str(e) for e in self.errors)


class ExpressionError(SymdynError, ValueError):
    """An expression (a value, an input, a hand-derived ODE) that cannot be read."""


class TopologyError(ProblemError):
    """A graph that cannot be analysed: floating parts, wrong domains."""


class IllPosedError(TopologyError):
    """An across-source loop or a through-source cut set."""


class UnknownOutputError(SymdynError, KeyError):
    """An output asked of a solution that was not solved."""

    def __str__(self):
        return SymdynError.__str__(self)


class SolveError(SymdynError, RuntimeError):
    """The response could not be found."""


class VerificationError(SolveError):
    """A response failed its own checks and is not printed."""


class RouteError(SymdynError, ValueError):
    """A route asked for (``--method impedance``, ``--method energy``,
    ``--reduce``) that does not apply to the problem; the message says in one
    line why not."""


class RenderError(SymdynError, RuntimeError):
    """A sheet could not be written (e.g. TeX is missing or failed)."""


class DrawError(SymdynError, ValueError):
    """The system cannot be drawn cleanly; the message names what to add to ``[figure]``."""


class LimitError(SymdynError, RuntimeError):
    """A documented size or time limit was reached."""


class FileError(SymdynError, RuntimeError):
    """A file that cannot be read or written: refused (the problem file
    itself, a folder, a device) or refused by the operating system (its
    reason, e.g. a read-only or full file system)."""
