"""Figures of the mathematics: the response sketch and the linear graph.

Reads a solution's responses (:mod:`.sketch`: samples and marks, drawn as SVG
and, by :mod:`.sketch_tikz`, as TikZ) and a :class:`~symdyn.derivation.graph.LinearGraph`
(:mod:`.graph`, with the label placer of :mod:`.graph_geometry`); writes SVG
text through the small canvas of :mod:`.svg` and the plain data the LaTeX
templates draw. :mod:`.sampling` samples a response for its sketch. The
Bode figure (:mod:`.bode`) and the pole-zero map (:mod:`.polezero`) take
plain numbers (samples, break points, marks; poles and zeros) and write SVG
and TikZ, with their shared geometry in :mod:`.bode_layout`.
"""
