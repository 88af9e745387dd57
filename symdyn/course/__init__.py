"""Stage 6, the course: what a class needs around the answer keys.

Reads problem files, rosters, a class's answers and rubrics; writes variant
folders, student and key sheets per variant, grades and reports. Per-student
variants (:mod:`.variants`, their TOML text in :mod:`.tomltext`), rosters and
assignments (:mod:`.roster`, :mod:`.csvfile`), class grading with the
checker (:mod:`.grade`, its rubric in :mod:`.rubric` and report in
:mod:`.report`) and the command line's parsers for them (:mod:`.commands`).
The export to learning platforms (PrairieLearn, Gradescope, Moodle, QTI) is
the sub-package :mod:`.export` (``symdyn export``).
"""
