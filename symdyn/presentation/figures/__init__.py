"""Figures of the mathematics: the response sketch and the linear graph.

Reads a solution's responses (:mod:`.sketch`: samples and marks, drawn as SVG
and, by :mod:`.sketch_tikz`, as TikZ) and a :class:`~symdyn.derivation.graph.LinearGraph`
(:mod:`.graph`, with the label placer of :mod:`.graph_geometry`); writes SVG
text through the small canvas of :mod:`.svg` and the plain data the LaTeX
templates draw. The Bode plot and the nonlinear simulation's figure belong
here.
"""
