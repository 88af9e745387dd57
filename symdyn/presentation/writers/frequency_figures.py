"""The figures of a sheet's frequency-response section: per output and
input, the Bode figure and the pole-zero map, as SVG files beside the
Markdown sheet (:func:`frequency_names`, :func:`frequency_svgs`) and as
TikZ pictures in the LaTeX sheet (the ``bode_tikz`` and ``pole_zero_tikz``
filters of the templates' environment). Reads the sheet context's
``frequency`` part (:mod:`symdyn.presentation.sheet.frequency`); the
numbers are that part's, nothing is computed here.
"""

from __future__ import annotations

from ..figures.bode import bode_svg, bode_tikz
from ..figures.polezero import pole_zero_svg, pole_zero_tikz
from ..text.latex import name_latex

__all__ = ["frequency_names", "frequency_svgs", "figure_key", "bode_filter", "pole_zero_filter",
           "axis_labels"]


def figure_key(output, input):
    """The key of one transfer function's figures in ``frequency_files``."""
    return f"{output}|{input}"


def _responses(fo):
    rs = [fo["main"]] if fo["main"] is not None else []
    return [(i, r) for i, r in enumerate(rs + list(fo["others"]))]


def frequency_names(stem, ctx):
    """``{key: {"bode": file, "pole_zero": file}}``: the SVG files of each
    numeric transfer function's figures (``STEM-y-bode.svg`` and
    ``STEM-y-poles.svg`` for an output's first input, ``STEM-y-u-bode.svg``
    and ``STEM-y-u-poles.svg`` for another input ``u``)."""
    out = {}
    for fo in ctx.get("frequency") or []:
        for i, r in _responses(fo):
            if r["bode"] is None:
                continue
            tag = fo["name"] if i == 0 else f"{fo['name']}-{r['input']}"
            out[figure_key(fo["name"], r["input"])] = {"bode": f"{stem}-{tag}-bode.svg",
                                                       "pole_zero": f"{stem}-{tag}-poles.svg"}
    return out


def axis_labels(r, numbered):
    """The Bode figure's y labels: ``|G(jω)|`` (dB) and its angle (degrees),
    ``G`` subscripted with the input when the output has several."""
    g = f"G_{{{name_latex(r['input'])}}}" if numbered else "G"
    return {"magnitude_label": rf"$|{g}(j\omega)|$ (dB)",
            "phase_label": rf"$\angle {g}(j\omega)$ (deg)"}


def frequency_svgs(stem, ctx):
    """``{file name: SVG text}``: every figure :func:`frequency_names` names."""
    names = frequency_names(stem, ctx)
    files = {}
    for fo in ctx.get("frequency") or []:
        numbered = len(fo["others"]) > 0
        for _, r in _responses(fo):
            key = figure_key(fo["name"], r["input"])
            if key not in names:
                continue
            files[names[key]["bode"]] = bode_svg(r["bode"], **axis_labels(r, numbered))
            pz = r["pole_zero"]
            files[names[key]["pole_zero"]] = pole_zero_svg(pz["poles"], pz["zeros"])
    return files


def bode_filter(r, numbered=False):
    """A response's Bode figure as a tikzpicture (the ``bode_tikz`` filter)."""
    return bode_tikz(r["bode"], **axis_labels(r, numbered))


def pole_zero_filter(r):
    """A response's pole-zero map as a tikzpicture (the ``pole_zero_tikz`` filter)."""
    return pole_zero_tikz(r["pole_zero"]["poles"], r["pole_zero"]["zeros"])
