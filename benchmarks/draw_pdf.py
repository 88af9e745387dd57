"""What the drawing of the system costs a PDF sheet: pdflatex with and without it.

    PYTHONPATH=. python -P benchmarks/draw_pdf.py [PROBLEM.toml ...]

Prints, per problem, the time to lay the drawing out (SVG and TikZ) and the
time of compile_pdf for the sheet with the drawing and without it (best of 5).
"""

from __future__ import annotations

import sys
import time

from symdyn.model.problem import load_problem
from symdyn.presentation.writers.render import compile_pdf, render_template, system_figure
from symdyn.presentation.sheet.content import sheet_context
from symdyn.solution.solve import solve


def best(f, n=5):
    out = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        out.append(time.perf_counter() - t)
    return min(out)


def main(paths):
    print(f"{'problem':32} {'layout svg':>10} {'tikz':>8} {'pdf with':>9} {'without':>8} {'delta':>7}")
    for path in paths:
        problem = load_problem(path)
        ctx = sheet_context(solve(problem))
        t_svg = best(lambda: system_figure(problem, "svg"))
        t_tikz = best(lambda: system_figure(problem, "tikz"))
        tikz = system_figure(problem, "tikz")
        with_ = render_template(None, "sheet.tex.j2", s=ctx, standalone=True, system_tikz=tikz)
        without = render_template(None, "sheet.tex.j2", s=ctx, standalone=True, system_tikz=None)
        a = best(lambda: compile_pdf(with_))
        b = best(lambda: compile_pdf(without))
        print(f"{path.split('/')[-1][:32]:32} {t_svg:10.3f} {t_tikz:8.3f} {a:9.2f} {b:8.2f} "
              f"{a - b:7.2f}")


if __name__ == "__main__":
    main(sys.argv[1:] or ["examples/ps3/problem1.toml", "examples/mechanical/three_dof.toml",
                          "examples/two-ports/dc_motor_gear.toml"])
