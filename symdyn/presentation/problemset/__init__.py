"""A folder of problems into one answer key (``symdyn build``).

Reads a folder of problem files (and its ``index.toml``); writes each
problem's sheets and the combined key. :mod:`.order` decides which files in
what order with what numbers; :mod:`.build` solves and writes them;
:mod:`.cache` keeps the record of what was written so that a rebuild redoes
only what changed; :mod:`.jobs` runs the work in worker processes;
:mod:`.key_pdf` assembles the combined key's LaTeX and PDF; :mod:`.workers`
counts the worker processes (``--jobs``).
"""
