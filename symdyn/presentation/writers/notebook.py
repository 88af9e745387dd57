"""Notebook display (Jupyter's ``_repr_html_``, ``_repr_markdown_``,
``_repr_latex_`` and ``_repr_svg_``),
registered by the presentation stage so that the stages before it never
import it. Each object shows itself as a textbook would:

* a :class:`~symdyn.model.problem.Problem`: its title, statement and linear graph;
* a :class:`~symdyn.solution.solve.Solution`: the whole worked solution, its
  figures inline;
* an :class:`~symdyn.solution.solve.OutputSolution`: its ODE, its response
  and its sketch;
* a :class:`~symdyn.checker.verdict.Verdict`: right or wrong, and its findings;
* the :class:`~symdyn.derivation.graph.LinearGraph` (``analyze(p).graph``): its
  drawing (SVG).

The HTML (what a notebook shows first) is the HTML sheet's own
(:mod:`.html_page`): math as MathML, figures inline SVG, every text from
the problem file escaped. In Markdown, figures are inline SVG (``data:``
URIs), so a notebook needs no files.
"""

from __future__ import annotations

import base64
from pathlib import Path

from ...lazyimport import lazy
from ...checker.verdict import Verdict
from ...model.problem import Problem
from ...derivation.graph import LinearGraph
from ...solution.solve import OutputSolution, Solution

# imported on first display, so that registering costs ``import symdyn`` nothing
_render = lazy("symdyn.presentation.writers.render")
_latex = lazy("symdyn.presentation.text.latex")
_graphfig = lazy("symdyn.presentation.figures.graph")
_sketch = lazy("symdyn.presentation.figures.sketch")
_usertext = lazy("symdyn.presentation.text.usertext")
_graph = lazy("symdyn.derivation.graph")
_page = lazy("symdyn.presentation.writers.html_page")

__all__ = ["markdown", "equations_latex", "problem_markdown", "output_markdown",
           "verdict_markdown", "register", "solution_html", "problem_html", "output_html",
           "verdict_html", "graph_svg", "graph_html"]


def _html(text, figures=None):
    """Markdown (the sheet's dialect) as the HTML sheet shows it, in a block."""
    body, _ = _page.markdown_html(text, figures or {})
    return f'<div class="symdyn">{body}</div>'


def _svg_uri(svg):
    return "data:image/svg+xml;base64," + base64.b64encode(svg.encode()).decode()


def markdown(sol):
    """The worked solution as Markdown, its figures inline."""
    files = _render.render_markdown(sol, "notebook/sheet.md")
    text = files.pop(Path("notebook/sheet.md"))
    for path, svg in files.items():
        text = text.replace(f"]({Path(path).name})", f"]({_svg_uri(svg)})")
    return text


def equations_latex(sol):
    """The input-output equations of a solution, as display LaTeX."""
    lines = []
    for name, res in sol.outputs.items():
        lhs, rhs = _latex.ode_latex(name, res.analysis.ode.lhs, res.analysis.ode.rhs)
        lines.append(f"{lhs[0]} &= {rhs[0]}")
    return "$$\\begin{aligned}" + " \\\\ ".join(lines) + "\\end{aligned}$$"


def graph_svg(lg):
    """The drawing of a linear graph (SVG text)."""
    layout = _graphfig.graph_layout(lg)
    names = {b.element.name: _latex.name_latex(b.element.name) for b in lg.branches}
    return _graphfig.graph_svg(layout, names)


def graph_html(lg):
    """A linear graph as HTML: its drawing, labelled."""
    return _html("![Linear graph of the system](graph.svg)", {"graph.svg": graph_svg(lg)})


def problem_markdown(problem, figure=None):
    """A problem: its title, statement and linear graph (``figure``: how the
    graph's SVG is linked; a ``data:`` URI by default)."""
    svg = graph_svg(_graph.build_graph(problem))
    parts = [f"**{_usertext.md_literal(problem.title)}**"]
    if problem.statement:
        parts.append(_usertext.md_block(problem.statement))
    parts.append(f"![Linear graph of the system]({(figure or _svg_uri)(svg)})")
    return "\n\n".join(parts)


def problem_html(problem):
    """A problem as HTML: its title, statement and linear graph."""
    figures = {}
    text = problem_markdown(problem, lambda svg: figures.setdefault("graph.svg", svg) and
                            "graph.svg")
    return _html(text, figures)


def solution_html(sol):
    """The worked solution as the HTML sheet shows it (its figures inline)."""
    files = _render.render_markdown(sol, "notebook/sheet.md")
    return _html(files.pop(Path("notebook/sheet.md")), _page.svg_files(files))


def output_html(res):
    """One output as HTML: its ODE, its response and its sketch."""
    figures = {}
    text = output_markdown(res, lambda svg: figures.setdefault("sketch.svg", svg) and
                           "sketch.svg")
    return _html(text, figures)


def verdict_html(verdict):
    """A check's verdict as HTML (its findings escaped)."""
    return _html(verdict_markdown(verdict))


def output_markdown(res, figure=None):
    """One output: its input-output ODE, its response and its sketch."""
    lhs, rhs = _latex.ode_latex(res.name, res.analysis.ode.lhs, res.analysis.ode.rhs)
    parts = [f"**{_latex.name_latex(res.name).join(('$', '$'))}**",
             f"$$\n{lhs[0]} = {rhs[0]}\n$$"]
    if res.response is not None and not hasattr(res.response, "values"):
        parts.append(f"$$\n{_latex.name_latex(res.name)}(t) = {_latex.latex(res.response)}\n$$")
    if res.figures is not None and res.response is not None:
        svg = _sketch.sketch_svg(_sketch.sketch_data(res), f"${_latex.name_latex(res.name)}$")
        parts.append(f"![Response of {res.name}]({(figure or _svg_uri)(svg)})")
    return "\n\n".join(parts)


def verdict_markdown(verdict):
    """A check's verdict: right or wrong, then each finding."""
    lines = [line for line in verdict.text().splitlines() if line.strip()]
    status, rest = (lines[0], lines[1:]) if lines else ("", [])
    detail = status.partition(":")[2].strip()
    head = "**Right.**" if verdict.correct else "**Wrong**" + (
        f": {_usertext.md_literal(detail)}" if detail else ".")
    items = [f"- {_usertext.md_literal(x.strip().removeprefix('- '))}" for x in rest]
    return "\n\n".join([head] + (["\n".join(items)] if items else []))


def register():
    """Give the records their notebook display."""
    Solution._repr_markdown_ = markdown
    Solution._repr_latex_ = equations_latex
    Problem._repr_markdown_ = problem_markdown
    OutputSolution._repr_markdown_ = output_markdown
    Verdict._repr_markdown_ = verdict_markdown
    Solution._repr_html_ = solution_html
    Problem._repr_html_ = problem_html
    OutputSolution._repr_html_ = output_html
    Verdict._repr_html_ = verdict_html
    LinearGraph._repr_svg_ = graph_svg
    LinearGraph._repr_html_ = graph_html
