"""Issue 29: the engine's frequency response against answers derived by hand.

Each case is a problem file in tests/data/frequency/ and a transfer function written
here from the physics (tests/frequency/frequency_reference.py, each formula cited there). The
engine is called only through its documented interface, ``symdyn.solve`` and
``symdyn.to_json`` (docs/python.md), and only the JSON fields fixed for issue 29 are
read: per output ``frequency_response`` {dc_gain, hf_slope, corners, resonance,
resonances, bandwidth, asymptotes, samples} and ``steady_state``.

The first block checks the reference functions against each other (no engine).
"""

from __future__ import annotations

import functools
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import frequency_reference as ref  # noqa: E402
from conftest import parse, value_at  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "data" / "frequency"
REL = 1e-6          # solved quantities (corners, peaks, bandwidths, gains)
SAMPLE_REL = 1e-9   # every sample of the exact curves


# -- the cases: G by hand, and what follows from it ------------------------------

def _msd_case(b):
    m, k = 1.0, 100.0
    wn, zeta = ref.wn_zeta(m, b, k)
    res = ref.resonance_second_order(wn, zeta)
    return {
        "G": lambda w: ref.msd(w, m, b, k),
        "dc_gain": 1 / k, "hf_slope": -40.0,
        "corners": [{"w": wn, "kind": "pole", "order": 2, "zeta": zeta, "slope_change": -40}],
        "resonance": None if res is None else (res[0], res[1] / k),
        "bandwidth": ref.bandwidth_second_order(wn, zeta),
    }


def _quarter_car_case():
    p = dict(m1=50.0, m2=250.0, k1=1e4, k2=1e5, b=1e3)
    num, den = ref.quarter_car_polys(**p)
    pairs, reals = ref.second_order_factors(den)
    assert len(pairs) == 2 and not reals          # two lightly damped modes
    G = lambda w: ref.quarter_car(w, **p)         # noqa: E731
    found = ref.peaks(num, den, 0.1, 1000.0)
    return {
        "G": G, "dc_gain": 1.0, "hf_slope": -60.0,
        "corners": sorted([{"w": p["k1"] / p["b"], "kind": "zero", "order": 1, "zeta": None,
                            "slope_change": 20}]
                          + [{"w": wn, "kind": "pole", "order": 2, "zeta": z, "slope_change": -40}
                             for wn, z in pairs], key=lambda c: c["w"]),
        "resonances": found,
        "resonance": max(found, key=lambda r: r[1]),
        "bandwidth": ref.bandwidth_numeric(G, 1000.0),
    }


def _base_case():
    m, b, k = 1.0, 4.0, 100.0
    wn, zeta = ref.wn_zeta(m, b, k)
    G = lambda w: ref.transmissibility(w, m, b, k)   # noqa: E731
    wp = ref.transmissibility_peak(wn, zeta)
    (w_found, _), = ref.peaks([b, k], [m, b, k], 1.0, 100.0)
    assert math.isclose(w_found, wp, rel_tol=1e-10)
    return {
        "G": G, "dc_gain": 1.0, "hf_slope": -20.0,
        "corners": [{"w": k / b, "kind": "zero", "order": 1, "zeta": None, "slope_change": 20},
                    {"w": wn, "kind": "pole", "order": 2, "zeta": zeta, "slope_change": -40}],
        "resonance": (wp, abs(G(wp))),
        "bandwidth": ref.transmissibility_bandwidth(m, b, k),
    }


def _lead_case():
    R1, R2, C = 1.0, 9.0, 1 / 90
    wz, wp = ref.lead_corners(R1, R2, C)
    return {
        "G": lambda w: ref.lead_current(w, R1, R2, C),
        "dc_gain": 1 / (R1 + R2), "hf_slope": 0.0,
        "corners": [{"w": wz, "kind": "zero", "order": 1, "zeta": None, "slope_change": 20},
                    {"w": wp, "kind": "pole", "order": 1, "zeta": None, "slope_change": -20}],
        "resonance": None,          # |G| rises monotonically: no peak at a finite w
        "segment_slopes": [0.0, 20.0, 0.0],
    }


def _lag_network_case():
    R1, R2, C = 9.0, 1.0, 0.1
    G = lambda w: ref.lag_voltage(w, R1, R2, C)   # noqa: E731
    return {
        "G": G, "dc_gain": R1, "hf_slope": 0.0,
        "corners": [{"w": 1 / ((R1 + R2) * C), "kind": "pole", "order": 1, "zeta": None,
                     "slope_change": -20},
                    {"w": 1 / (R2 * C), "kind": "zero", "order": 1, "zeta": None, "slope_change": 20}],
        "resonance": None,
        "bandwidth": ref.lag_network_bandwidth(R1, R2, C),
        "segment_slopes": [0.0, -20.0, 0.0],
    }


def _quarter_car_displacement_case():
    """x_m2 against the road's velocity: (V_m2/V)/s, a pole at the origin (no DC gain)."""
    p = dict(m1=50.0, m2=250.0, k1=1e4, k2=1e5, b=1e3)
    num, den = ref.quarter_car_polys(**p)
    den = np.polymul(den, [1.0, 0.0])
    return {"G": ref.rational(num, den), "dc_gain": None, "hf_slope": -80.0,
            "resonances": ref.peaks(num, den, 0.1, 1000.0)}


def _lag_case():
    M, b = 2.0, 4.0
    return {
        "G": lambda w: ref.lag(w, 1 / b, M / b),
        "dc_gain": 1 / b, "hf_slope": -20.0,
        "corners": [{"w": b / M, "kind": "pole", "order": 1, "zeta": None, "slope_change": -20}],
        "resonance": None,
        "bandwidth": b / M,         # exactly 1/tau
        "segment_slopes": [0.0, -20.0],
    }


CASES = {
    ("first_order_lag", "v_M"): _lag_case,
    ("msd_zeta_0_1", "x_M"): lambda: _msd_case(2.0),
    ("msd_zeta_0_5", "x_M"): lambda: _msd_case(10.0),
    ("msd_zeta_0_8", "x_M"): lambda: _msd_case(16.0),
    ("lead_network", "i_R1"): _lead_case,
    ("lag_network", "v_R1"): _lag_network_case,
    ("quarter_car", "v_m2"): _quarter_car_case,
    ("quarter_car", "x_m2"): _quarter_car_displacement_case,
    ("base_excited", "v_m"): _base_case,
    ("sinusoidal_oscillator", "x_M"): lambda: _msd_case(4.0),     # zeta = 0.2
    ("sinusoidal_oscillator", "v_M"): lambda: {"G": lambda w: ref.msd_velocity(w, 1.0, 4.0, 100.0)},
}
IDS = [f"{name}:{var}" for name, var in CASES]


@functools.lru_cache(maxsize=None)
def _case(key):
    return CASES[key]()


# -- the engine, through its documented interface --------------------------------

@functools.lru_cache(maxsize=None)
def _solve(name: str):
    """The JSON result of tests/data/frequency/NAME.toml as a plain dict, or the
    error text when the engine refuses the file."""
    import symdyn
    try:
        sol = symdyn.solve(symdyn.load_problem(str(DATA / f"{name}.toml")))
    except symdyn.SymdynError as err:
        return str(err)
    return json.loads(json.dumps(symdyn.to_json(sol)))


def _frequency_response(name: str, variable: str):
    """(output, its frequency_response) of one case; the only place that skips."""
    result = _solve(name)
    # REMOVE-SKIP-AFTER-MERGE: the two skips below keep main green until issue 29 lands
    # (the engine refuses the key `[solve] frequency_response`, or writes no such field).
    if isinstance(result, str) and "frequency_response" in result:
        pytest.skip(f"engine has no frequency response yet: {result}")
    assert not isinstance(result, str), result
    out = next(o for o in result["outputs"] if o["variable"] == variable)
    if "frequency_response" not in out:
        pytest.skip("engine has no frequency response yet (no `frequency_response` in the JSON)")
    return out, out["frequency_response"]


def _close(got, want, rel=REL, floor=1e-12):
    return got is not None and abs(got - want) <= rel * max(abs(want), floor)


# -- the reference checked against itself ----------------------------------------

@pytest.mark.parametrize("zeta", [0.1, 0.3, 0.5, 0.7, 0.8, 1.0, 2.0])
def test_bandwidth_formula_agrees_with_bisection(zeta):
    wn = 10.0
    G = lambda w: ref.msd(w, 1.0, 2 * zeta * wn, wn**2)   # noqa: E731
    assert math.isclose(ref.bandwidth_second_order(wn, zeta), ref.bandwidth_numeric(G, 1e4),
                        rel_tol=1e-10)


@pytest.mark.parametrize("zeta", [0.05, 0.1, 0.5, 0.7, 0.72, 0.8])
def test_resonance_formula_agrees_with_the_peak_search(zeta):
    wn, k = 10.0, 100.0
    G = lambda w: ref.msd(w, 1.0, 2 * zeta * wn, k)   # noqa: E731
    found = ref.peaks([1.0], [1.0, 2 * zeta * wn, k], 0.01, 1000.0)
    assert all(abs(abs(complex(G(w))) - M) < 1e-15 for w, M in found)
    res = ref.resonance_second_order(wn, zeta)
    if res is None:
        assert found == []
    else:
        (w, M), = found
        assert math.isclose(w, res[0], rel_tol=1e-9) and math.isclose(M, res[1] / k, rel_tol=1e-12)


def test_lag_corner_is_minus_3_db_and_minus_45_degrees():
    K, tau = 0.25, 0.5
    g = complex(ref.lag(1 / tau, K, tau))
    assert math.isclose(abs(g), K / math.sqrt(2), rel_tol=1e-14)
    assert math.isclose(math.degrees(np.angle(g)), -45.0, rel_tol=1e-14)
    assert math.isclose(ref.bandwidth_numeric(lambda w: ref.lag(w, K, tau), 1e4), 1 / tau,
                        rel_tol=1e-10)
    hi = ref.magnitude_db(ref.lag(np.array([1e4, 1e5]), K, tau))
    assert math.isclose(hi[1] - hi[0], -20.0, rel_tol=1e-6)


def test_lag_network_by_its_formula():
    R1, R2, C = 9.0, 1.0, 0.1
    G = lambda w: ref.lag_voltage(w, R1, R2, C)   # noqa: E731
    assert math.isclose(ref.lag_network_bandwidth(R1, R2, C), ref.bandwidth_numeric(G, 1e4),
                        rel_tol=1e-10)
    # Z as the parallel combination computed at one frequency, not from the formula
    w = 3.0
    zc = 1 / (1j * w * C)
    assert abs(complex(G(w)) - R1 * (R2 + zc) / (R1 + R2 + zc)) < 1e-13
    assert abs(complex(G(1e9))) == pytest.approx(R1 * R2 / (R1 + R2), rel=1e-6)


def test_lead_corners_and_slopes():
    R1, R2, C = 1.0, 9.0, 1 / 90
    wz, wp = ref.lead_corners(R1, R2, C)
    assert (wz, wp) == pytest.approx((10.0, 100.0), rel=1e-14)
    G = lambda w: ref.lead_current(w, R1, R2, C)   # noqa: E731
    db = lambda w: float(ref.magnitude_db(G(w)))   # noqa: E731
    assert db(1e-4) - db(1e-5) == pytest.approx(0.0, abs=1e-6)
    assert db(1e7) - db(1e6) == pytest.approx(0.0, abs=1e-6)
    assert db(1e-3) == pytest.approx(-20.0, abs=1e-6) and db(1e7) == pytest.approx(0.0, abs=1e-6)
    assert ref.asymptote_db(1e4, 20 * math.log10(0.1), [(wz, 20), (wp, -20)]) == pytest.approx(0.0)


def test_quarter_car_cramer_agrees_with_a_matrix_solve():
    p = dict(m1=50.0, m2=250.0, k1=1e4, k2=1e5, b=1e3)
    for w in np.logspace(-1, 3, 37):
        assert abs(complex(ref.quarter_car(w, **p)) - ref.quarter_car_matrix(w, **p)) <= \
            1e-12 * abs(ref.quarter_car_matrix(w, **p))
    found = ref.peaks(*ref.quarter_car_polys(**p), 0.1, 1000.0)
    assert len(found) == 2
    (w1, _), (w2, _) = found
    # each peak sits near a mode: the body on k1 k2/(k1 + k2), the wheel on k1 + k2
    assert abs(w1 - math.sqrt(1e4 * 1e5 / 1.1e5 / 250)) < 0.5
    assert abs(w2 - math.sqrt(1.1e5 / 50)) < 8


@pytest.mark.parametrize("zeta", [0.05, 0.2, 0.5, 1.0, 3.0])
def test_transmissibility_is_one_at_root_two_wn(zeta):
    m, k = 2.0, 50.0
    wn = math.sqrt(k / m)
    b = 2 * zeta * math.sqrt(k * m)
    assert math.isclose(abs(complex(ref.transmissibility(math.sqrt(2) * wn, m, b, k))), 1.0,
                        rel_tol=1e-13)
    w = np.array([0.5, 1.3, 7.0]) * wn      # the closed form of |X/Y|
    closed = np.sqrt((k**2 + (b * w)**2) / ((k - m * w**2)**2 + (b * w)**2))
    assert np.allclose(np.abs(ref.transmissibility(w, m, b, k)), closed, rtol=1e-13)
    G = lambda x: ref.transmissibility(x, m, b, k)   # noqa: E731
    (wp, _), = ref.peaks([b, k], [m, b, k], 1e-3 * wn, 1e3 * wn)
    assert math.isclose(wp, ref.transmissibility_peak(wn, zeta), rel_tol=1e-10)
    assert math.isclose(ref.transmissibility_bandwidth(m, b, k), ref.bandwidth_numeric(G, 1e5),
                        rel_tol=1e-10)


def test_steady_state_formula_agrees_with_a_long_simulation():
    m, b, k, A, w0 = 1.0, 4.0, 100.0, 2.0, 5.0
    t = np.linspace(18.0, 20.0, 101)          # transients decay as exp(-2 t): e^-36 by then
    x, v = ref.simulate_msd_sin(m, b, k, A, w0, 20.0, t)
    assert np.allclose(x, ref.sinusoidal_steady_state(complex(ref.msd(w0, m, b, k)), A, w0, t),
                       rtol=0, atol=1e-9)
    assert np.allclose(v, ref.sinusoidal_steady_state(complex(ref.msd_velocity(w0, m, b, k)),
                                                      A, w0, t), rtol=0, atol=1e-8)


# -- the engine against the hand answers ------------------------------------------

@pytest.mark.parametrize("key", list(CASES), ids=IDS)
def test_samples_are_the_exact_curve(key):
    _, fr = _frequency_response(*key)
    G = _case(key)["G"]
    s = fr["samples"]
    w = np.asarray(s["w"], dtype=float)
    assert len(w) >= 10 and len(s["magnitude_db"]) == len(w) == len(s["phase_deg"])
    g = G(w)
    want_db = ref.magnitude_db(g)
    got_db = np.asarray(s["magnitude_db"], dtype=float)
    bad = np.abs(got_db - want_db) > SAMPLE_REL * np.maximum(1.0, np.abs(want_db))
    assert not bad.any(), f"magnitude differs at w = {w[bad][:5]}: {got_db[bad][:5]} vs {want_db[bad][:5]}"
    # the phase, modulo 360 degrees (whether it is unwrapped is the next test's)
    got_ph = np.asarray(s["phase_deg"], dtype=float)
    diff = (got_ph - np.degrees(np.angle(g)) + 180.0) % 360.0 - 180.0
    bad = np.abs(diff) > SAMPLE_REL * np.maximum(1.0, np.abs(got_ph))
    assert not bad.any(), f"phase differs at w = {w[bad][:5]}: {got_ph[bad][:5]}"


@pytest.mark.parametrize("key", list(CASES), ids=IDS)
def test_phase_is_unwrapped_from_its_low_frequency_value(key):
    """A Bode phase plot is continuous (a quarter car reaches -270 deg, not +90)."""
    _, fr = _frequency_response(*key)
    G = _case(key)["G"]
    s = fr["samples"]
    w = np.asarray(s["w"], dtype=float)
    want = np.degrees(np.unwrap(np.angle(G(w))))
    want -= 360.0 * round((want[0] - math.degrees(np.angle(G(w[0])))) / 360.0)
    got = np.asarray(s["phase_deg"], dtype=float)
    assert np.allclose(got, want, rtol=0, atol=1e-6), "phase is not the unwrapped angle of G"


GAIN_KEYS = [k for k in CASES if _case(k).get("dc_gain") is not None]


SLOPE_KEYS = [k for k in CASES if "dc_gain" in _case(k)]


@pytest.mark.parametrize("key", SLOPE_KEYS, ids=[f"{n}:{v}" for n, v in SLOPE_KEYS])
def test_dc_gain_and_high_frequency_slope(key):
    _, fr = _frequency_response(*key)
    case = _case(key)
    if case["dc_gain"] is None:     # a pole at the origin: no finite DC gain
        assert fr["dc_gain"] is None, fr["dc_gain"]
        assert fr["hf_slope"] == pytest.approx(case["hf_slope"], rel=REL, abs=1e-9)
        return
    assert _close(fr["dc_gain"], case["dc_gain"]), (fr["dc_gain"], case["dc_gain"])
    assert fr["hf_slope"] == pytest.approx(case["hf_slope"], rel=REL, abs=1e-9)


@pytest.mark.parametrize("key", GAIN_KEYS, ids=[f"{n}:{v}" for n, v in GAIN_KEYS])
def test_corners(key):
    _, fr = _frequency_response(*key)
    want = sorted(_case(key)["corners"], key=lambda c: (c["w"], c["kind"]))
    got = sorted(fr["corners"], key=lambda c: (c["w"], c["kind"]))
    assert len(got) == len(want), got
    for g, e in zip(got, want):
        assert _close(g["w"], e["w"]), (g, e)
        assert g["kind"] == e["kind"] and g["order"] == e["order"], (g, e)
        assert g.get("multiplicity", 1) == 1, g
        assert g["slope_change"] == pytest.approx(e["slope_change"], rel=REL), (g, e)
        if e["zeta"] is not None:
            assert _close(g["zeta"], e["zeta"]), (g, e)


RES_KEYS = [k for k in CASES if "resonance" in _case(k)]


@pytest.mark.parametrize("key", RES_KEYS, ids=[f"{n}:{v}" for n, v in RES_KEYS])
def test_resonance(key):
    _, fr = _frequency_response(*key)
    case = _case(key)
    want = case["resonance"]
    if want is None:
        assert fr["resonance"] is None, fr["resonance"]
        assert fr["resonances"] == [], fr["resonances"]
        return
    assert _close(fr["resonance"]["w"], want[0]) and _close(fr["resonance"]["M"], want[1]), \
        (fr["resonance"], want)
    every = case.get("resonances", [want])
    assert len(fr["resonances"]) == len(every), fr["resonances"]
    for g, (w, M) in zip(fr["resonances"], every):
        assert _close(g["w"], w) and _close(g["M"], M), (fr["resonances"], every)


def test_every_peak_of_the_quarter_car_displacement():
    """A pole at the origin: |G| grows without bound as w -> 0, and the peaks of
    |G(jw)| = |V_m2/V|/w are not those of the velocity: the body's peak moves down
    (to about 4.97 rad/s) and the wheel's is gone (the 1/w slope swamps it)."""
    _, fr = _frequency_response("quarter_car", "x_m2")
    every = _case(("quarter_car", "x_m2"))["resonances"]
    assert len(every) == 1
    assert len(fr["resonances"]) == len(every), fr["resonances"]
    for g, (w, M) in zip(fr["resonances"], every):
        assert _close(g["w"], w) and _close(g["M"], M), (fr["resonances"], every)


BW_KEYS = [k for k in CASES if "bandwidth" in _case(k)]


@pytest.mark.parametrize("key", BW_KEYS, ids=[f"{n}:{v}" for n, v in BW_KEYS])
def test_bandwidth(key):
    _, fr = _frequency_response(*key)
    assert _close(fr["bandwidth"], _case(key)["bandwidth"]), (fr["bandwidth"], _case(key)["bandwidth"])


def test_first_order_lag_corner_is_minus_45_degrees_and_minus_3_db():
    out, fr = _frequency_response("first_order_lag", "v_M")
    wc = fr["corners"][0]["w"]
    g = complex(_case(("first_order_lag", "v_M"))["G"](wc))
    assert math.degrees(np.angle(g)) == pytest.approx(-45.0, rel=REL)
    assert abs(g) == pytest.approx(fr["dc_gain"] / math.sqrt(2), rel=REL)
    assert fr["bandwidth"] == pytest.approx(wc, rel=1e-12)


@pytest.mark.parametrize("key", GAIN_KEYS, ids=[f"{n}:{v}" for n, v in GAIN_KEYS])
def test_magnitude_asymptote_is_the_straight_line_approximation(key):
    _, fr = _frequency_response(*key)
    case = _case(key)
    corners = [(c["w"], c["slope_change"]) for c in case["corners"]]
    pts = np.asarray(fr["asymptotes"]["magnitude"], dtype=float)
    assert pts.ndim == 2 and pts.shape[1] == 2 and len(pts) >= 2
    want = ref.asymptote_db(pts[:, 0], 20 * math.log10(case["dc_gain"]), corners)
    assert np.allclose(pts[:, 1], want, rtol=REL, atol=1e-6), (pts.tolist(), want.tolist())
    # it spans every corner
    assert pts[0, 0] < min(c for c, _ in corners) <= max(c for c, _ in corners) < pts[-1, 0]


@pytest.mark.parametrize("key", [k for k in CASES if "segment_slopes" in _case(k)],
                         ids=lambda k: f"{k[0]}:{k[1]}")
def test_slope_of_each_asymptote_segment(key):
    _, fr = _frequency_response(*key)
    pts = np.asarray(fr["asymptotes"]["magnitude"], dtype=float)
    slopes = np.diff(pts[:, 1]) / np.diff(np.log10(pts[:, 0]))
    merged = [float(slopes[0])]
    for sl in slopes[1:]:
        if abs(sl - merged[-1]) > 1e-6:
            merged.append(float(sl))
    assert merged == pytest.approx(_case(key)["segment_slopes"], abs=1e-6)


@pytest.mark.parametrize("key", GAIN_KEYS, ids=[f"{n}:{v}" for n, v in GAIN_KEYS])
def test_phase_asymptote_far_from_the_corners(key):
    """Only where every rule for the phase asymptote agrees: a decade or more below
    the lowest corner (the DC phase, 0 deg here) and above the highest (90 deg per
    zero minus 90 deg per pole order, minimum-phase), compared modulo 360."""
    _, fr = _frequency_response(*key)
    case = _case(key)
    lo = min(c["w"] for c in case["corners"]) / 10
    hi = max(c["w"] for c in case["corners"]) * 10
    hf = sum((90 if c["kind"] == "zero" else -90) * c["order"] for c in case["corners"])
    pts = np.asarray(fr["asymptotes"]["phase"], dtype=float)
    far = [(w, p, 0.0 if w <= lo else hf) for w, p in pts if w <= lo or w >= hi]
    assert far, "no phase asymptote point a decade away from the corners"
    for w, p, want in far:
        assert abs((p - want + 180) % 360 - 180) < 1e-6, (w, p, want)


@pytest.mark.parametrize("variable", ["x_M", "v_M"])
def test_sinusoidal_steady_state_against_a_long_simulation(variable):
    out, fr = _frequency_response("sinusoidal_oscillator", variable)
    m, b, k, A, w0 = 1.0, 4.0, 100.0, 2.0, 5.0
    t = np.linspace(18.0, 20.0, 41)
    x, v = ref.simulate_msd_sin(m, b, k, A, w0, 20.0, t)
    simulated = x if variable == "x_M" else v
    G0 = complex(_case(("sinusoidal_oscillator", variable))["G"](w0))
    hand = ref.sinusoidal_steady_state(G0, A, w0, t)
    values = {"M": m, "b": b, "k": k, "F": A, "w": w0}
    expr = parse(out["steady_state"])
    got = np.array([value_at(expr, tv, values).real for tv in t])
    assert np.allclose(got, hand, rtol=0, atol=REL * abs(G0) * A), (out["steady_state"], G0)
    assert np.allclose(got, simulated, rtol=0, atol=1e-7)
    # its amplitude and phase: a least-squares fit of a sin(w0 t) + c cos(w0 t)
    (a, c), *_ = np.linalg.lstsq(np.column_stack([np.sin(w0 * t), np.cos(w0 * t)]), got, rcond=None)
    assert math.hypot(a, c) == pytest.approx(abs(G0) * A, rel=REL)
    assert math.atan2(c, a) == pytest.approx(np.angle(G0), rel=REL)


def test_a_sinusoidal_input_turns_the_frequency_response_on():
    """The problem file does not ask for it: a sin input is enough (issue 29)."""
    out, fr = _frequency_response("sinusoidal_oscillator", "x_M")
    assert fr and "steady_state" in out
