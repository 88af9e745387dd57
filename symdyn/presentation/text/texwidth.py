"""How wide a formula prints: an estimate, in points, of the LaTeX the sheet's
printer writes, as TeX sets it on the page (11 pt Latin Modern, display style).

It reads the printer's own LaTeX (a small recursive reading of its braces,
``\\frac``, scripts, ``\\left``/``\\right``, ``\\sqrt``, ``\\mathrm``), with the
glyph widths of Computer Modern at 11 pt and TeX's math spacing. It errs on the
wide side (a few percent), so a line it finds short enough is short enough;
the page-fit test (tests/test_page_fit.py) checks it against TeX's own log.

>>> round(tex_width("a + b"))
24
>>> tex_width(r"\\frac{a + b}{c}") < tex_width("a + b + c")
True
"""

from __future__ import annotations

__all__ = ["tex_width", "TEXT_WIDTH", "EM"]

#: the text width of a sheet: A4 with 2.2 cm margins (templates/preamble.tex.j2), in pt
TEXT_WIDTH = 472.0
EM = 10.95                      #: 1 em of the 11 pt math fonts, in pt
_MU = EM / 18
_SCALE = 1.095                  # cm*10 metrics -> 11 pt
_SCRIPT = 0.78                  # script size / text size (8 pt / 11 pt; cmr8 is wider)
_SCRIPT2 = 0.82                 # scriptscript / script (6 pt / 8 pt; cmr6 wider still)

# glyph widths at 10 pt (cmmi10: italic letters; cmr10: digits, roman, symbols)
_ITALIC = dict(zip("abcdefghijklmnopqrstuvwxyz",
                   (5.29, 4.29, 4.33, 5.2, 4.65, 4.9, 4.7, 5.76, 3.45, 4.12, 5.2, 2.98, 8.78,
                    6.0, 4.85, 5.03, 4.46, 4.51, 4.69, 3.61, 5.72, 4.85, 7.16, 5.71, 4.9, 4.65)))
_ITALIC.update(zip("ABCDEFGHIJKLMNOPQRSTUVWXYZ",
                   (7.5, 7.59, 7.15, 8.28, 7.38, 6.43, 7.86, 8.31, 4.4, 5.55, 8.49, 6.81, 9.7,
                    8.03, 7.63, 6.42, 7.9, 7.59, 6.13, 5.84, 6.83, 5.83, 9.44, 8.28, 5.81, 6.83)))
_ROMAN = dict(zip("abcdefghijklmnopqrstuvwxyz",
                  (5.0, 5.56, 4.44, 5.56, 4.44, 3.06, 5.0, 5.56, 2.78, 3.06, 5.28, 2.78, 8.33,
                   5.56, 5.0, 5.56, 5.28, 3.92, 3.94, 3.89, 5.56, 5.28, 7.22, 5.28, 5.28, 4.44)))
_ROMAN.update({c: 7.5 for c in "ABCDEFGHIJKLMNOPQRSTUVWXYZ"})
_ROMAN.update({c: 5.0 for c in "0123456789"})
_ROMAN.update({" ": 3.33, ".": 2.78, ",": 2.78, "(": 3.89, ")": 3.89, "-": 3.33, "/": 5.0,
               ":": 2.78, ";": 2.78, "'": 2.78, "!": 2.78, "?": 4.72, "=": 7.78, "+": 7.78})
_OTHER = 5.0
_BIN = "+-"                      # binary operators (spaced 4 mu each side)
_REL = "=<>"                     # relations (5 mu)
#: commands: (width at 10 pt, class) -- class "bin", "rel", "op" or "ord"
_COMMANDS = {"quad": (10.0, "space"), "qquad": (20.0, "space"), " ": (3.33, "space"),
             ",": (1.67, "space"), ";": (2.78, "space"), ":": (2.22, "space"),
             "!": (-1.67, "space"), "pm": (7.78, "bin"), "mp": (7.78, "bin"),
             "cdot": (2.78, "bin"), "times": (7.78, "bin"), "leq": (7.78, "rel"),
             "geq": (7.78, "rel"), "approx": (7.78, "rel"), "dots": (13.4, "ord"),
             "ldots": (13.4, "ord"), "cdots": (13.4, "ord"), "det": (15.0, "op"),
             "log": (12.8, "op"), "exp": (15.0, "op"), "sin": (11.7, "op"),
             "cos": (13.3, "op"), "int": (5.6, "op"), "infty": (10.0, "ord"),
             "partial": (5.7, "ord"), "backslash": (5.0, "ord")}


class _Reader:
    """A cursor over a LaTeX string."""

    def __init__(self, s):
        self.s, self.i = s, 0

    def peek(self):
        return self.s[self.i] if self.i < len(self.s) else ""

    def group(self):
        """The next argument: a braced group's inside, or one token."""
        self.skip_spaces()
        if self.peek() == "{":
            depth, start = 0, self.i
            while self.i < len(self.s):
                c = self.s[self.i]
                if c == "\\":
                    self.i += 2
                    continue
                depth += c == "{"
                depth -= c == "}"
                self.i += 1
                if depth == 0:
                    return self.s[start + 1:self.i - 1]
            return self.s[start + 1:]
        if self.peek() == "\\":
            return self.command_token()
        c = self.peek()
        self.i += 1
        return c

    def command_token(self):
        start = self.i
        self.i += 1
        if self.i < len(self.s) and self.s[self.i].isalpha():
            while self.i < len(self.s) and self.s[self.i].isalpha():
                self.i += 1
        else:
            self.i += 1
        return self.s[start:self.i]

    def skip_spaces(self):
        while self.peek() == " ":
            self.i += 1


def _text_width(s):
    return sum(_ROMAN.get(c, _OTHER) for c in s)


def _measure(s, script=False):
    """Width (at 10 pt, text size) of math-mode LaTeX ``s``; scripts scaled."""
    r = _Reader(s)
    total, prev = 0.0, None          # prev: the class of the previous atom
    mu = _MU / _SCALE

    def add(w, cls):
        nonlocal total, prev
        if cls == "bin" and prev in (None, "bin", "rel", "open", "op", "punct"):
            cls = "ord"              # a sign, not an operator
        if not script:
            if cls == "bin" or prev == "bin":
                total += 4 * mu
            elif cls == "rel" or prev == "rel":
                total += 5 * mu
            elif prev == "punct":
                total += 3 * mu
            elif cls == "op" and prev not in (None, "open"):
                total += 3 * mu
        total += w
        prev = cls

    while r.i < len(r.s):
        c = r.peek()
        if c in " &~":
            r.i += 1
            if c == "~":
                add(3.33, "space")
            continue
        if c in "^_":
            r.i += 1
            arg = r.group()
            w = _measure(arg, True) * (_SCRIPT if not script else _SCRIPT2)
            # a sub- and superscript on one base stack: count the wider
            if r.peek() in "^_" and r.peek():
                r.i += 1
                w = max(w, _measure(r.group(), True) * (_SCRIPT if not script else _SCRIPT2))
            total += w + 0.5
            continue
        if c == "{":
            inner = r.group()
            add(_measure(inner, script), "ord")
            continue
        if c == "\\":
            cmd = r.command_token()[1:]
            if cmd in ("\\", "cr"):
                continue
            if cmd in ("frac", "dfrac", "tfrac"):
                num, den = r.group(), r.group()
                shrink = 1.0 if not script and cmd != "tfrac" else _SCRIPT2
                add(max(_measure(num, script), _measure(den, script)) * shrink + 2.4, "ord")
            elif cmd == "sqrt":
                add(_measure(r.group(), script) + 8.5, "ord")
            elif cmd in ("mathrm", "text", "operatorname", "textrm", "mathit"):
                arg = r.group()
                w = _measure(arg, script) if cmd == "mathit" else _text_width(
                    arg.replace("\\_", "_").replace("\\", ""))
                add(w, "op" if cmd == "operatorname" else "ord")
            elif cmd in ("mathbf", "boldsymbol"):
                add(_measure(r.group(), script) * 1.15, "ord")
            elif cmd in ("dot", "ddot", "dddot", "hat", "bar", "tilde", "vec", "overline",
                         "mathcal", "boxed"):
                w = _measure(r.group(), script)
                add(w + (6.0 if cmd == "boxed" else 0.0), "ord")
            elif cmd in ("left", "right", "bigl", "bigr", "Bigl", "Bigr", "big", "Big"):
                r.skip_spaces()
                d = r.command_token() if r.peek() == "\\" else r.group()
                w = 0.0 if d == "." else (4.6 if cmd.lower().startswith("big") else 5.5)
                add(w, "open" if cmd in ("left", "bigl", "Bigl") else "close")
            elif cmd in ("begin", "end"):
                r.group()
                if r.peek() == "[":
                    while r.peek() and r.peek() != "]":
                        r.i += 1
                    r.i += 1
            elif cmd in ("tag",):
                add(_text_width(r.group()) + 2 * 3.89, "ord")
            elif cmd in _COMMANDS:
                w, cls = _COMMANDS[cmd]
                add(w, cls)
            elif len(cmd) > 1:       # Greek letters and other symbols
                add(6.5 if cmd[0].isupper() else 5.8, "ord")
            else:                    # \{ \} \_ \# ...
                add(_OTHER, "ord")
            continue
        r.i += 1
        if c in _BIN:
            add(7.78, "bin")
        elif c in _REL:
            add(7.78, "rel")
        elif c == ",":
            add(2.78, "punct")
        elif c in "([":
            add(3.89, "open")
        elif c in ")]":
            add(3.89, "close")
        elif c.isdigit() or c in "./|'!":
            add(_ROMAN.get(c, _OTHER), "ord")
        else:
            add(_ITALIC.get(c, _OTHER), "ord")
    return total


def tex_width(s):
    """Estimated width in pt of the math-mode LaTeX ``s`` set in display style at 11 pt.

    Alignment marks ``&`` count nothing and a line break ``\\\\`` nothing: give
    it one line.
    """
    return _measure(s) * _SCALE
