"""Issue #32, first contact: the shipped examples' statements say what is
given and what is asked, as the seed problem set does
(/work/shared/seeds/problem-set-3-linear-graphs.txt: "A step input of force
F is applied to the mass at time t = 0 ... Derive, solve, and sketch the
velocity of the mass, using b = 2, M = 5, and F = 10"), and nothing that is
the student's to find: not the system's order, its energy stores, its normal
tree, a count of its loops or nodes, its equation or its response. Their math
is math: a problem's symbol (``b1``, ``Omega``, ``K1``, ``M = 5``) is never
a bare word, and every ``$...$`` span is one the sheets print as math.

The checker (:func:`statement_faults`) is tested on bad statements too, so
that a quiet checker cannot pass for clean statements.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest

from symdyn.errors import SymdynError
from symdyn.model.units import parse_quantity
from symdyn.presentation.text.usertext import MAX_MATH_SPANS, math_latex, md_block, tex_rich

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
#: every shipped example (not invalid/, which holds problems to refuse; not an index file)
FILES = sorted(p for p in EXAMPLES.glob("*/*.toml")
               if p.parent.name not in ("invalid", "course") and p.name != "index.toml")
IDS = [p.relative_to(EXAMPLES).with_suffix("").as_posix() for p in FILES]

# --- what a statement must not say ----------------------------------------------------

#: (what is given away, the words that give it away: case aside)
GIVEAWAYS = [
    ("the order", r"\border\b"),                                     # first-order, order 2
    ("the energy stores", r"\benergy[- ]stor\w*|\bstorage\b|\b(?:in)?dependent\b"),
    ("the normal tree", r"\btrees?\b|\bcut[- ]?sets?\b|\bstate[- ]variables?\b"
                        r"|\blinear graph\s*:|->"),                 # g -> 1 is a graph's branch
    ("a count of loops or nodes", r"\b(?:one|two|three|four|five|six|single|only|\d+)\s+"
                                  r"(?:[a-z]+\s+)?(?:loops?|nodes?|meshes)\b"),
    ("the equation", r"[A-Za-z0-9_})]'+(?=\s*[-=+*/()]|\s*$)"       # v_M' + ..., x'' =
                     r"|\bd\w*\s*/\s*dt\b|\\frac\s*\{\s*d|\\dot\b"  # dv/dt, \frac{d v}{dt}, \dot
                     r"|\bs\s*\^\s*\d"),                            # M s^2 + b s + k
    ("the response", r"\bexp\s*\(|\be\s*\^|\btime constants?\s*(?:is|are|equals?|=|:)"
                     r"|\\?\btau\s*=|\b(?:over|under|critically)[- ]?damped\b|\boscillat"
                     r"|\bpoles?\b|\b(?:final|steady[- ]state|initial) values?\s*(?:is|are|=)"
                     r"|\b(?:natural frequency|damping ratio)\s*(?:is|=)"),
]

#: a statement asks for something (the seeds: "Draw ...", "Derive, solve, and sketch ...")
ASKS = re.compile(r"\b(?:find|derive|sketch|draw|determine|solve|calculate)\b", re.I)

#: names that are also English words a statement uses as words (an element may be named
#: after what it is: cantilever_beam's spring is ``beam``); like ``a``, ``A`` and ``I``
#: they are symbols only before ``=`` or ``(``
ENGLISH = frozenset({"a", "A", "I", "beam", "bar", "arm", "base", "body", "gear", "lever",
                     "load", "mass", "motor", "pipe", "pump", "rod", "shaft", "spring", "tank",
                     "valve", "wall", "wheel", "in", "is", "it", "at", "as", "by", "of", "on",
                     "or", "to", "an", "be", "no", "up"})

_SPAN = re.compile(r"\$([^$]+)\$")
_WORD = re.compile(r"(?<![A-Za-z0-9_\\])[A-Za-z][A-Za-z0-9_]*")
#: a unit's text after a number: up to 4 words of unit characters, no sentence punctuation
_UNIT_WORDS = re.compile(r"\s+([^\s,;:.!?$]+(?: [^\s,;:.!?$]+){0,3})")


def declared_names(data):
    """The problem's parameter and element names (the symbols its statement may use)."""
    names = set(data.get("parameters") or {})
    names.update(e["name"] for e in data.get("element", []) if isinstance(e, dict) and "name" in e)
    return names


def statements(data):
    """``(where, text)`` of each statement of a problem file: the top-level one, a
    variant's template (``{{name}}`` read as a value, 1) and a ``[sheet]`` one."""
    out = [("statement", data.get("statement"))]
    for table in ("variants", "sheet"):
        sub = data.get(table)
        if isinstance(sub, dict) and isinstance(sub.get("statement"), str):
            out.append((f"{table}.statement",
                        re.sub(r"\{\{\s*[A-Za-z_][A-Za-z0-9_]*\s*\}\}", "1", sub["statement"])))
    return [(w, t) for w, t in out if isinstance(t, str)]


def _unit_length(text, names):
    """How many characters at the head of ``text`` (what follows a ``$...$``
    span that ends with a number) are that number's unit: ``$M = 5$ kg``,
    ``$b = 2$ N s/m``. The longest run of up to 4 words that symdyn reads as a
    unit; after its first word, no word of it is one of the problem's names."""
    m = _UNIT_WORDS.match(text)
    if not m:
        return 0
    words = m.group(1).split(" ")
    for k in range(len(words), 0, -1):
        if any(w in names for w in words[1:k]):
            continue
        unit = " ".join(words[:k])
        try:
            if parse_quantity(f"1 {unit}") is not None:
                return m.start(1) + len(unit)
        except SymdynError:
            pass
    return 0


def bare_names(text, names):
    """The problem's names that ``text`` writes as words outside ``$...$``, with
    the rule for names that are also words: a single letter other than
    ``a``, ``A`` and ``I`` is a symbol wherever it stands (no English word is
    one; a part label ``(b)`` aside); ``a``, ``A``, ``I`` and the words of
    :data:`ENGLISH` only before ``=`` or a call's ``(`` (``A = 2``, ``I(t)``);
    any other name of 2 characters or more always (``b1``, ``Omega``, ``Vs``,
    ``qin``). A unit after a number (``$M = 5$ kg``) is no name."""
    found, pos, after_number = [], 0, False
    for m in list(_SPAN.finditer(text)) + [None]:
        segment = text[pos:m.start() if m else len(text)]
        skip = _unit_length(segment, names) if after_number else 0
        for w in _WORD.finditer(segment, skip):
            tok, rest = w.group(), segment[w.end():]
            if tok not in names:
                continue
            assigned = re.match(r"\s*=|\(", rest) is not None
            before = segment[w.start() - 1:w.start()]
            if tok in ENGLISH:
                bad = assigned
            elif len(tok) == 1 and before == "(" and rest.startswith(")"):
                bad = False                                   # a part label: (a), (b)
            else:
                bad = True
            if bad:
                found.append(tok)
        if m is None:
            break
        after_number = re.search(r"[0-9]\s*$", m.group(1)) is not None
        pos = m.end()
    return found


def unreadable_math(text):
    """The ``$...$`` spans the sheets would print as text, dollars and all (not
    math the safe parser reads), and a ``$`` left without its pair."""
    spans = list(_SPAN.finditer(text))
    bad = [m.group(0) for m in spans[:MAX_MATH_SPANS] if math_latex(m.group(1)) is None]
    bad += [m.group(0) for m in spans[MAX_MATH_SPANS:]]
    if _SPAN.sub("", text).count("$"):
        bad.append("an unpaired $")
    return bad


def statement_faults(text, names):
    """Every fault of a statement, one line each (empty when it is clean)."""
    faults = []
    for what, pattern in GIVEAWAYS:
        for m in re.finditer(pattern, text, flags=re.I):
            faults.append(f"gives away {what}: {m.group(0)!r}")
    for name in bare_names(text, names):
        faults.append(f"the name {name} is a word, not math: write ${name}$")
    for span in unreadable_math(text):
        faults.append(f"{span} is not math the sheets can print")
    if not ASKS.search(text):
        faults.append("asks for nothing (find, derive, sketch, draw ...)")
    return faults


# --- the shipped examples ---------------------------------------------------------------

@pytest.mark.parametrize("path", FILES, ids=IDS)
def test_the_statement_gives_nothing_away_and_its_math_is_math(path):
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    found = statements(data)
    assert found, f"{path.name} has no statement"
    names = declared_names(data)
    faults = [f"{where}: {f}" for where, text in found for f in statement_faults(text, names)]
    assert faults == [], "\n".join(faults)


@pytest.mark.parametrize("path", FILES, ids=IDS)
def test_the_statement_prints_as_math_in_markdown_and_latex(path):
    """Through the sheets' own printers: no span is left as escaped dollars,
    and each of the problem's names in the statement prints as its symbol."""
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    for where, text in statements(data):
        md, tex = md_block(text), tex_rich(text)
        assert "\\$" not in md and "\\$" not in tex, (where, md)
        assert md.count("$") == tex.count("$") == text.count("$")


def test_every_example_is_checked():
    assert len(FILES) >= 20 and all(p.parent.name in {"ps3", "mechanical", "two-ports",
                                                      "domains", "nonlinear", "routes",
                                                      "frequency"}
                                    for p in FILES)


# --- the checker catches a bad statement -------------------------------------------------

#: ps3/problem4's old statement, as it was shipped
OLD_PROBLEM4 = """
A translational system: a step force F acts on a massless, rigid bar (it can neither store nor
dissipate energy and cannot rotate, so it is a single velocity node). The
bar is connected to ground through damper b1, and, in parallel with
it, through spring K in series with damper b2 (bar -> K -> junction -> b2 -> ground). This is a
first-order system (one independent energy store, the spring). The system is relaxed for t < 0.
Using b1 = 1, b2 = 2, K = 3 and F = 10, derive, solve and sketch the force in the spring and the
force in damper b1.
"""


def test_the_checker_catches_the_old_statements():
    faults = statement_faults(OLD_PROBLEM4, {"b1", "b2", "K", "F"})
    text = "\n".join(faults)
    for what in ("the order: 'order'", "the energy stores: 'independent'",
                 "the energy stores: 'energy store'", "a count of loops or nodes: 'single velocity "
                 "node'", "the normal tree: '->'"):
        assert f"gives away {what}" in text, what
    assert bare_names(OLD_PROBLEM4, {"b1", "b2", "K", "F"}) == [
        "F", "b1", "K", "b2", "K", "b2", "b1", "b2", "K", "F", "b1"]
    old_p2 = ("The damper and spring are therefore in series with the source (one loop). "
              "Find the force in the spring.")
    assert statement_faults(old_p2, {"b", "K", "V"}) == [
        "gives away a count of loops or nodes: 'one loop'"]
    old_p3 = ("An angular velocity source Omega drives a rotational damper b1. Using b1 = 1 and "
              "Omega = 10, find the torque in damper b1.")
    assert bare_names(old_p3, {"Omega", "b1", "J"}) == ["Omega", "b1", "b1", "Omega", "b1"]


@pytest.mark.parametrize("text, what", [
    ("Find v_M: M v_M' + b v_M = F.", "the equation"),
    ("Find x: x'' + 3 x' + 2 x = 1.", "the equation"),
    ("Find v: M dv/dt + b v = F.", "the equation"),
    ("Find $X(s)$: the denominator is M s^2 + b s + k.", "the equation"),
    ("Find v_M; the time constant is 2.5 s.", "the response"),
    ("Find v(t) = 5 - 5 exp(-2 t/5).", "the response"),
    ("It is underdamped. Find x.", "the response"),
    ("Find x; it oscillates forever.", "the response"),
    ("A second order system. Find x.", "the order"),
    ("The normal tree holds K. Find F_K.", "the normal tree"),
    ("Linear graph: F g -> 1. Find v.", "the normal tree"),
    ("There are two velocity nodes. Find v.", "a count of loops or nodes"),
])
def test_the_checker_catches_each_giveaway(text, what):
    assert any(f.startswith(f"gives away {what}") for f in statement_faults(text, set())), text


def test_the_checker_reads_math_units_and_english_words():
    names = {"M", "m", "b", "A", "I", "a", "beam", "k_eq", "fv1", "K1", "E", "qin"}
    ok = ("A mass $M$ on a beam, with $m = 2 kg$ and $b = 50$ N s/m, $A = 1$ m, $I = 3$. "
          "Find a velocity: I ask for it. $k_eq = 3*E*I/L^3$, $fv1$ and $K1$ (a) and (b).")
    assert statement_faults(ok, names) == []
    # the unit after a number is read by symdyn's own unit reader, the next word is not one
    assert bare_names("Using $m = 10$ m, b = 2, find it.", names) == ["b"]
    assert bare_names("With $x = 1$ kg M, find it.", names) == ["M"]
    bad = "A = 2, I = 3, a = 1, beam = 4; M, m, b, fv1, K1 and qin. Find E(t)."
    assert bare_names(bad, names) == ["A", "I", "a", "beam", "M", "m", "b", "fv1", "K1", "qin",
                                      "E"]
    # relations, units and a name at an argument are math the sheets print
    assert statement_faults("At rest for $t < 0$, $v_M(0) = 3 m/s$, $J = 0.01 kg*m^2$; find "
                            "$x$ for $0 \\leq t <= 1$.", {"J"}) == []
    assert statement_faults("Find $F(t) = F u_s(t)$ and $x$.", {"F"}) == [
        "$F(t) = F u_s(t)$ is not math the sheets can print"]
    assert statement_faults("Find $x$ for $5.", set()) == ["an unpaired $ is not math the sheets "
                                                           "can print"]
    assert statement_faults("The mass $M$ is given.", {"M"}) == [
        "asks for nothing (find, derive, sketch, draw ...)"]
