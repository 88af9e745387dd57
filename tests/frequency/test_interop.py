"""symdyn's model handed to python-control and scipy.signal: the Bode data
python-control computes from it agree with symdyn's own to 1e-9, and the
state-space objects give the same frequency response as the transfer
functions (two routes: the ODE's coefficients and the state equations)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import symdyn
from symdyn.frequency.response import output_responses

ROOT = Path(__file__).resolve().parents[2]
control = pytest.importorskip("control", reason="python-control (pip install 'symdyn[control]')")


@pytest.mark.parametrize("path,output", [("mechanical/quarter_car.toml", "v_m2"),
                                          ("frequency/base_excited.toml", "v_M"),
                                          ("frequency/base_excited.toml", "x_M")])
def test_python_control_bode_data_agree_to_1e9(path, output):
    sol = symdyn.solve(symdyn.load_problem(ROOT / "examples" / path), [output])
    (fr,) = output_responses(sol, output)
    models = symdyn.to_control(sol)
    w = np.array(fr.samples["w"])
    resp = control.frequency_response(models.tf(output), w)
    mag = np.abs(np.ravel(resp.complex))
    ours = 10 ** (np.array(fr.samples["magnitude_db"]) / 20)
    assert np.max(np.abs(mag - ours) / mag) < 1e-9
    phase = np.degrees(np.angle(np.ravel(resp.complex)))
    diff = (phase - np.array(fr.samples["phase_deg"]) + 180) % 360 - 180
    assert np.max(np.abs(diff)) < 1e-9
    if output in models.outputs:             # the state equations: a second route
        row = models.outputs.index(output)
        ss = control.frequency_response(models.state_space[row, 0], w)
        assert np.max(np.abs(np.abs(np.ravel(ss.complex)) - mag) / mag) < 1e-9


def test_scipy_objects():
    from scipy import signal
    sol = symdyn.solve(symdyn.load_problem(ROOT / "examples/frequency/forced_oscillator.toml"))
    models = symdyn.to_scipy(sol)
    tf = models.tf("x_M")
    assert isinstance(tf, signal.TransferFunction)
    assert np.allclose(tf.num, [1.0]) and np.allclose(tf.den, [1.0, 2.0, 25.0])
    # x_M is the integral of a state (no row): the states themselves are the outputs
    ss = models.state_space
    assert isinstance(ss, signal.StateSpace) and models.outputs == models.states
    row = models.states.index("v_M")
    for w in (1.0, 5.0):
        H = ss.C @ np.linalg.solve(1j * w * np.eye(len(ss.A)) - ss.A, ss.B) + ss.D
        assert H[row, 0] == pytest.approx(1j * w / (25 - w * w + 2j * w), rel=1e-12)


def test_symbolic_parameters_are_refused_clearly():
    sol = symdyn.solve(symdyn.load_problem(ROOT / "examples/mechanical/mass_spring_damper_tf.toml"))
    with pytest.raises(symdyn.SymdynError, match="every parameter's value"):
        symdyn.to_scipy(sol)


def test_a_solution_hands_itself_on_as_methods():
    from scipy import signal
    sol = symdyn.solve(symdyn.load_problem(ROOT / "examples/frequency/forced_oscillator.toml"))
    tf = sol.to_control().tf("x_M")            # 1/(s^2 + 2 s + 25), M = 1, b = 2, k = 25
    assert isinstance(tf, control.TransferFunction)
    assert complex(tf(5j)) == pytest.approx(1 / (25 - 25 + 10j), rel=1e-12)
    assert isinstance(sol.to_scipy().tf("x_M"), signal.TransferFunction)
