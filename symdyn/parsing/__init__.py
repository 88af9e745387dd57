"""The safe parser of user text: expressions, ODEs and their notations.

Takes text (the values, inputs and conditions of problem files, and
students' answers); returns sympy expressions. User text is read here and
only here; no Python is ever evaluated. :mod:`.expressions` turns
text into sympy expressions over a whitelist of names and functions;
:mod:`.notation` rewrites the derivative notations textbooks use (primes,
Leibniz, dots, LaTeX) into plain tokens first.
"""
