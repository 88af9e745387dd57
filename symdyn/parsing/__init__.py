"""The safe parser of user text: expressions, ODEs and their notations.

Problem files (values, inputs, conditions) and student answers are read
here and only here; no Python is ever evaluated. :mod:`.expressions` turns
text into sympy expressions over a whitelist of names and functions;
:mod:`.notation` rewrites the derivative notations textbooks use (primes,
Leibniz, dots, LaTeX) into plain tokens first.
"""
