"""The JSON result of DESIGN §3 (``symdyn solve --format json``)."""

from __future__ import annotations

import json

import sympy

from ...derivation.operators import coefficients, s_degree
from ...model.roles import given_values, variable_unit
from ...solution.response import NumericResponse
from ..figures.sketch import sketch_data
from ..sheet.energy import energy_json
from .frequency import frequency_fields

__all__ = ["to_json", "dumps", "coefficient_strings"]


def _str(e):
    """A response as a sympy string; None for none, and for one that exists
    only numerically (its integral has no closed form)."""
    return None if e is None or isinstance(e, NumericResponse) else sympy.sstr(e)


def coefficient_strings(system, p):
    """The coefficients of the powers of ``s`` in ``p`` as sympy strings,
    printed straight from the polynomial ring (terms in lex order, as
    ``str`` of a ring element prints them; fast for large ones)."""
    if system.generators is not None:      # generators that stand for sqrt(M), exp(a)...
        return [str(c) for c in coefficients(system, p)] if p else ["0"]
    deg = s_degree(p) if p else 0
    names = [str(g) for g in system.gens[1:]]
    parts = [dict() for _ in range(deg + 1)]
    for monom, coeff in p.iterterms():
        parts[monom[0]][monom[1:]] = coeff
    to = system.ring.domain.to_sympy
    return [_poly_string(d, names, to) for d in parts]


def _poly_string(terms, names, to):
    if not terms:
        return "0"
    integer = all(isinstance(c, int) or type(c).__name__ == "mpz" for c in terms.values())
    top = [max(col) for col in zip(*terms)]
    power = [[""] + [n] + [f"{n}**{e}" for e in range(2, d + 1)] for n, d in zip(names, top)]
    out = []
    for monom in sorted(terms, reverse=True):
        c = terms[monom]
        body = "*".join([p[e] for p, e in zip(power, monom) if e])
        if integer:
            neg = c < 0
            a = -c if neg else c
            text = str(a)
        else:
            c = to(c)
            neg = c.is_Number and c < 0
            a = -c if neg else c
            text = str(a) if (a.is_Rational or a.is_Symbol) else f"({a})"
        if not body:
            body = text
        elif a != 1:
            body = text + "*" + body
        out.append(" - " + body if neg else " + " + body)
    first = ("-" + out[0][3:]) if out[0].startswith(" - ") else out[0][3:]
    return first + "".join(out[1:])


def _number(x):
    return None if x is None else float(x)


def _key_figures(fig):
    """name -> value, or {value, how} for a figure with a stated origin."""
    if fig is None:
        return None
    out = {"classification": fig.classification, "order": fig.order,
           "time_constants": [float(x) for x in fig.time_constants],
           "oscillations": [{"wn": o.wn, "zeta": o.zeta, "wd": o.wd} for o in fig.oscillations]}
    for name in ("wn", "zeta", "wd", "initial_value", "final_value", "peak_time", "peak_value",
                 "overshoot", "decrement", "rise_time", "settling_time", "settling_estimate"):
        value = getattr(fig, name)
        how = fig.how.get(name) or fig.how.get(name.replace("_time", "").replace("_value", ""))
        out[name] = {"value": _number(value), "how": how} if how and value is not None else \
            _number(value)
    out["t_end"] = fig.t_end
    return out


def _figure_units(unit):
    """The SI unit of each key figure (the output's for its values)."""
    return {"time_constants": "s", "wn": "rad/s", "wd": "rad/s", "zeta": "", "decrement": "",
            "initial_value": unit, "final_value": unit, "peak_value": unit, "peak_time": "s",
            "overshoot": "%", "rise_time": "s", "settling_time": "s", "settling_estimate": "s",
            "t_end": "s"}


def _extended(res, coefficients_of, unit=""):
    """The per-output fields the sheet shows (DESIGN §6): key figures, the
    values at 0- and 0+, transfer functions, checks and the sketch drawn."""
    sketch = None
    if res.figures is not None and res.response is not None:
        data = sketch_data(res)
        sketch = {"t": data["t"], "y": data["y"], "t_end": data["t_end"]}
    return {
        "key_figures": _key_figures(res.figures),
        "key_figure_units": None if res.figures is None else _figure_units(unit),
        "initial_values": {"0-": [sympy.sstr(v) for v in res.initial_before],
                           "0+": [sympy.sstr(v) for v in res.initial]},
        "transfer_functions": [
            {"input": tf.input,
             "numerator": coefficients_of(tf.ode.rhs_poly[tf.input]),
             "denominator": coefficients_of(tf.ode.lhs_poly),
             "poles": None if tf.poles is None else [sympy.sstr(r) for r, m in tf.poles.all()
                                                     for _ in range(m)],
             "zeros": None if tf.zeros is None else [sympy.sstr(r) for r, m in tf.zeros.all()
                                                     for _ in range(m)]}
            for tf in res.transfer],
        "checks": [{"name": c.name, "passed": c.passed, "value": c.value, "bound": c.tolerance}
                   for c in res.checks],
        "sketch": sketch,
    }


def to_json(solution):
    """The DESIGN §3 result of a :class:`~symdyn.solution.solve.Solution` as a dict."""
    an = solution.analysis
    printed = {}        # a polynomial's strings, printed once (an ODE's left side is
                        # also its transfer functions' denominator)
    outs = []
    for name, res in solution.outputs.items():
        ode = res.analysis.ode

        def coefficients_of(p, system=ode.system):     # the ring of this output's ODE
            key = id(p)
            if key not in printed:
                printed[key] = (p, coefficient_strings(system, p))
            return printed[key][1]

        lhs = coefficients_of(ode.lhs_poly)
        rhs = {u: coefficients_of(p) for u, p in ode.rhs_poly.items()}
        outs.append({"variable": name, "unit": variable_unit(solution.problem, name),
                     "ode": {"lhs": lhs, "rhs": rhs},
                     "ode_form": "numeric" if an.numeric_elimination else "symbolic",
                     "response": _str(res.response),
                     "response_symbolic": _str(res.response_symbolic),
                     "impulsive": _str(res.impulsive or None),
                     "impulsive_symbolic": _str(res.impulsive_symbolic or None),
                     **_extended(res, coefficients_of, variable_unit(solution.problem, name)),
                     **frequency_fields(solution, name)})
    ss = an.state_space

    def mat(M):
        return [[sympy.sstr(M[i, j]) for j in range(M.cols)] for i in range(M.rows)]

    from ...version import __version__
    return {
        "symdyn_version": __version__,
        "title": solution.problem.title,
        "order": an.order,
        "numeric_elimination": an.numeric_elimination,
        "state_variables": list(an.state_variables),
        "outputs": outs,
        "state_space": {"states": list(ss.states), "inputs": list(ss.inputs),
                        "A": mat(ss.A), "B": mat(ss.B), "E": mat(ss.E)},
        "given": given_values(solution.problem),
        **({"equivalents": _equivalents(solution)} if solution.reduction else {}),
        **({"impedance": _impedance(solution)} if solution.impedance else {}),
        **({"energy": energy_json(solution.energy)}
           if getattr(solution, "energy", None) is not None else {}),
    }


def _equivalents(solution):
    """The groups the reduced route merged (docs/json.md), in order."""
    red = solution.reduction
    subs = solution.problem.substitutions
    out = []
    for g in red.groups:
        lhs, terms = g.formula
        number = g.value.xreplace(subs) if subs else g.value
        out.append({"how": g.how, "kind": g.kind, "elements": list(g.elements),
                    "name": g.name, "nodes": list(g.nodes),
                    "formula": f"{sympy.sstr(lhs)} = " + " + ".join(map(sympy.sstr, terms)),
                    "value": sympy.sstr(g.value),
                    "number": None if number.free_symbols else sympy.sstr(number)})
    return out


def _impedance(solution):
    """The node equations of --method impedance: ``Z(s) X(s) = R(s)``."""
    system = next(iter(solution.impedance.values())).system
    return {"form": "displacement" if system.mechanical else "across",
            "unknowns": list(system.unknowns),
            "Z": [[sympy.sstr(system.Z[i, j]) for j in range(system.Z.cols)]
                  for i in range(system.Z.rows)],
            "rhs": [sympy.sstr(system.rhs[i]) for i in range(system.rhs.rows)],
            "reflections": [{"element": r.element, "node": r.node, "onto": r.onto,
                             "factor": sympy.sstr(r.factor)} for r in system.reflections]}


def dumps(solution):
    """The JSON text (indented, key order as DESIGN §3)."""
    return json.dumps(to_json(solution), indent=2, ensure_ascii=False) + "\n"
