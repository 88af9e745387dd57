"""The formats: thin writers over one sheet body.

Reads a sheet's content (:mod:`symdyn.presentation.sheet`) and the figures;
writes files. :mod:`.render` fills the jinja2 templates (Markdown, LaTeX)
and compiles the PDF with TeX through :mod:`.tex` (sandboxed, time-limited;
TeX's outputs and the preamble's format file kept in the user's cache,
:mod:`symdyn.usercache`);
:mod:`.json_result` writes the JSON result; :mod:`.notebook` the Jupyter
display; :mod:`.files` writes atomically with the user's umask;
:mod:`.formats` names the formats and audiences; :mod:`.template_cache`
keeps compiled templates between runs. HTML: :mod:`.html_sheet` writes a
sheet as one self-contained page, made by :mod:`.html_page` from the
Markdown sheet (math as MathML by :mod:`.mathml`, figures inline SVG by
:mod:`.svg_inline`).
"""
