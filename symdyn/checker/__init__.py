"""The checker: is a student's hand derivation right, and if not, why.

Takes a problem and a student's text (an ODE or a response); returns a
:class:`~symdyn.checker.verdict.Verdict` with its findings. The text is
read by the safe parser (:mod:`.odetext` for ODEs); the right answer comes
from the derivation and solution stages.
"""
