"""Stage 4, presentation: what a reader sees.

Takes a :class:`~symdyn.solution.solve.Solution`; returns text and files:
the sheet's plain data (:mod:`.sheet`), the one LaTeX printer
(:mod:`.latex`), the jinja2 rendering to Markdown, LaTeX and PDF
(:mod:`.render`), the SVG figures (:mod:`.figures`, :mod:`.svg`), the JSON
result (:mod:`.jsonout`), the answer key of a folder (:mod:`.build`) in
the problem set's order (:mod:`.problemset`), a student's problem sheet
(:mod:`.student`) and atomic file writing (:mod:`.files`). A new output
format goes here.
"""
