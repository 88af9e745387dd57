"""Stage 5, presentation: what a reader sees, one sub-package per product.

Reads a :class:`~symdyn.solution.solve.Solution` (and its problem); writes text
and files. The sub-packages are layered, each importing only those listed
before it (``tests/test_architecture.py`` and the import-linter contracts in
``pyproject.toml`` hold them to it):

* :mod:`.text`: printing a formula as the sheet prints it (the one LaTeX
  printer, its widths, page fit, textbook forms of a response) and the
  problem file's own text made safe for each format;
* :mod:`.figures`: the time sketches, the linear graph's drawing and their
  SVG canvas (the Bode and simulation figures go here too);
* :mod:`.schematics`: the drawing of the physical system;
* :mod:`.sheet`: a worked sheet's content as plain data for the templates
  (steps, elimination, heading, the student's sheet);
* :mod:`.writers`: the formats, as thin writers over one sheet body:
  Markdown, LaTeX and PDF (through TeX), HTML (one self-contained page:
  MathML, inline SVG), JSON, the notebook display, safe file writing;
* :mod:`.problemset`: a folder of problems into one answer key: its order,
  the build's record of what it wrote, its worker processes, the combined
  key, its PDF and its HTML (``answer-key.html``, ``index.html``).
"""
