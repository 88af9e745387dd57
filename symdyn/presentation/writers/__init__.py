"""The formats: thin writers over one sheet body.

Reads a sheet's content (:mod:`symdyn.presentation.sheet`) and the figures;
writes files. :mod:`.render` fills the jinja2 templates (Markdown, LaTeX)
and compiles the PDF with TeX through :mod:`.tex` (sandboxed, time-limited);
:mod:`.json_result` writes the JSON result; :mod:`.notebook` the Jupyter
display; :mod:`.files` writes atomically with the user's umask;
:mod:`.formats` names the formats and audiences; :mod:`.template_cache`
keeps compiled templates between runs. The HTML writer goes here.
"""
