"""The sheet's frequency-response section, as plain data for _frequency.j2.

Takes the frequency stage's records (:func:`symdyn.frequency.outputs.frequency_of`)
and decides what the sheet says: the Bode form of G, the rows of the
factors', asymptotes' and pole-zero tables, which resonance sentence
applies, why there is no bandwidth, and the steps of the sinusoidal steady
state, and the numbers of its figures: the Bode figure's curves, asymptotes
and marks (a :class:`~symdyn.presentation.figures.bode.BodeCurves`, the
corners, the resonances and the bandwidth at their solved frequencies) and
the poles and zeros of the pole-zero map. Sympy objects and numbers, never
LaTeX.
"""

from __future__ import annotations

import math

import sympy

from ...frequency.outputs import frequency_of
from ..figures.bode import BodeCurves, BodeMark

__all__ = ["frequency_context", "bode_curves", "bode_marks", "steady_overlay"]


def _exact(x):
    """An exact value and, when it is not a plain rational, its decimal."""
    if x is None:
        return None
    value = None
    if x.is_number and not x.is_Rational:
        value = float(x)
    return {"exact": x, "value": value}


def _factor_row(f):
    return {"kind": f.kind, "role": f.role, "multiplicity": f.multiplicity, "expr": f.expr,
            "order": f.order, "corner": _exact(f.corner), "zeta": _exact(f.zeta),
            "slope": f.slope_change, "phase": f.phase_change, "lhp": f.lhp}


def _bode_form(fr):
    """``K s^n0 prod(zero factors) / prod(pole factors)`` as one expression."""
    top, bottom = [fr.gain], []
    for f in fr.factors:
        part = f.expr ** f.multiplicity
        (top if f.role == "zero" else bottom).append(part)
    return sympy.Mul(*top) / sympy.Mul(*bottom)


def _second(fr):
    """The second-order pole factors and what the formulas say of each."""
    out = []
    for f in fr.factors:
        if f.kind == "second" and f.role == "pole" and f.resonance is not None:
            r = f.resonance
            out.append({"wn": _exact(f.corner), "zeta": _exact(f.zeta),
                        "exists": r.exists, "why": r.why,
                        "w_r": _exact(r.w_r), "M_r": _exact(r.M_r),
                        "M_r_db": None if r.M_value is None else 20 * math.log10(r.M_value),
                        "multiplicity": f.multiplicity})
    return out


def _root_rows(roots):
    rows = []
    for r in roots:
        z = complex(r)
        row = {"value": sympy.N(r, 6) if not r.is_Rational else r, "re": z.real, "im": z.imag,
               "wn": abs(z), "zeta": (-z.real / abs(z)) if abs(z) > 0 else None,
               "tau": (-1 / z.real) if z.imag == 0 and z.real < 0 else None}
        rows.append(row)
    return rows


def _label(x):
    """A mark's number as the sheet's text prints it: four significant figures
    (``0.03162``, ``4.796``, ``12``)."""
    if x == int(x) and abs(x) < 1e6:
        return str(int(x))
    text = f"{x:.4g}"
    if "e" in text:
        mant, exp = text.split("e")
        return f"{mant} × 10^{int(exp)}" if mant != "1" else f"10^{int(exp)}"
    return text


def bode_marks(fr):
    """The marks of a numeric record's Bode figure: each corner (``ω_c`` of a
    first-order factor, ``ω_n`` of a second-order one; one mark per
    frequency), each peak of |G(jω)| (``ω_r``; ``ω_r1``, ``ω_r2``, ... when
    there are several) and the -3 dB bandwidth (``ω_B``), at their solved
    frequencies, those inside the samples' range."""
    w = fr.samples["w"]
    inside = (lambda x: w[0] <= x <= w[-1])
    marks, seen = [], set()
    for f in fr.corners:
        if f.w is None or not inside(f.w) or any(math.isclose(f.w, x) for x in seen):
            continue
        seen.add(f.w)
        marks.append(BodeMark(f.w, f"{'ω_n' if f.kind == 'second' else 'ω_c'} = {_label(f.w)}",
                              "corner"))
    for i, p in enumerate(fr.peaks):
        if inside(p.w):
            tag = "" if len(fr.peaks) == 1 else str(i + 1)
            marks.append(BodeMark(p.w, f"ω_r{tag} = {_label(p.w)}", "resonance"))
    if fr.bandwidth is not None and inside(fr.bandwidth):
        marks.append(BodeMark(fr.bandwidth, f"ω_B = {_label(fr.bandwidth)}", "bandwidth"))
    return tuple(marks)


def bode_curves(fr):
    """The :class:`BodeCurves` of a numeric record: its samples of the exact
    magnitude and phase, its straight-line break points and its marks."""
    sm = fr.samples
    return BodeCurves(w=tuple(sm["w"]), magnitude_db=tuple(sm["magnitude_db"]),
                      phase_deg=tuple(sm["phase_deg"]),
                      asymptote_magnitude=tuple(fr.asymptote_magnitude),
                      asymptote_phase=tuple(fr.asymptote_phase), marks=bode_marks(fr))


def steady_overlay(sol, name):
    """The sinusoidal steady state of an output (a sympy expression in t) to
    draw over its response sketch, or None."""
    found = frequency_of(sol)
    if found is None or name not in found or found[name].steady is None:
        return None
    return found[name].steady.steady


def _response(fr):
    d = {"input": fr.input, "G": fr.G, "G_jw": fr.G_jw, "magnitude": fr.magnitude,
         "phase": fr.phase, "numeric": fr.numeric, "gain": fr.gain, "origin": fr.origin,
         "bode_form": _bode_form(fr), "factors": [_factor_row(f) for f in fr.factors],
         "dc_gain": fr.dc_gain, "dc_infinite": fr.dc_gain is sympy.oo,
         "dc_db": fr.dc_gain_db, "hf_slope": fr.hf_slope, "second": _second(fr),
         "segments": [], "peaks": [], "bandwidth": fr.bandwidth,
         "bandwidth_note": fr.bandwidth_note, "poles": [], "zeros": [],
         "has_higher": any(f.kind == "higher" for f in fr.factors),
         "bode": None, "pole_zero": None}
    if fr.numeric:
        d["segments"] = [{"from": s.w_from, "to": s.w_to, "slope": s.slope, "db": s.db_from,
                          "phase_from": s.phase_from, "phase_to": s.phase_to}
                         for s in fr.segments]
        d["peaks"] = [{"w": p.w, "M": p.M, "db": 20 * math.log10(p.M)} for p in fr.peaks]
        d["poles"] = _root_rows(fr.poles)
        d["zeros"] = _root_rows(fr.zeros)
        d["bode"] = bode_curves(fr)
        d["pole_zero"] = {"poles": [complex(p) for p in fr.poles],
                          "zeros": [complex(z) for z in fr.zeros]}
    return d


def _steady(st, res):
    terms = [{"source": tm.source, "shape": tm.shape, "amplitude": tm.amplitude, "w0": tm.w0,
              "gain": _exact(tm.gain), "phase": _exact(tm.phase), "phase_deg": tm.phase_deg,
              "gain_value": tm.gain_value, "term": tm.term} for tm in st.terms]
    return {"terms": terms, "steady": st.steady, "transient": st.transient,
            "error": st.error, "stable": st.stable, "response": res.response}


def frequency_context(sol):
    """``[{"name", "main", "others", "steady"}]`` per output, or None when
    the problem has no frequency-response section."""
    found = frequency_of(sol)
    if found is None:
        return None
    out = []
    for name, of in found.items():
        if not of.responses:
            out.append({"name": name, "main": None, "others": [], "steady": None})
            continue
        out.append({"name": name, "main": _response(of.main),
                    "others": [_response(fr) for fr in of.responses[1:]],
                    "steady": None if of.steady is None else
                    _steady(of.steady, sol.output(name))})
    return out
