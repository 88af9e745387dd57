"""The export of a course to learning platforms (``symdyn export``).

Reads a problem folder (or one problem file) and draws its variants as
``symdyn variants`` does (:mod:`.collect`), each solved once
(:mod:`.answers`); writes one folder per platform: a PrairieLearn course's
questions (:mod:`.prairielearn`), a Gradescope autograder zip
(:mod:`.gradescope`), Moodle XML (:mod:`.moodle`) or a Canvas QTI 1.2 zip
(:mod:`.qti`), all through :func:`.platforms.export_course` (a temporary
folder renamed into place: nothing partial). The graders the platforms run
(PrairieLearn's ``server.py``, Gradescope's ``run_autograder``) call
:mod:`.runtime`, which reads an answer with the checker; the HTML of
statements and worked solutions is :mod:`.html`; the copy of symdyn shipped
with them is :mod:`.vendor`.
"""
