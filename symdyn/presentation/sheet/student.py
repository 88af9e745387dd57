"""A student's problem sheet: what the problem asks, none of its answers.

The context holds the title, the problem's number, the statement, the given
values, what to find (each output in words and symbols, with its unit) and,
when there is one, the problem's figure; the linear graph only when the
problem file asks for it (``[sheet] student_graph = true``: drawing it is
part of the solution). Nothing derived is in it: no equation, no ODE, no
response, no key figure, no check.

The figure is one slot, :class:`SheetFigure` (the problem's drawing, e.g.
its schematic): SVG text or an SVG file name for Markdown, TikZ code or a
PDF file name for LaTeX.

>>> SheetFigure(svg="<svg/>").for_markdown("p1")
('p1-figure.svg', '<svg/>')
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass

import sympy

from ...errors import RenderError
from ...model.domains import VARIABLE_WORDS, Role, is_ground
from ...model.elements import TwoPort
from .content import given_rows, graph_context, heading
from ..text.usertext import one_line

__all__ = ["SheetFigure", "student_context", "student_json", "drawing_figure", "FIGURE_SUFFIX"]

#: A figure's SVG written beside a Markdown sheet is named ``STEM-figure.svg``.
FIGURE_SUFFIX = "-figure.svg"
_FILE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,120}")


@dataclass(frozen=True)
class SheetFigure:
    """The problem's figure on a student's sheet (the one slot for it).

    Parameters
    ----------
    svg : str, optional
        SVG text: a Markdown sheet writes it beside itself as
        ``STEM-figure.svg`` and shows it.
    svg_file : str, optional
        Or the name of an SVG file already beside the Markdown sheet.
    tikz : str, optional
        LaTeX code of a ``tikzpicture`` (made by symdyn's code, never the
        user's text: it is put into the LaTeX as it is); a PDF needs this.
    pdf_file : str, optional
        Or the name of a PDF file beside the ``.tex`` (``\\includegraphics``;
        for ``.tex`` output only: TeX reads no file outside its scratch folder).
    caption : str
        The words under the figure.
    """

    svg: str | None = None
    svg_file: str | None = None
    tikz: str | None = None
    pdf_file: str | None = None
    caption: str = "The system."

    def __post_init__(self):
        for key, suffix in (("svg_file", ".svg"), ("pdf_file", ".pdf")):
            name = getattr(self, key)
            if name is not None and not (_FILE_NAME.fullmatch(name) and name.endswith(suffix)
                                         and ".." not in name):
                raise RenderError(f"the figure's {key} {one_line(name)!r} is not a plain "
                                  f"file name ending in {suffix} (letters, digits, . _ -)")

    def for_markdown(self, stem):
        """``(file name, SVG text or None)`` of the Markdown sheet's figure, or None."""
        if self.svg is not None:
            return f"{stem}{FIGURE_SUFFIX}", self.svg
        if self.svg_file is not None:
            return self.svg_file, None
        return None

    def for_latex(self, pdf=False):
        """``{"tikz"}`` or ``{"pdf_file"}`` for the LaTeX sheet, or None; a PDF
        (``pdf``) takes TikZ only."""
        if self.tikz is not None:
            return {"tikz": self.tikz, "pdf_file": None}
        if self.pdf_file is not None:
            if pdf:
                raise RenderError("a student sheet's PDF can show its figure only as TikZ code "
                                  "(the figure's pdf_file is for .tex output)")
            return {"tikz": None, "pdf_file": self.pdf_file}
        return None


def _quantity(lg, name):
    """What the output ``name`` is: ``{"quantity", "relation", "kind", "element", "unit"}``
    (relation "of", "through", "across" or "at port k of")."""
    for b in lg.branches:
        el, dom = b.element, b.domain
        through, across, disp = VARIABLE_WORDS.get(dom.name, ("through variable",
                                                              "across variable", None))
        grounded = is_ground(b.tail) or is_ground(b.head)
        kind = el.kind.replace("_", " ") if isinstance(el, TwoPort) else el.info.word
        if b.port is not None:
            where = f"at port {b.port} of"
        else:
            where = None
        source = b.category.is_source
        mass_like = b.category == Role.A and grounded
        if name == b.through:
            rel = where or ("of" if source else "through")
            return {"quantity": through, "relation": rel, "kind": kind, "element": el.name,
                    "unit": dom.through_unit}
        if name == b.across:
            rel = where or ("of" if source or mass_like else "across")
            return {"quantity": across, "relation": rel, "kind": kind, "element": el.name,
                    "unit": dom.across_unit}
        if b.port is None and dom.displacement and name == f"{dom.displacement}_{el.name}":
            return {"quantity": disp or "displacement", "relation": "of" if mass_like
                    else "across", "kind": kind, "element": el.name,
                    "unit": dom.displacement_unit or ""}
    return {"quantity": None, "relation": None, "kind": None, "element": None, "unit": ""}


def student_context(sol, figure=None, number=None):
    """Everything a student's sheet shows, as plain data (no answers).

    ``figure`` is a :class:`SheetFigure`, or None for the drawing of the
    system (:func:`drawing_figure`; none when it cannot be drawn); ``number`` replaces the
    problem file's ``number`` (an index file's, in ``symdyn build``). The
    figure's files are chosen by the renderer: here it is kept as it is.
    """
    problem = sol.problem
    nonlinear = getattr(sol, "nonlinear", False)
    lg = sol.model.graph if nonlinear else sol.analysis.graph
    outputs = []
    for name in (problem.outputs if nonlinear else sol.outputs):
        outputs.append({"name": name, **_quantity(lg, name)})
    if figure is None:
        figure = drawing_figure(problem)
    if figure is not None and not isinstance(figure, SheetFigure):
        raise RenderError("the sheet's figure must be a SheetFigure")
    number = number if number is not None else problem.number
    return {
        "audience": "student",
        "nonlinear": nonlinear,
        "title": one_line(problem.title),
        "number": number,
        "heading": heading(number, one_line(problem.title)),
        "statement": problem.statement,
        "given": given_rows(problem),
        "outputs": outputs,
        "default_outputs": False if nonlinear else sol.analysis.default_outputs,
        "graph": graph_context(lg, problem) if problem.student_graph else None,
        "figure": figure,
    }


def drawing_figure(problem):
    """The drawing of the problem's system (:mod:`symdyn.presentation.schematics.drawing`)
    as a sheet's figure, SVG and TikZ; None when the layout cannot draw it
    cleanly (``symdyn draw`` says why)."""
    from ...errors import DrawError
    from ..schematics.drawing import schematic_svg, schematic_tikz
    try:
        return SheetFigure(svg=schematic_svg(problem), tikz=schematic_tikz(problem))
    except DrawError:
        return None


def _given_json(g):
    if g["what"] == "input":
        return {"name": g["name"], "what": "input", "shape": g["shape"],
                "amplitude": sympy.sstr(g["amplitude"]), "for_t_positive": sympy.sstr(g["smooth"])}
    return {"name": g["name"], "what": g["what"], "value": sympy.sstr(g["value"])}


def student_json(ctx):
    """The JSON of a student's sheet: what the problem gives and asks, nothing
    derived (README, "The JSON result": ``"audience": "student"``)."""
    from ...version import __version__
    data = {
        "symdyn_version": __version__,
        "audience": "student",
        "title": ctx["title"],
        "number": ctx["number"],
        "statement": ctx["statement"],
        "given": [_given_json(g) for g in ctx["given"]],
        "outputs": [{"variable": o["name"], "quantity": o["quantity"],
                     "relation": o["relation"], "kind": o["kind"], "element": o["element"],
                     "unit": o["unit"]}
                    for o in ctx["outputs"]],
        "student_graph": ctx["graph"] is not None,
    }
    return json.dumps(data, indent=2, ensure_ascii=False) + "\n"
