"""The energy method's part of a sheet, as plain data.

Reads an :class:`~symdyn.derivation.methods.energy.EnergyRoute` (with each output's
:class:`~symdyn.derivation.methods.lagrange.EnergyODE`); returns the records
``_energy.j2`` lays out: the coordinates and why, the constraints eliminated,
each element's energy (in its own variable and in the coordinates), ``T``,
``V``, ``D`` and the Lagrangian, the generalized forces, each Lagrange
equation term by term, the equations of motion, the shortcut
``d/dt (T + V) = P_in`` and each output's ODE with its agreement. The
coordinates' derivatives print as dots (:class:`Dotted`).
"""

from __future__ import annotations

import sympy

from ...model.domains import KINDS
from ...model.elements import t
from ..text.printer import dot_latex, name_latex

__all__ = ["energy_context", "Dotted", "dotted"]

#: the coordinates of each domain, in words (the sheet says which it uses)
COORDINATE_WORDS = {
    "translational": "displacements",
    "rotational": "angles",
    "electrical": "flux linkages",
    "fluid": "pressure momenta",
}


class Dotted(sympy.Symbol):
    """A coordinate's k-th rate, printed with k dots (``x_1''`` is
    :math:`\\ddot{x}_1`)."""

    def _symdyn_latex(self, printer):
        base = self.name.rstrip("'")
        return dot_latex(base, len(self.name) - len(base))

    def _latex(self, printer):
        return self._symdyn_latex(printer)

    @classmethod
    def class_key(cls):          # ordered among the symbols by name, as a Symbol is
        return sympy.Symbol.class_key()


def dotted(expr):
    """``expr`` with each derivative of a function of t as a :class:`Dotted`."""
    if not isinstance(expr, sympy.Basic):
        return expr
    if isinstance(expr, sympy.Eq):
        return sympy.Eq(dotted(expr.lhs), dotted(expr.rhs), evaluate=False)
    reps = {}
    for d in expr.atoms(sympy.Derivative):
        k = sum(c for _, c in d.variable_count)
        if isinstance(d.expr, sympy.core.function.AppliedUndef) and k <= 3:
            reps[d] = Dotted(d.expr.func.__name__ + "'" * k)
    return expr.xreplace(reps) if reps else expr


def _linear(expr, qs, first=None):
    """``{"terms": [(coefficient, coordinate, k)] or None, "expr"}``: ``expr`` as
    a textbook writes a linear combination of the coordinates and their rates
    (each coordinate's highest rate first, the coefficients factored, the rest
    last as a pure term); ``terms`` None when it is not linear in them."""
    expr = sympy.expand(expr)
    terms = []
    rest = expr
    if first is not None:
        qs = [first] + [q for q in qs if q != first]
    for q in qs:
        for k in (3, 2, 1, 0):
            atom = sympy.Derivative(q, (t, k)) if k else q
            c = rest.coeff(atom)
            if c != 0 and not any(c.has(p) for p in qs):
                c = sympy.factor(c)
                if c.could_extract_minus_sign() and isinstance(-c, sympy.Add):
                    c = sympy.Mul(-1, -c, evaluate=False)
                terms.append((c, q.func.__name__, k))
                rest = sympy.expand(rest - sympy.expand(c * atom))
    if rest != 0 or not terms:
        terms.append((dotted(sympy.factor(rest)), "", 0))
    return {"terms": terms, "expr": dotted(expr)}


def _foldable(expr):
    """Whether ``expr`` prints unambiguously as ``a / n`` on one line: its
    denominator a number (``k x^2 / 2``, but ``(x_1 - x_2)^2 / 2 L`` would read
    as a product)."""
    return sympy.fraction(sympy.together(expr))[1].is_number


def _name(q):
    return q.func.__name__


def _word(kind):
    return KINDS[kind].word if kind in KINDS else kind.replace("_", " ")


def _ode_record(name, ode):
    return {"output": name, "lhs": list(ode.lhs), "rhs": {u: list(c) for u, c in ode.rhs.items()},
            "order": ode.order}


def _operator(route):
    if getattr(route, "matrix", None) is None:
        return None
    M, N, s = route.matrix
    Mm = M.applyfunc(sympy.factor)
    cols = [N[u].applyfunc(sympy.factor) for u in route.inputs]
    Nm = sympy.Matrix.hstack(*cols) if cols else None
    return {"M": Mm, "q": [_name(q) for q in route.q], "N": Nm, "u": list(route.inputs),
            "size": M.rows, "prescribed": bool(route.prescribed)}


def energy_context(route):
    """Everything the energy method's section shows (see the module's docstring)."""
    domains = []
    for c in route.coordinates:
        if c.domain not in domains:
            domains.append(c.domain)
    coords = [{"name": _name(c.symbol), "node": c.node, "domain": c.domain,
               "independent": c.independent, "by": c.by} for c in route.coordinates]
    el_kind = {e.name: e for e in route.problem.elements}
    cons = []
    for c in route.constraints:
        el = el_kind[c.element]
        cons.append({"element": c.element, "kind": c.kind, "word": _word(el.kind),
                     "lhs": dotted(c.equation.lhs), "rhs": dotted(c.equation.rhs),
                     "removes": _name(c.removes)})
    energies = [{"element": e.element, "word": _word(e.kind), "store": e.store,
                 "what": e.word, "own": e.own, "coordinates": dotted(e.coordinates),
                 "fold_own": _foldable(e.own), "fold": _foldable(e.coordinates),
                 "nonlinear": e.nonlinear} for e in route.energies]
    qs = route.q
    eqs = []
    for eq in route.equations:
        q = eq.q
        eqs.append({"q": _name(q), "momentum": _linear(eq.momentum, qs, q),
                    "rate": _linear(eq.rate, qs, q), "dL_dq": _linear(eq.dL_dq, qs, q),
                    "dD_dqdot": _linear(eq.dD_dqdot, qs, q), "force": _linear(eq.force, qs, q),
                    "lhs": _linear(eq.motion.lhs, qs, q), "rhs": dotted(eq.motion.rhs)})
    sc = route.shortcut
    shortcut = None
    if sc is not None:
        shortcut = {"q": _name(sc["q"]), "energy": dotted(sc["energy"]),
                    "rate": dotted(sc["rate"]), "power": dotted(sc["power"]),
                    "lhs": _linear(sc["motion"].lhs, qs), "rhs": dotted(sc["motion"].rhs)}
    outputs = []
    for name, o in route.outputs.items():
        indep = None
        if o.independent is not None and sympy.expand(o.independent - o.expression) != 0:
            indep = dotted(sympy.factor(o.independent))
        outputs.append({"name": name, "expression": dotted(o.expression), "independent": indep,
                        "ode": _ode_record(name, o), "factor": o.factor,
                        "identical": o.factor == 1})
    prescribed = [{"source": s_, "name": _name(w), "input": s_}
                  for s_, w in route.prescribed.items()]
    return {
        "domains": [{"name": d, "words": COORDINATE_WORDS[d],
                     "letter": _letter(route, d)} for d in domains],
        "electrical": "electrical" in domains,
        "coordinates": coords,
        "independent": [c["name"] for c in coords if c["independent"]],
        "constraints": cons,
        "prescribed": prescribed,
        "energies": energies,
        "T": dotted(route.T), "V": dotted(route.V), "D": dotted(route.D),
        "L": dotted(route.L),
        "forces": [{"q": _name(q), "Q": dotted(f)} for q, f in route.forces.items()],
        "sources": [s_.name for s_ in route.problem.sources if s_.name not in route.prescribed],
        "gyrators": list(route.gyrators),
        "equations": eqs,
        "shortcut": shortcut,
        "operator": _operator(route),
        "outputs": outputs,
        "mechanics": route.mechanics,
        "agreement": route.agreement,
        "at_values": route.compared_at_values,
        "nonlinear": route.nonlinear,
    }


def _letter(route, domain):
    for c in route.coordinates:
        if c.domain == domain:
            return name_latex(_name(c.symbol)).split("_")[0]
    return ""


def energy_json(route):
    """The ``energy`` object of the JSON result (sympy strings)."""
    def s(e):
        return sympy.sstr(e)
    return {
        "coordinates": [{"name": _name(c.symbol), "node": c.node, "domain": c.domain,
                         "independent": c.independent, "eliminated_by": c.by}
                        for c in route.coordinates],
        "constraints": [{"element": c.element, "kind": c.kind,
                         "equation": f"{s(c.equation.lhs)} = {s(c.equation.rhs)}"}
                        for c in route.constraints],
        "energies": [{"element": e.element, "function": e.store, "what": e.word,
                      "expression": s(e.own), "in_coordinates": s(e.coordinates)}
                     for e in route.energies],
        "T": s(route.T), "V": s(route.V), "D": s(route.D), "lagrangian": s(route.L),
        "generalized_forces": {_name(q): s(f) for q, f in route.forces.items()},
        "equations_of_motion": [f"{s(eq.motion.lhs)} = {s(eq.motion.rhs)}"
                                for eq in route.equations],
        "shortcut": None if route.shortcut is None else
        f"{s(route.shortcut['motion'].lhs)} = {s(route.shortcut['motion'].rhs)}",
        "agreement": ({name: {"ode": {"lhs": [s(c) for c in o.lhs],
                                      "rhs": {u: [s(c) for c in cs] for u, cs in o.rhs.items()}},
                              "factor": s(o.factor), "agrees": True}
                       for name, o in route.outputs.items()}
                      if not route.nonlinear else
                      {"state_equations": {"agrees": True, "how": route.agreement}}),
        "mechanics": route.mechanics,
    }


__all__ += ["energy_json", "COORDINATE_WORDS"]
