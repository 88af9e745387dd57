"""Verdicts and findings of :mod:`symdyn.checker.ode`, and the helpers its two halves share.

:mod:`symdyn.checker.ode` (hand-derived ODEs) and :mod:`symdyn.checker.response`
(hand-solved responses) both import from here: the :class:`Verdict` and
:class:`Finding` they return, :data:`FINDING_KINDS`, reading a student's text
with every unknown name collected, and comparing two expressions at sample
values of their symbols.  Import the public names from :mod:`symdyn.checker.ode`.

>>> f = Finding("sign", "The term in v_M has the wrong sign.", term="v_M")
>>> print(Verdict("v_M", "ode", [f]).text())
incorrect: 1 issue with your ODE for v_M
- The term in v_M has the wrong sign. [sign]
"""

from __future__ import annotations

import difflib
import math
import random
from dataclasses import dataclass, field

import sympy

from ..model.elements import Passive
from ..errors import ExpressionError, ProblemError
from ..parsing.bounds import OutOfRange, check_constants, expansion, mp_value
from ..parsing.expressions import TIME, UnknownNameError
from ..model.problem import output_names

__all__ = ["Finding", "Verdict", "FINDING_KINDS", "CHECKED", "hint_message", "Vocabulary",
           "vocabulary", "unknown_findings", "read_answer", "as_number", "as_text", "same_function",
           "check_numbers"]

t = TIME
#: Every finding kind, in words.
FINDING_KINDS = {
    "dimension": "a term has a dimension the others do not have",
    "order": "the ODE has the wrong order",
    "missing_term": "a term of the right ODE is missing",
    "extra_term": "a term is there that the right ODE does not have",
    "coefficient": "a coefficient is wrong",
    "sign": "a term has the wrong sign",
    "input_derivative_missing": "a derivative of an input is missing on the right-hand side",
    "forcing": "the right-hand side is not the right function of time",
    "unknown_name": "a name the problem does not use",
    "not_linear": "the equation is not linear",
    "wrong_output": "the equation is for another variable",
    "initial_value": "the response starts at the wrong value",
    "initial_slope": "the response starts with the wrong slope",
    "final_value": "the response settles at the wrong value",
    "time_constant": "the response has the wrong exponentials (time constants, frequencies)",
    "value": "the response has wrong values",
    "symbolic": "right with the problem's numbers, wrong as a formula in its symbols",
    "not_laplace": "a Laplace-domain equation that is not one with zero initial conditions",
    "not_storage": "a state variable that is not an energy-storage variable",
    "dependent_state": "a state variable that is not independent of the others",
    "missing_state": "fewer state variables than the order",
    "state_equation": "a state equation is wrong",
    "missing_equation": "a state equation is missing",
    "zero": "a zero of the transfer function is wrong or missing",
    "pole": "a pole of the transfer function is wrong (its denominator)",
    "gain": "the transfer function has the wrong gain",
    "jump": "a variable jumps (or not) at t = 0 other than the answer says",
    "initial_derivative": "a higher derivative at 0+ is wrong",
    "energy_term": "an element's energy (or dissipation function) has the wrong form",
    "magnitude": "the magnitude |G(jw)| is wrong",
    "corner": "a corner frequency is wrong or missing",
    "resonance": "the resonance frequency is wrong",
    "bandwidth": "the bandwidth is wrong",
    "dc_gain": "the DC gain is wrong",
    "impulse": "the impulses at t = 0 the response holds are wrong",
}
#: What each kind of check is about, as the verdict's first line names it.
CHECKED = {"ode": "ODE", "response": "response", "order": "order", "states": "state variables",
           "state_equations": "state equations", "transfer_function": "transfer function",
           "initial": "initial values", "energy": "energies", "frequency": "frequency response"}
_MAX_UNKNOWN = 20
_EXACT_TERMS = 200      # same_function cancels exactly only up to this size
_EXACT_BITS = 256


@dataclass(frozen=True)
class Finding:
    """One difference from the right answer."""

    kind: str
    message: str
    term: str | None = None
    expected: str | None = None
    given: str | None = None
    #: the message of ``--hint``: which part is wrong, never the right form
    #: (None: made from ``kind`` and ``term`` by :func:`hint_message`)
    hint: str | None = None

    def as_dict(self):
        return {"kind": self.kind, "term": self.term, "expected": self.expected,
                "given": self.given, "message": self.message}

    def hinted(self):
        """The finding as ``--hint`` shows it: the hint as its message, no expected value."""
        return Finding(self.kind, self.hint or hint_message(self), self.term, None, self.given,
                       self.hint)


_HINTS = {
    "order": "The order is wrong.",
    "missing_term": "A term is missing ({term}).",
    "extra_term": "The term in {term} should not be there.",
    "coefficient": "The coefficient of {term} is wrong.",
    "sign": "The term in {term} has the wrong sign.",
    "input_derivative_missing": "A term of the right-hand side is missing ({term}).",
    "forcing": "The right-hand side is wrong.",
    "wrong_output": "The equation is not for the variable asked for.",
    "initial_value": "The response starts at the wrong value.",
    "initial_slope": "The response starts with the wrong slope.",
    "final_value": "The response settles at the wrong value.",
    "time_constant": "The exponentials (time constants, frequencies) are wrong.",
    "value": "The response has wrong values.",
    "symbolic": "Right with the numbers, but not as a formula in the symbols.",
    "not_storage": "{term} is not an energy-storage variable.",
    "dependent_state": "{term} is not independent of your other states.",
    "missing_state": "You have too few state variables.",
    "state_equation": "The state equation of {term} is wrong.",
    "missing_equation": "The state equation of {term} is missing.",
    "zero": "The numerator (the zeros) is wrong.",
    "pole": "The denominator (the poles) is wrong ({term}).",
    "gain": "The gain is wrong.",
    "jump": "{term} is wrong: think about what happens at t = 0.",
    "initial_derivative": "{term} is wrong.",
    "impulse": "The impulse at t = 0 is wrong: what reaches the output without storage?",
}


def hint_message(finding):
    """Which part is wrong, for ``--hint``: the kind and the term, no right form (unknown
    names, non-linear and unreadable equations keep their message: it gives nothing away)."""
    form = _HINTS.get(finding.kind)
    if form is None:
        return finding.message
    return form.format(term=finding.term or "a term")


@dataclass(frozen=True)
class Verdict:
    """Whether a hand-derived ODE (``checked="ode"``) or response is right;
    ``scale`` is the factor of the student's ODE over the right one."""

    output: str | None
    checked: str
    findings: tuple = ()
    scale: str | None = None
    correct: bool = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "findings", tuple(self.findings))
        object.__setattr__(self, "correct", not self.findings)

    def text(self):
        """``correct``, or ``incorrect: ...`` and one line per finding."""
        if self.correct:
            return "correct"
        n, what = len(self.findings), CHECKED.get(self.checked, self.checked)
        whose = f" for {self.output}" if self.output else ""
        lines = [f"incorrect: {n} issue{'s' * (n > 1)} with your {what}{whose}"]
        return "\n".join(lines + [f"- {f.message} [{f.kind}]" for f in self.findings])

    def hinted(self):
        """The verdict as ``--hint`` shows it: which part is wrong, not the right form."""
        return Verdict(self.output, self.checked, [f.hinted() for f in self.findings])

    def as_dict(self):
        return {"correct": self.correct, "output": self.output, "checked": self.checked,
                "scale": self.scale, "findings": [f.as_dict() for f in self.findings]}


# --- names ------------------------------------------------------------------------

@dataclass
class Vocabulary:
    """The names a student may write for one problem and output."""

    output: str
    symbols: dict       # parameters and element names
    functions: list     # the output first, every other variable, the inputs
    inputs: list
    aliases: dict       # short names: x for x_M, y for the output, u for the input
    definitions: dict   # element symbol -> its value (M -> 5 when M is no parameter)


def vocabulary(problem, output):
    names = output_names(problem.elements)
    if output not in names:
        raise ProblemError(f"the output {output!r} is not a variable of the problem",
                           file=problem.file, key="--output",
                           hint=f"its variables are {', '.join(names)}")
    inputs = [s.name for s in problem.sources]
    functions = list(dict.fromkeys([output, *names, *inputs]))
    taken = set(functions) | set(problem.symbols)
    aliases, definitions = {}, {}
    for el in problem.elements:
        own = [] if el.is_two_port else [v for v in names if v.endswith(f"_{el.name}")]
        for v in own if output in own else ():
            if v[:-len(el.name) - 1] not in taken:
                aliases.setdefault(v[:-len(el.name) - 1], v)
        sym = problem.symbols.get(el.name)
        if (isinstance(el, Passive) and sym is not None and el.name not in problem.values
                and el.value is not None and el.value != sym):
            definitions[sym] = el.value
    for short, target in (("y", output), ("u", inputs[0] if len(inputs) == 1 else None)):
        if target and short not in taken:
            aliases[short] = target
    return Vocabulary(output, dict(problem.symbols), functions, inputs, aliases, definitions)


def unknown_findings(unknown, vocab):
    own = [f"{a} for {v}" for a, v in vocab.aliases.items()]
    listing = (f"parameters and elements {', '.join(vocab.symbols) or '(none)'}; the output "
               f"{vocab.output}; inputs {', '.join(vocab.inputs) or '(none)'}"
               + (f"; short names {', '.join(own)}" if own else "") + "; and t")
    everything = [*vocab.symbols, *vocab.functions, *vocab.aliases]
    out = []
    for name in unknown:
        near = [n for n in everything if n.lower() == name.lower()]
        near = near or difflib.get_close_matches(name, everything, n=1, cutoff=0.7)
        hint = f" Did you mean {near[0]}?" if near else ""
        out.append(Finding("unknown_name", f"{name!r} is not a name in this problem.{hint} "
                           f"The names you can use: {listing}.", term=name, given=name))
    return out


def read_answer(parse):
    """``parse(unknown)`` again with each unknown name it meets added to the
    list ``unknown``, to collect them all; a text that is still unreadable
    raises its first error."""
    unknown, first = [], None
    for _ in range(_MAX_UNKNOWN):
        try:
            return parse(list(unknown)), unknown
        except UnknownNameError as exc:
            first = first or exc
            if exc.name in unknown:
                raise first from None
            unknown.append(exc.name)
        except ExpressionError:
            if first is not None:
                raise first from None
            raise
    raise first

# --- comparing expressions ---------------------------------------------------------

def as_number(x):
    """A sympy number as a Python complex, at 30 digits; ValueError (an
    :class:`~symdyn.parsing.bounds.OutOfRange`) for one beyond floating
    point, decided before sympy's adaptive evaluation chases it."""
    mp_value(x)
    return complex(sympy.N(x, 30))


def check_numbers(expr, problem, what):
    """Refuse an answer that holds a number beyond floating point once the
    problem's values are put in (``(M + b)^999`` with M = 5, b = 2 is
    7^999): comparing it would need exact arithmetic on huge expressions.

    Raises
    ------
    ExpressionError
    """
    try:        # the values are not put in first: 1000^(M^8) would be built exactly
        check_constants(expr, problem.substitutions)
    except OutOfRange as exc:
        raise ExpressionError(f"{what}: with the problem's values, {exc}") from None


def _affordable(d):
    """Whether ``d`` is small enough to be cancelled exactly within a few
    tenths of a second (a few hundred terms of short coefficients)."""
    terms, bits = expansion(d, _EXACT_TERMS)
    return terms <= _EXACT_TERMS and bits <= _EXACT_BITS


def as_text(x):
    """A sympy number or expression (never from text)."""
    return sympy.Integer(x) if isinstance(x, int) else x


def same_function(a, b, rtol=1e-12, sampler=None):
    """``a == b`` at three sets of values of their symbols (exactly, where
    a set of values hits a pole)."""
    a, b = as_text(a), as_text(b)
    d = a - b
    if d == 0:
        return True
    rng = random.Random(1)
    syms = sorted(d.free_symbols, key=str)
    for _ in range(3 if syms else 1):
        vals = sampler() if sampler else {s: sympy.Rational(rng.randint(50, 300), 100)
                                          for s in syms}
        try:
            dv, av, bv = (abs(as_number(x.xreplace(vals))) for x in (d, a, b))
        except (TypeError, ValueError, ZeroDivisionError):
            break
        if not all(map(math.isfinite, (dv, av, bv))):
            break
        if not dv <= rtol * max(av, bv):
            return False
    else:
        return True
    if not _affordable(d):      # no exact cancellation of huge expressions: not shown equal
        return False
    try:
        return sympy.cancel(sympy.together(sympy.expand(d))) == 0
    except (sympy.PolynomialError, TypeError, ValueError):
        return False
