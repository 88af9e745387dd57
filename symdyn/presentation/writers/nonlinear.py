"""A nonlinear problem's sheet in every format: Markdown with its SVG figures,
LaTeX, PDF and the JSON result (DESIGN's nonlinear fields)."""

from __future__ import annotations

import json
from pathlib import Path

import sympy

from ...nonlinear.equations import as_expr

from ...errors import RenderError
from ..figures.sketch import sketch_svg
from ..sheet.nonlinear import nonlinear_context
from .json_result import to_json
from ..sheet.energy import energy_json

__all__ = ["render_nonlinear", "nonlinear_json"]


def _str(e):
    return None if e is None else sympy.sstr(as_expr(e))


def _mat(M):
    return [[sympy.sstr(M[i, j]) for j in range(M.cols)] for i in range(M.rows)]


def nonlinear_json(sol):
    """The JSON result of a nonlinear problem as a dict."""
    from ...version import __version__
    model, lin, sim = sol.model, sol.linearization, sol.simulation
    linear = to_json(sol.linear) if sol.linear is not None else None
    outputs = []
    for out in sol.problem.outputs:
        lo = next((o for o in (linear or {}).get("outputs", []) if o["variable"] == out), None)
        outputs.append({
            "variable": out,
            "operating_value": _str(lin.y_star.get(out)),
            "linearized": lo,
            "largest_difference": sol.differences.get(out),
            "closed_form": None if sol.closed is None or out not in sol.closed.responses else [
                {"from": a, "to": None if b == float("inf") else b, "expression": _str(e)}
                for a, b, e in sol.closed.responses[out]],
            "closed_form_difference": sol.closed_differences.get(out),
        })
    return {
        "symdyn_version": __version__,
        "title": sol.problem.title,
        "nonlinear": True,
        "order": len(model.states),
        "state_variables": model.state_names,
        "state_equations": {x.name: _str(model.substituted(model.f[x])) for x in model.states},
        "operating_points": [{"values": {x.name: _str(v) for x, v in p.values.items()},
                              "inputs": {k: _str(v) for k, v in p.inputs.items()},
                              "stable": p.stable, "how": p.how,
                              "eigenvalues": [[e.real, e.imag] for e in p.eigenvalues],
                              "linearized_about": p is sol.point}
                             for p in sol.equilibria],
        "linearization": {"states": model.state_names, "inputs": list(model.inputs),
                          "outputs": list(sol.problem.outputs), "A": _mat(lin.A),
                          "B": _mat(lin.B), "C": _mat(lin.C), "D": _mat(lin.D),
                          "differentiable": lin.why is None, "why": lin.why},
        "simulation": {"method": sim.method, "rtol": sim.rtol, "atol": sim.atol,
                       "t_end": sol.t_end, "t": sim.t, "y": sim.y,
                       "events": [{"t": t, "what": what} for t, what in sim.events],
                       "stopped": sim.stopped},
        "outputs": outputs,
        "notes": list(sol.notes),
        **({"energy": energy_json(sol.energy)} if getattr(sol, "energy", None) is not None
           else {}),
    }


def render_nonlinear(sol, fmt, output=None, templates=None, ctx=None):
    """``{path: data}`` of a nonlinear problem's sheet in ``fmt`` (``ctx``: its
    content, when the caller has it already, e.g. with a problem set's number)."""
    from ..figures.graph import graph_svg
    from .render import (_stem, compile_pdf, graph_names, render_template, system_figure,
                         system_name)

    if fmt == "json":
        text = json.dumps(nonlinear_json(sol), indent=2, ensure_ascii=False) + "\n"
        return {Path(output) if output else None: text}
    ctx = ctx or nonlinear_context(sol)
    if fmt == "md":
        files = {}
        folder = Path(output).parent if output else None
        stem = _stem(output, sol)
        sketches = {o["name"]: f"{stem}-{o['name']}.svg" for o in ctx["outputs"]}
        graph_file, system_file = f"{stem}-graph.svg", None
        if folder is not None:
            svg = system_figure(sol.problem)
            if svg is not None:
                system_file = system_name(stem)
                files[folder / system_file] = svg
            files[folder / graph_file] = graph_svg(ctx["graph"]["layout"], graph_names(ctx))
            for o in ctx["outputs"]:
                files[folder / sketches[o["name"]]] = sketch_svg(o["sketch"], f"${o['name']}$")
        text = render_template(templates, "nonlinear.md.j2", s=ctx, figures=folder is not None,
                               sketch_files=sketches, graph_file=graph_file,
                               system_file=system_file, h="#", checks=True)
        files[Path(output) if output else None] = text
        return files
    tex = render_template(templates, "nonlinear.tex.j2", s=ctx, standalone=True, checks=True,
                          system_tikz=system_figure(sol.problem, "tikz"))
    if fmt == "tex":
        return {Path(output) if output else None: tex}
    if fmt == "pdf":
        return {Path(output): compile_pdf(tex, _stem(output, sol))}
    raise RenderError(f"unknown format {fmt!r}")
