"""A worked sheet's content: plain data the templates lay out.

Reads a :class:`~symdyn.solution.solve.Solution`; writes dicts and lists of
printed formulas (no files, no formats). :mod:`.content` is the key's sheet
(given values, graph, equations, elimination, ODE, response, checks);
:mod:`.elimination` the lettered steps of an output's elimination;
:mod:`.heading` the head shared by every sheet (number, title, given values);
:mod:`.student` the student's sheet (the problem alone, no answer). The
sections of new routes (energy, impedance), of the frequency response and of
nonlinear problems go here beside them.
"""
