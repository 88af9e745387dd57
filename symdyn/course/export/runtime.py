"""Grading one answer on a platform: what PrairieLearn's ``server.py`` and
Gradescope's ``run_autograder`` call.

A :class:`Grader` reads a variant's problem file text once and grades each
answer to it with the checker (the engine and diagnosis of ``symdyn
check``, through :func:`~symdyn.course.grade.check_answer` as ``symdyn
grade`` does): the ODE, the response and the transfer function of an
output. The score is from 0 to 1, with partial credit by the rubric
(:data:`PARTIAL`, or a rubric file's table), and the feedback is the
checker's explanation. Student text is only ever read by the safe parser.

>>> PARTIAL.score("wrong", ["sign"])
0.75
"""

from __future__ import annotations

import tomllib

from ...errors import ExpressionError, SymdynError
from ...model.problem import problem_from_dict
from ..grade import VERDICTS, Answer, Reference, check_answer
from ..rubric import Rubric

__all__ = ["Grader", "PARTIAL", "KINDS", "rubric_from_dict"]

#: The answers a platform grades with the checker.
KINDS = ("ode", "response", "transfer_function")
#: The default partial credit (of 1 point): a wrong sign or coefficient costs a
#: quarter, a missing or extra term, a wrong initial or final value, time
#: constant, pole, zero or gain half; any other finding (the wrong order, the
#: wrong variable, a name the problem does not use) takes everything.
PARTIAL = Rubric(points=1, deduct={
    "sign": 0.25, "coefficient": 0.25, "missing_term": 0.5, "extra_term": 0.5,
    "input_derivative_missing": 0.5, "forcing": 0.5, "symbolic": 0.5,
    "initial_value": 0.5, "initial_slope": 0.5, "final_value": 0.5, "time_constant": 0.5,
    "value": 0.5, "zero": 0.5, "pole": 0.5, "gain": 0.5})


def rubric_from_dict(d):
    """A :class:`~symdyn.course.rubric.Rubric` from the plain dict it was shipped as."""
    return Rubric(points=d["points"], unreadable=d["unreadable"], deduct=dict(d["deduct"]))


class Grader:
    """The grader of one variant: ``Grader(text, name).grade(kind, output, answer)``."""

    def __init__(self, text, name="problem.toml", rubric=None):
        self.problem = problem_from_dict(tomllib.loads(text), file=name, text=text)
        self.rubric = rubric or PARTIAL
        self._ref = Reference.of_problem(self.problem)

    def _transfer(self, output, text, source):
        from ...checker.transfer import check_transfer_function
        if output not in self._ref.names:
            return "unknown_output", (), f"{output!r} is no variable of the problem"
        if not text.strip():
            return "unreadable", (), "the answer is empty"
        try:
            v = check_transfer_function(self.problem, output, text, source=source)
        except ExpressionError as exc:
            return "unreadable", (), str(exc)
        except SymdynError as exc:
            return "not_checked", (), str(exc)
        if v.correct:
            return "right", (), ""
        return "wrong", v.findings, " ".join(f.message for f in v.findings)

    def grade(self, kind, output, answer, source=None):
        """``{"verdict", "score", "feedback"}`` of one answer: the score from 0 to
        1, the feedback the checker's explanation (why it is wrong, or why it
        cannot be read)."""
        answer = "" if answer is None else str(answer)
        if kind == "transfer_function":
            verdict, findings, message = self._transfer(output, answer, source)
        else:
            verdict, findings, message = check_answer(self._ref, Answer(0, "", "", output, kind,
                                                                       answer))
        points = self.rubric.points or 1
        score = self.rubric.score(verdict, [f.kind for f in findings]) / points
        if verdict == "right":
            feedback = "Right." + (f" {message}" if message else "")
        elif verdict == "wrong":
            feedback = message or "Wrong."
        elif verdict == "unreadable":
            feedback = f"Your answer cannot be read: {message}"
        else:
            feedback = f"{VERDICTS.get(verdict, verdict).capitalize()}: {message}"
        return {"verdict": verdict, "score": max(0.0, min(1.0, float(score))),
                "feedback": feedback}
