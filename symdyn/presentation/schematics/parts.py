"""The shared parts of the system drawing's layout: coordinates, labels, symbols.

See :mod:`symdyn.presentation.schematics.drawing` for the layout as a whole. A layout
works in its own coordinates, ``u`` along the row of bodies and ``w`` across
it; :meth:`LayoutBase.pt` maps them to the drawing (``[figure] direction``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import sympy

from ...lazyimport import lazy
from ...model.domains import GROUND_NAMES, Role
from ...model.elements import Passive, Source
from ..text.latex import name_latex
from ..text.usertext import tex_literal, tex_rich

schemdraw = lazy("schemdraw")
elm = lazy("schemdraw.elements")
sym = lazy("symdyn.presentation.schematics.symbols")
svgtext = lazy("schemdraw.backends.svgtext")

__all__ = ["LayoutBase", "Body", "PortHalf", "Schematic", "COLORS", "UNITS", "FONT_SIZE", "GAP", "HALF", "TOP",
           "is_ground_name", "label_name", "number_text"]

#: Label size (points) and drawing units per point (schemdraw: 0.5 inch a unit).
FONT_SIZE = 12
_PT = 1 / 36
#: The colour of each domain's drawing.
COLORS = {"translational": "black", "rotational": "#1f3a93", "electrical": "#8b1a1a",
          "fluid": "#0b6e8a", "thermal": "#b34700"}
#: The units of each kind's parameter (for ``--values``).
UNITS = {"mass": "kg", "spring": "N/m", "damper": "N s/m", "inertia": "kg m²",
         "torsional_spring": "N m/rad", "rotational_damper": "N m s/rad", "capacitor": "F",
         "inductor": "H", "resistor": "Ω", "fluid_capacitor": "m³/Pa",
         "fluid_inertor": "Pa s²/m³", "fluid_resistor": "Pa s/m³", "thermal_capacitor": "J/K",
         "thermal_resistor": "K/W"}
#: schemdraw's estimate of a text's width is Arial's; a viewer's sans-serif
#: (DejaVu Sans) runs up to a fifth wider
_WIDE = 1.22
GAP = 2.4          # the least length of a gap between two bodies
HALF = 0.3         # half the thickness of a lane's symbol
TOP = 1.0          # the room over a body for its arrow or label
#: the two-ports drawn only in a row that runs right (a lever's bar and a belt's
#: pulleys stand across the row, a rack under its pinion)
HORIZONTAL_ONLY = ("lever", "rack_pinion", "belt")


def is_ground_name(node):
    return node in GROUND_NAMES


@dataclass
class Body:
    """One node of a subsystem as drawn."""

    node: str
    masses: list = field(default_factory=list)
    base: object = None                   # the across source that drives it
    arrows: list = field(default_factory=list)
    floor: list = field(default_factory=list)
    ceiling: list = field(default_factory=list)
    left: list = field(default_factory=list)
    right: list = field(default_factory=list)
    outputs: list = field(default_factory=list)
    u0: float = 0.0
    u1: float = 0.0
    h: float = 0.0                        # half height (0 for a wire or a node dot)
    width: float = 0.0
    point: bool = False                   # a junction drawn as a dot
    lanes: tuple = (0, 0)                 # elements in the gaps left and right of it
    slots: list = field(default_factory=list)      # (element, offset): to the floor
    cslots: list = field(default_factory=list)     # (element, offset): to a ceiling
    spans_in: int = 0                     # elements carried over to it from the left
    span_ends: tuple = (0, 0)             # the spans that end on it, from the left and right
    sides: dict = field(default_factory=dict)      # side -> [(arrow's source, offset across)]
    tops: list = field(default_factory=list)       # the arrows drawn over it (rotational)
    rough: list = field(default_factory=list)      # its dry friction to ground (under it)
    rough_at: tuple = (0.0, 0.0)          # where the friction's name under it runs (from u0)


@dataclass(frozen=True)
class PortHalf:
    """One port of a two-port drawn as a branch of its own part (a box between
    its two nodes, named with the two-port and the port): how a two-port is
    drawn that cannot join two parts in the row (a port between two moving
    bodies, a part that two two-ports leave or enter, a loop of two-ports)."""

    name: str                     # the two-port's name (its ends are the two-port's)
    nodes: tuple
    domain: object
    port: int                     # 1 or 2
    twoport: object
    kind: str = "port_half"
    role: Role = Role.PORT

    @property
    def is_two_port(self):
        return False


@dataclass
class Schematic:
    """A laid-out drawing: the schemdraw Drawing and what each part is.

    ``parts``: ``(kind, name, element)`` with kind ``element``, ``body``,
    ``ground``, ``wire`` or ``label``; ``ends``: element name ->
    ``[(node, (x, y))]``; ``bodies``: node -> ``(x0, y0, x1, y1)``;
    ``grounds``: the ground lines ``((x0, y0), (x1, y1))``; ``labels``:
    ``(text, (x0, y0, x1, y1))``.
    """

    drawing: object
    parts: list
    ends: dict
    bodies: dict
    grounds: list
    labels: list
    tex: dict = field(default_factory=dict)      # label text -> its LaTeX


_UNICODE_TEX = {"²": "$^2$", "³": "$^3$", "Ω": "$\\Omega$"}


def _tex(text):
    """The LaTeX of a label the layout wrote: ``$...$`` parts are names printed
    by the sheet's printer (kept), the rest is escaped."""
    out = []
    for k, part in enumerate(text.split("$")):
        if k % 2:
            out.append(f"${part}$")
        else:
            t = tex_literal(part)
            t = re.sub("×10([⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)", lambda m: "$\\times 10^{"
                       + "".join(_UNSUPER[c] for c in m.group(1)) + "}$", t)
            for a, b in _UNICODE_TEX.items():
                t = t.replace(a, b)
            out.append(t)
    return "".join(out)


def label_name(text):
    """A LaTeX name as schemdraw's SVG text reads it (one level of subscript)."""
    out = name_latex(text).replace("\\mathrm", "")
    base, _, sub = out.partition("_")
    sub = sub.replace("{", "").replace("}", "").replace("_", "")
    base = base.replace("{", "").replace("}", "")
    return f"${base}_{{{sub}}}$" if sub else f"${base}$"


_SUPER = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
_UNSUPER = {v: k for k, v in zip("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")}


def number_text(v):
    """A value as a figure writes it: ``50``, ``0.05``, ``1×10⁻⁶``.

    >>> number_text(sympy.Rational(1, 20)), number_text(sympy.Rational(1, 10**6))
    ('0.05', '1×10⁻⁶')
    """
    v = sympy.nsimplify(v) if not isinstance(v, sympy.Basic) else v
    if v.is_Integer and abs(v) < 10**6:
        return str(v)
    x = float(v)
    if x != 0 and not 1e-3 <= abs(x) < 1e6:
        mant, exp = f"{x:.3e}".split("e")
        mant = mant.rstrip("0").rstrip(".")
        return f"{mant}×10{str(int(exp)).translate(_SUPER)}"
    return f"{x:.4g}"


class LayoutBase:
    """What every part of the layout uses: coordinates, labels, drawing a symbol."""

    def __init__(self, problem, values=False, figure=None):
        self.p = problem
        self.values = values
        self.fig = dict((getattr(problem, "figure", None) or {}) if figure is None else figure)
        self.direction = self.fig.get("direction", "right")
        if any(el.kind in HORIZONTAL_ONLY for el in problem.elements):
            self.direction = "right"      # drawn across the row only: the hint is not taken
        self.d = schemdraw.Drawing(show=False, canvas="svg")
        self.d.config(fontsize=FONT_SIZE, lw=1.6)
        self.parts, self.ends, self.bodies, self.grounds, self.labels = [], {}, {}, [], []
        self.tex = {}
        self.gap_arrows = {}              # source name -> (gap, lane) of its arrow
        self.rail = None                  # the ground wire a two-port leaves to a circuit
        self.halves = []                  # the ports of two-ports drawn as branches (PortHalf)
        self.color = "black"
        self.subs = problem.substitutions

    def branches(self):
        """The elements drawn within a part: the one-ports and the ports of the
        two-ports drawn as branches."""
        return [el for el in self.p.elements if not el.is_two_port] + self.halves

    # -- coordinates ------------------------------------------------------
    def pt(self, u, w):
        """The drawing point of layout point (u along the row, w across it)."""
        if self.direction == "up":
            return (w, u)
        if self.direction == "down":
            return (w, -u)
        return (u, w)

    def ext(self, text):
        """``(along u, along w)``: the room a label takes."""
        wd, ht, _ = svgtext.text_approx_size(text, size=FONT_SIZE)
        wd, ht = wd * _PT * _WIDE + 0.1, ht * _PT + 0.06
        return (wd, ht) if self.direction == "right" else (ht, wd)

    def rect(self, u0, w0, u1, w1):
        (x0, y0), (x1, y1) = self.pt(u0, w0), self.pt(u1, w1)
        return (min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1))

    # -- what is drawn ----------------------------------------------------
    def add(self, kind, name, e):
        self.d.add(e)
        self.parts.append((kind, name, e))
        return e

    def text(self, u, w, text, side="w", owner=None):
        """A label whose near edge is at (u, w): on the +w side (``w``), the
        +u side (``u``) or centred there (``c``)."""
        eu, ew = self.ext(text)
        if side == "w":
            box = (u - eu / 2, w, u + eu / 2, w + ew)
        elif side == "u":
            box = (u, w - ew / 2, u + eu, w + ew / 2)
        elif side == "-u":
            box = (u - eu, w - ew / 2, u, w + ew / 2)
        else:
            box = (u - eu / 2, w - ew / 2, u + eu / 2, w + ew / 2)
        r = self.rect(*box)
        cx, cy = (r[0] + r[2]) / 2, (r[1] + r[3]) / 2
        self.add("label", text, sym.Text((cx, cy), text, color=self.color, size=FONT_SIZE,
                                         box=r))
        self.labels.append((text, r, owner))
        self.tex.setdefault(text, _tex(text))
        return box

    def label(self, el, extra=""):
        """The label of an element: its name (``[figure] labels``), with ``--values``
        its value and unit."""
        if isinstance(el, PortHalf):
            return self.label(el.twoport) + f", port {el.port}"
        user = self.fig.get("labels", {}).get(el.name)
        text = user or label_name(el.name)
        law = getattr(el, "law_symbol", None)
        if law is not None and getattr(el, "law", None) is not None and not user:
            # a nonlinear element: its name as a function of its variable, k(x), b(v)
            text = text[:-1] + "(" + label_name(str(law))[1:-1] + ")$"
        tail = ""
        if self.values:
            v = self._value(el)
            if v:
                tail = f": {v}" if getattr(el, "kinetic", None) is not None else f" = {v}"
        text, tail = text, tail + extra
        if user:
            self.tex[text + tail] = tex_rich(user) + _tex(tail)
        return text + tail

    def _value(self, el):
        if isinstance(el, Passive) and el.kinetic is not None:      # dry friction
            unit = el.domain.through_unit
            out = []
            f = "T" if el.domain.name == "rotational" else "F"      # a torque or a force
            for key, v in ((f + "_k", el.kinetic), (f + "_s", el.static)):
                if key.endswith("_s") and v == el.kinetic:
                    continue
                v = v.xreplace(self.subs) if isinstance(v, sympy.Basic) else v
                if isinstance(v, sympy.Basic) and not v.free_symbols:
                    out.append(f"{label_name(key)} = {number_text(v)} {unit}")
            return ", ".join(out)
        if isinstance(el, Passive):
            v, unit = el.value, UNITS.get(el.kind, "")
        elif isinstance(el, Source):
            v = el.input.amplitude
            d = el.domain
            unit = d.through_unit if el.role == Role.THROUGH_SOURCE else d.across_unit
            unit = unit.replace("^2", "²").replace("^3", "³")
        else:                   # a two-port: its own parameters (_ratio_text)
            return ""
        v = v.xreplace(self.subs) if isinstance(v, sympy.Basic) else v
        if not isinstance(v, sympy.Basic) or v.free_symbols:
            return ""
        return f"{number_text(v)} {unit}".strip()

    def end(self, el, node, u, w):
        self.ends.setdefault(el.name, []).append((node, self.pt(u, w)))

    def two_term(self, cls, el, a, b, na, nb, **kw):
        """A two-terminal symbol from layout point a (node na) to b (node nb)."""
        e = cls(self.pt(*a), self.pt(*b), color=self.color, **kw)
        self.add("element", el.name, e)
        self.end(el, na, *a)
        self.end(el, nb, *b)
        return e

    def electrical(self, el, a, b, na, nb):
        """schemdraw's own circuit element from a to b."""
        kind = el.kind
        if kind == "resistor":
            e = elm.Resistor()
        elif kind == "inductor":
            e = elm.Inductor2(loops=3)
        elif kind == "capacitor":
            e = elm.Capacitor()
        elif kind == "voltage_source":
            e = elm.SourceV()
        elif kind == "current_source":
            e = elm.SourceI()
        else:                   # a two-port's port: a box on the branch
            return self.two_term(sym.Lump, el, a, b, na, nb, fill="#f4f4f4")
        e = e.endpoints(self.pt(*a), self.pt(*b)).color(self.color)
        self.add("element", el.name, e)
        self.end(el, na, *a)
        self.end(el, nb, *b)
        return e

    def wire(self, *points):
        pts = [self.pt(*p) for p in points]
        e = sym.Shape(color=self.color)
        e.line(*pts)
        self.add("wire", None, e)

