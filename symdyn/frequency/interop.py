"""symdyn's model handed on: python-control and scipy.signal objects.

:func:`to_control` and :func:`to_scipy` take a solved problem whose every
parameter has a value and return a :class:`Models` record: the transfer
function of each solved output from each input that reaches it, and the
state equations ``x' = A x + B u`` with the solved outputs that are a
combination of the states and inputs as the rows of ``C`` and ``D``. With
an input-derivative term ``E u'`` the state is shifted,
``z = x - E u`` (``z' = A z + (A E + B) u``, ``y = C z + (C E + D) u``).
An output that needs ``u'`` itself, or a displacement output (the integral
of a state), has no row. python-control is an optional extra
(``pip install 'symdyn[control]'``); scipy is a dependency.

:func:`register` gives :class:`~symdyn.solution.solve.Solution` the two as
methods, ``sol.to_control()`` and ``sol.to_scipy()`` (``import symdyn``'s
API does it on first use).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field

import sympy

from ..errors import SymdynError
from ..solution.solve import Solution
from .response import sides

__all__ = ["Models", "to_control", "to_scipy", "numeric_model", "register"]


@dataclass(frozen=True)
class Models:
    """``transfer[output][input]``: a transfer-function object;
    ``state_space``: one state-space object (None without states);
    ``states``, ``inputs``, ``outputs``: the names of its x, u and y."""

    transfer: dict
    state_space: object
    states: tuple = ()
    inputs: tuple = ()
    outputs: tuple = field(default_factory=tuple)

    def tf(self, output, input=None):
        """The transfer function of ``output`` from ``input`` (default: the
        only or first input that reaches it)."""
        by_input = self.transfer[output]
        return by_input[input if input is not None else next(iter(by_input))]


def _floats(M):
    return [[float(M[i, j]) for j in range(M.cols)] for i in range(M.rows)]


def numeric_model(solution):
    """``(transfers, (A, B, C, D), states, inputs, outputs)`` in floats:
    ``transfers[output][input] = (num, den)`` (highest power first, as
    python-control and scipy take them)."""
    problem = solution.problem
    transfers = {}
    for name, res in solution.outputs.items():
        for tf in res.transfer:
            num, den, numeric = sides(problem, tf)
            if not numeric:
                raise SymdynError(f"{name}: the transfer function needs every parameter's "
                                  "value to be handed to python-control or scipy",
                                  file=problem.file)
            if all(c == 0 for c in num):
                continue
            while len(den) > 1 and den[-1] == 0:
                den = den[:-1]
            while len(num) > 1 and num[-1] == 0:
                num = num[:-1]
            transfers.setdefault(name, {})[tf.input] = (
                [float(c) for c in reversed(num)], [float(c) for c in reversed(den)])
    ss = solution.analysis.state_space
    subs = problem.substitutions
    if not ss.states:
        return transfers, None, (), tuple(ss.inputs), ()
    A, B, E = (ss.A.xreplace(subs), ss.B.xreplace(subs), ss.E.xreplace(subs))
    if A.free_symbols or B.free_symbols or E.free_symbols:
        raise SymdynError("the state equations need every parameter's value to be handed to "
                          "python-control or scipy", file=problem.file)
    rows, names = [], []
    for name, res in solution.outputs.items():
        out = res.analysis
        if name in ss.states:
            C = sympy.zeros(1, len(ss.states))
            C[0, list(ss.states).index(name)] = 1
            rows.append((C, sympy.zeros(1, len(ss.inputs))))
            names.append(name)
        elif not out.displacement and out.output_equation is not None:
            oe = out.output_equation
            if any(x != 0 for x in oe.F.xreplace(subs)):
                continue
            rows.append((oe.C.xreplace(subs), oe.D.xreplace(subs)))
            names.append(name)
    if not rows:                     # the states themselves
        rows = [(sympy.eye(len(ss.states))[i, :], sympy.zeros(1, len(ss.inputs)))
                for i in range(len(ss.states))]
        names = list(ss.states)
    C = sympy.Matrix.vstack(*[r[0] for r in rows])
    D = sympy.Matrix.vstack(*[r[1] for r in rows])
    if ss.inputs and any(x != 0 for x in E):
        B = A * E + B
        D = C * E + D
    if not ss.inputs:
        B = sympy.zeros(len(ss.states), 1)
        D = sympy.zeros(C.rows, 1)
    return transfers, tuple(_floats(M) for M in (A, B, C, D)), tuple(ss.states), \
        tuple(ss.inputs), tuple(names)


def _control():
    try:
        return importlib.import_module("control")
    except ImportError:
        raise SymdynError("python-control is not installed: pip install 'symdyn[control]'") \
            from None


def to_control(solution):
    """The :class:`Models` of a solved problem as python-control objects
    (``control.TransferFunction``, ``control.StateSpace``)."""
    ct = _control()
    transfers, abcd, states, inputs, outputs = numeric_model(solution)
    tfs = {y: {u: ct.tf(n, d) for u, (n, d) in by.items()} for y, by in transfers.items()}
    sys = None if abcd is None else ct.ss(*abcd)
    return Models(tfs, sys, states, inputs, outputs)


def to_scipy(solution):
    """The :class:`Models` of a solved problem as ``scipy.signal`` LTI objects
    (``TransferFunction``, ``StateSpace``)."""
    signal = importlib.import_module("scipy.signal")
    transfers, abcd, states, inputs, outputs = numeric_model(solution)
    tfs = {y: {u: signal.TransferFunction(n, d) for u, (n, d) in by.items()}
           for y, by in transfers.items()}
    sys = None if abcd is None else signal.StateSpace(*abcd)
    return Models(tfs, sys, states, inputs, outputs)


def register():
    """``Solution.to_control()`` and ``Solution.to_scipy()``: the functions as methods."""
    Solution.to_control = to_control
    Solution.to_scipy = to_scipy
