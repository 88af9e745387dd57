"""The characteristic roots and the key figures of a response as the
sheet's records (plain data the templates lay out).

Reads a :class:`~symdyn.solution.roots` record and
:class:`~symdyn.solution.records.KeyFigures`; writes lists of dicts."""

from __future__ import annotations

__all__ = ["root_records", "figure_rows"]


def root_records(roots):
    """Root records: ``value`` (the real part of a pair), ``imag`` (None for a
    real root), ``multiplicity``."""
    out = []
    for r, m in roots.real + roots.generic:
        out.append({"value": r, "imag": None, "multiplicity": m, **_meaning(r, None)})
    for (a, b), m in roots.pairs:
        out.append({"value": a, "imag": b, "multiplicity": m, **_meaning(a, b)})
    return out


def _meaning(a, b):
    """What a numeric root means: the time constant -1/a of a decaying real
    root, omega_n and zeta of a complex pair; ``{}`` for symbols."""
    try:
        a = float(a)
        b = None if b is None else float(b)
    except TypeError:
        return {}
    if b is None:
        return {"tau": -1 / a} if a < 0 else {}
    wn = (a * a + b * b) ** 0.5
    return {"wn": wn, "zeta": -a / wn} if wn > 0 else {}


def figure_rows(fig):
    """The rows of the key-figure table, in order, as records ``{"key", ...}``;
    ``how`` is the short word on how a time was found, or None."""
    how = fig.how

    def word(key):
        text = how.get(key, "")
        return text.split(" (")[0] if text else None

    rows = []
    if fig.time_constants:
        rows.append({"key": "time_constants", "values": list(fig.time_constants)})
    if fig.wn is not None:
        rows.append({"key": "wn", "value": fig.wn})
    if fig.zeta is not None:
        rows.append({"key": "zeta", "value": fig.zeta})
    if fig.wd is not None:
        rows.append({"key": "wd", "value": fig.wd})
    for o in fig.oscillations if fig.wn is None else []:
        rows.append({"key": "mode", "wn": o.wn, "zeta": o.zeta})
    rows.append({"key": "initial", "value": fig.initial_value})
    if fig.final_value is not None:
        rows.append({"key": "final", "value": fig.final_value})
    if fig.peak_time is not None:
        rows.append({"key": "peak", "first": fig.overshoot is None, "value": fig.peak_value,
                     "t": fig.peak_time, "how": word("peak")})
    if fig.overshoot is not None:
        rows.append({"key": "overshoot", "value": fig.overshoot, "how": word("overshoot")})
    if fig.decrement is not None:
        rows.append({"key": "decrement", "value": fig.decrement})
    if fig.rise_time is not None:
        rows.append({"key": "rise_time", "value": fig.rise_time, "how": word("rise_time")})
    if fig.settling_time is not None:
        rows.append({"key": "settling_time", "value": fig.settling_time,
                     "how": word("settling_time"), "estimate": fig.settling_estimate})
    return rows
