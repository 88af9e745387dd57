"""The JSON result's frequency response (DESIGN §6): per output
``frequency_response`` (its input, G(s), DC gain, high-frequency slope,
corners, resonance, bandwidth, asymptotes, samples of the exact curves and
the same for each other input) and, for a sinusoidal input, ``steady_state``."""

from __future__ import annotations

import math

import sympy

from ...frequency.outputs import frequency_of

__all__ = ["frequency_fields"]


def _str(e):
    return None if e is None else sympy.sstr(e)


def _num(x):
    return None if x is None else float(x)


def _finite(samples):
    """The samples with an infinite magnitude (a pole or zero on the jw axis) as null."""
    if samples is None:
        return None
    return {k: [v if math.isfinite(v) else None for v in vs] for k, vs in samples.items()}


def _corner(f):
    return {"w": f.w, "kind": f.role, "order": f.order, "zeta": f.zeta_value,
            "multiplicity": f.multiplicity, "slope_change": f.slope_change,
            "phase_change": f.phase_change, "w_exact": _str(f.corner),
            "zeta_exact": _str(f.zeta)}


def _response(fr):
    corners = [_corner(f) for f in fr.corners]
    res = fr.resonance
    return {
        "input": fr.input,
        "transfer_function": sympy.sstr(fr.G),
        "numeric": fr.numeric,
        "dc_gain": fr.dc_gain_value,
        "dc_gain_exact": _str(fr.dc_gain),
        "hf_slope": fr.hf_slope,
        "corners": corners,
        "resonance": None if res is None else {"w": res.w, "M": res.M},
        "resonances": [{"w": p.w, "M": p.M} for p in fr.peaks],
        "bandwidth": fr.bandwidth,
        "G_jw": sympy.sstr(fr.G_jw),
        "magnitude": sympy.sstr(fr.magnitude),
        "phase": sympy.sstr(fr.phase),
        "poles": [sympy.sstr(sympy.N(p, 15)) for p in fr.poles] if fr.numeric else None,
        "zeros": [sympy.sstr(sympy.N(z, 15)) for z in fr.zeros] if fr.numeric else None,
        "asymptotes": {"magnitude": [list(p) for p in fr.asymptote_magnitude],
                       "phase": [list(p) for p in fr.asymptote_phase]},
        "samples": _finite(fr.samples),
    }


def frequency_fields(solution, name):
    """The fields one output adds to the JSON result: ``frequency_response``
    (when the problem has it on) and ``steady_state`` (a sinusoidal input)."""
    found = frequency_of(solution)
    if found is None or name not in found or not found[name].responses:
        return {}
    of = found[name]
    main = _response(of.main)
    main["other_inputs"] = [_response(fr) for fr in of.responses[1:]]
    out = {"frequency_response": main}
    if of.steady is not None:
        out["steady_state"] = sympy.sstr(of.steady.steady)
        out["transient"] = sympy.sstr(of.steady.transient)
    return out
