"""Rewriting of ODE text: LaTeX, Leibniz, primes, calls and implicit names.

Private to :mod:`symdyn.parsing.expressions`: these functions turn the tokens of one
side of a hand-derived ODE (``\\frac{dv_M}{dt}``, ``\\dot{x}_M``,
``d^2x/dt^2``, ``v_M'(t)``, ``bx``) into tokens of names with derivative
orders, numbers and operators.  They never build an expression; the
caller resolves names and parses the result.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

__all__ = ["Tok", "is_op", "ode_tokens", "GREEK_LETTERS"]

#: The Greek letters by name, with the character each is drawn as: one table
#: for the parser (``\\tau``, ``tau``), the LaTeX printer and the SVG writer.
GREEK_LETTERS = {
    "alpha": "α", "beta": "β", "gamma": "γ", "delta": "δ", "epsilon": "ε", "varepsilon": "ε",
    "zeta": "ζ", "eta": "η", "theta": "θ", "vartheta": "ϑ", "iota": "ι", "kappa": "κ",
    "lambda": "λ", "mu": "μ", "nu": "ν", "xi": "ξ", "pi": "π", "rho": "ρ", "sigma": "σ",
    "tau": "τ", "upsilon": "υ", "phi": "φ", "varphi": "φ", "chi": "χ", "psi": "ψ",
    "omega": "ω", "Gamma": "Γ", "Delta": "Δ", "Theta": "Θ", "Lambda": "Λ", "Xi": "Ξ",
    "Pi": "Π", "Sigma": "Σ", "Upsilon": "Υ", "Phi": "Φ", "Psi": "Ψ", "Omega": "Ω"}
_GREEK = frozenset(n for n in GREEK_LETTERS if not n.startswith("var"))
_LATEX_NAMES = {"varepsilon": "epsilon", "vartheta": "theta", "varphi": "phi",
                "ln": "log", "arctan": "atan", "arcsin": "asin", "arccos": "acos",
                **{n: n for n in "sin cos tan exp log sinh cosh tanh sqrt".split()}}
_LATEX_SKIP = frozenset([",", ";", ":", "!", " ", *"quad qquad left right big Big "
                         "bigl bigr Bigl Bigr displaystyle".split()])
_LATEX_TEXT = frozenset("mathrm operatorname mathit text rm".split())
_FRAC = frozenset(("\\frac", "\\dfrac", "\\tfrac"))
_DOTS = {"\\dot": 1, "\\ddot": 2, "\\dddot": 3}


@dataclass
class Tok:
    kind: str  # num name cmd op prime lbrace rbrace brack sub, then dop leaf func
    text: str
    pos: int
    order: int = 0      # derivative order of a name
    value: tuple = ()   # what a leaf or func token stands for


def is_op(tok, text):
    return tok.kind == "op" and tok.text == text


def _group(toks, i, ctx, cmd):
    """Read a ``{...}`` group or a single token (a name, a number, a Greek
    letter) at ``i``; return (tokens, next)."""
    if i < len(toks) and toks[i].kind == "lbrace":
        depth = 0
        for j in range(i, len(toks)):
            depth += {"lbrace": 1, "rbrace": -1}.get(toks[j].kind, 0)
            if depth == 0:
                return toks[i + 1:j], j + 1
        raise ctx.error("unbalanced braces", toks[i].pos)
    if i < len(toks) and (toks[i].kind in ("name", "num")
                          or (toks[i].kind == "cmd" and toks[i].text[1:] in _GREEK)):
        return [toks[i]], i + 1
    raise ctx.error(f"{cmd.text} needs an argument in braces", cmd.pos)


def _plain_text(inner, ctx, cmd):
    if not inner or any(t.kind not in ("name", "num") for t in inner):
        raise ctx.error(f"{cmd.text} must hold a plain name or number", cmd.pos)
    return "".join(t.text for t in inner)


def _words(toks, ctx):
    """LaTeX names and spacing, subscripts (``x_{M}``, ``\\Omega_J``) and dots
    (``\\dot{x}_M``, ``\\ddot x``)."""
    out, i = [], 0
    while i < len(toks):
        tok, i = toks[i], i + 1
        cmd = tok.text[1:] if tok.kind == "cmd" else None
        if tok.kind == "sub":
            if not out or out[-1].kind != "name":
                raise ctx.error("names may not start with '_'", tok.pos)
            inner, i = _group(toks, i, ctx, replace(tok, text="'_'"))
            sub = _plain_text(_words(inner, ctx), ctx, tok)
            out[-1] = replace(out[-1], text=f"{out[-1].text}_{sub}")
        elif tok.text in _DOTS and cmd:
            inner, i = _group(toks, i, ctx, tok)
            inner = _words(inner, ctx)
            if len(inner) != 1 or inner[0].kind != "name":
                raise ctx.error(f"{tok.text} must be applied to one variable", tok.pos)
            out.append(replace(inner[0], order=inner[0].order + _DOTS[tok.text]))
        elif cmd in _LATEX_SKIP:
            if cmd in ("left", "right") and i < len(toks) and toks[i].kind == "brack":
                toks[i] = Tok("op", "(" if toks[i].text == "[" else ")", toks[i].pos)
        elif cmd in ("cdot", "times"):
            out.append(Tok("op", "*", tok.pos))
        elif cmd in _GREEK or cmd in _LATEX_NAMES:
            out.append(Tok("name", _LATEX_NAMES.get(cmd, cmd), tok.pos))
        elif cmd in _LATEX_TEXT:
            inner, i = _group(toks, i, ctx, tok)
            out.append(Tok("name", _plain_text(inner, ctx, tok), tok.pos))
        elif cmd is None or tok.text in _FRAC:
            out.append(tok)
        else:
            raise ctx.error(f"unknown LaTeX command {tok.text}", tok.pos)
    return out


def _match_order(toks, j):
    """An order ``2``, ``{2}`` or ``(2)`` at ``j``: (order, next) or None."""
    if j < len(toks) and toks[j].kind == "num" and toks[j].text.isdigit():
        return int(toks[j].text), j + 1
    if (j + 2 < len(toks) and toks[j].text in ("(", "{") and toks[j + 2].text in (")", "}")
            and toks[j + 1].kind == "num" and toks[j + 1].text.isdigit()):
        return int(toks[j + 1].text), j + 3
    return None


def _skip_call_t(toks, j):
    if (j + 2 < len(toks) and is_op(toks[j], "(") and toks[j + 1].kind == "name"
            and toks[j + 1].text == "t" and is_op(toks[j + 2], ")")):
        return j + 3
    return j


def _match_numerator(toks, j, names):
    """``d``, ``d^2``, ``d x``, ``d^2 x``, ``dx``, ``d2x``: (order, name, next)."""
    tok = toks[j]
    if tok.kind != "name" or tok.order:
        return None
    if tok.text == "d":
        order, j = None, j + 1
        if j < len(toks) and is_op(toks[j], "**"):
            if _match_order(toks, j + 1) is None:
                return None
            order, j = _match_order(toks, j + 1)
        name = j < len(toks) and toks[j].kind == "name" and names.time_function(toks[j].text)
        if name and not toks[j].order:
            return order, name, _skip_call_t(toks, j + 1)
        return order, None, j
    m = re.fullmatch(r"d([0-9]*)([A-Za-z].*)", tok.text)
    name = m and names.atom(tok.text) is None and names.time_function(m.group(2))
    if name:
        return int(m.group(1)) if m.group(1) else None, name, _skip_call_t(toks, j + 1)
    return None


def _match_denominator(toks, j):
    """``dt``, ``d t``, ``dt^2``, ``dt^{2}``, ``dt2``: (order, next) or None."""
    text = toks[j].text if j < len(toks) and toks[j].kind == "name" else ""
    if re.fullmatch(r"dt[0-9]+", text):
        return int(text[2:]), j + 1
    if text == "dt":
        j += 1
    elif text == "d" and j + 1 < len(toks) and toks[j + 1].text == "t":
        j += 2
    else:
        return None
    return _match_order(toks, j + 1) if j < len(toks) and is_op(toks[j], "**") else (1, j)


def _derivative(num, den, pos, ctx):
    order = num[0] or 1
    if order != den[0]:
        raise ctx.error(f"derivative orders differ: d^{order} over dt^{den[0]}", pos)
    return Tok("dop" if num[1] is None else "name", num[1] or "d/dt", pos, order=order)


def _collapse_calls(toks, names, ctx):
    """``v_M(t)``, ``v_M'(t)``: drop the ``(t)`` after a time function."""
    out, i = [], 0
    while i < len(toks):
        tok, i = toks[i], i + 1
        out.append(tok)
        if tok.kind == "name" and names.time_function(tok.text):
            j = i
            while j < len(toks) and toks[j].kind == "prime":
                j += 1
            if j < len(toks) and is_op(toks[j], "("):
                if _skip_call_t(toks, j) == j:
                    raise ctx.error(f"write {tok.text} or {tok.text}(t)", tok.pos)
                out.extend(toks[i:j])
                i = j + 3
    return out


def _fracs(toks, names, ctx):
    """``\\frac{a}{b}``: a Leibniz derivative, or else ``(a)/(b)``."""
    out, i = [], 0
    while i < len(toks):
        tok = toks[i]
        if tok.kind != "cmd":
            out.append(tok)
            i += 1
            continue
        top, i = _group(toks, i + 1, ctx, tok)
        bottom, i = _group(toks, i, ctx, tok)
        top = _collapse_calls(_fracs(top, names, ctx), names, ctx)
        bottom = _fracs(bottom, names, ctx)
        num = _match_numerator(top, 0, names) if top else None
        den = _match_denominator(bottom, 0)
        if num and den and num[2] == len(top) and den[1] == len(bottom):
            out.append(_derivative(num, den, tok.pos, ctx))
        else:
            left, right, slash = (Tok("op", s, tok.pos) for s in "()/")
            out += [left, *top, right, slash, left, *bottom, right]
    return out


def ode_tokens(toks, names, ctx):
    """Rewrite one side of an ODE into leaf, func, num and op tokens."""
    toks = [Tok("op", "(" if t.kind == "lbrace" else ")", t.pos)
            if t.kind in ("lbrace", "rbrace") else t
            for t in _fracs(_words(toks, ctx), names, ctx)]
    out, i = [], 0
    while i < len(toks):            # Leibniz inline: dv_M/dt, d^2 x/dt^2, d/dt
        num = _match_numerator(toks, i, names)
        den = (_match_denominator(toks, num[2] + 1)
               if num and num[2] < len(toks) and is_op(toks[num[2]], "/") else None)
        if den:
            out.append(_derivative(num, den, toks[i].pos, ctx))
            i = den[1]
        else:
            out.append(toks[i])
            i += 1
    toks = []
    for tok in out:                 # products inside one word: bx is b*x
        if tok.kind == "name" and names.atom(tok.text) is None:
            parts = names.split(tok.text)
            if parts is None:
                raise names.unknown(tok, ctx)
            toks += [Tok("name", p, tok.pos) for p in parts[:-1]]
            tok = replace(tok, text=parts[-1])
        toks.append(tok)
    out = []
    for tok in _collapse_calls(toks, names, ctx):
        if tok.kind == "prime":
            if not out or out[-1].kind != "name":
                raise ctx.error("a prime (') must follow the name of a variable", tok.pos)
            out[-1] = replace(out[-1], order=out[-1].order + 1)
        else:
            out.append(tok)
    toks, out = out, []
    for i, tok in enumerate(toks):  # d/dt x, d/dt (...)
        dop = toks[i - 1] if i and toks[i - 1].kind == "dop" else None
        if dop and tok.kind == "name" and names.time_function(tok.text):
            tok = replace(tok, order=tok.order + dop.order)
        elif dop and is_op(tok, "("):
            out.append(Tok("func", "d/dt", dop.pos, value=("dop", dop.order, "d/dt")))
        elif dop or (tok.kind == "dop" and i + 1 == len(toks)):
            raise ctx.error("d/dt must be followed by a variable or by ( )", tok.pos)
        if tok.kind != "dop":
            out.append(names.resolve(tok, ctx) if tok.kind == "name" else tok)
    return out
