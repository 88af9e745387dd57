"""Messages on the terminal: text read from a file made harmless to print."""

from __future__ import annotations

__all__ = ["printable"]


def printable(text):
    """A message with no control characters but newlines (a name read from a
    file cannot move the cursor or clear the terminal).

    >>> printable("a\\x1b[2Jb\\nc")
    'a\\\\x1b[2Jb\\nc'
    """
    return "".join(c if c == "\n" or c.isprintable() else f"\\x{ord(c):02x}" for c in text)
