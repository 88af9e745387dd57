"""Printing: formulas and text as the sheet prints them.

Reads sympy expressions and the problem file's strings; writes LaTeX (and
Markdown-safe text). :mod:`.printer` is the sheet's one ``LatexPrinter``;
:mod:`.latex` its Jinja filters and displays; :mod:`.pagefit` breaks long
formulas to the page width that :mod:`.texwidth` estimates;
:mod:`.response_terms` orders a response's terms as a textbook writes them;
:mod:`.usertext` makes a statement, a title or a name safe for Markdown,
LaTeX, SVG and XML. Nothing here knows of sheets or files.
"""
