"""Notebook display of a solution (Jupyter's ``_repr_markdown_`` and
``_repr_latex_``), registered by the presentation stage so that the
solution stage never imports it."""

from __future__ import annotations

from .._lazy import lazy
from ..solution.solve import Solution

# imported on first display, so that registering costs ``import symdyn`` nothing
_render = lazy("symdyn.presentation.render")
_latex = lazy("symdyn.presentation.latex")

__all__ = ["markdown", "equations_latex", "register"]


def markdown(sol):
    """The worked solution as Markdown (figures left out)."""
    return _render.render_markdown(sol, None)[None]


def equations_latex(sol):
    """The input-output equations of a solution, as display LaTeX."""
    lines = []
    for name, res in sol.outputs.items():
        lhs, rhs = _latex.ode_latex(name, res.analysis.ode.lhs, res.analysis.ode.rhs)
        lines.append(f"{lhs[0]} &= {rhs[0]}")
    return "$$\\begin{aligned}" + " \\\\ ".join(lines) + "\\end{aligned}$$"


def register():
    """Give :class:`~symdyn.solution.solve.Solution` its notebook display."""
    Solution._repr_markdown_ = markdown
    Solution._repr_latex_ = equations_latex
