"""DriveMotor and ShaftLoad FMUs (issue 9): closed-form steps against scipy, input ramps, refusals."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from scipy.integrate import solve_ivp

from test_drivetrain_fmus import ROOT, Slave

MOTOR = ROOT / "build" / "DriveMotor.fmu"
SHAFT = ROOT / "build" / "ShaftLoad.fmu"


@pytest.fixture(scope="module", autouse=True)
def built():
    for p in (MOTOR, SHAFT):
        if not p.is_file():
            pytest.fail(f"{p} does not exist: build it with `make fmu`", pytrace=False)


def _motor_rhs(U, R, L, kt, w):
    return lambda t, y: [(U - R * y[0] - kt * w(t)) / L]


def _shaft_rhs(c, d, J, TL, w):
    return lambda t, y: [w(t) - y[1], (c * y[0] - d * y[1] - TL) / J]


@pytest.mark.parametrize("slope", [0.0, 5e4])
def test_motor_step_matches_scipy(slope):
    """One step of 0.7 ms (0.7 electrical time constants) from i = 10 A, speed 140 + slope t."""
    h, w0, i0 = 7e-4, 140.0, 10.0
    s = Slave(MOTOR, "motor").start(i_start=i0, w=w0)
    if slope:
        s.fmu.setRealInputDerivatives([s.vr["w"]], [1], [slope])
    s.step(h)
    ref = solve_ivp(_motor_rhs(81.0, 0.1, 1e-4, 0.5, lambda t: w0 + slope * t), (0, h), [i0],
                    method="DOP853", rtol=1e-13, atol=1e-12)
    assert s.get("i") == pytest.approx(ref.y[0, -1], rel=1e-11)
    assert s.get("tau") == pytest.approx(0.5 * ref.y[0, -1], rel=1e-11)


@pytest.mark.parametrize("slope,d", [(0.0, 0.5), (3e3, 0.5), (3e3, 80.0)])
def test_shaft_steps_match_scipy(slope, d):
    """Ten steps of 0.2 ms from a twisted, moving state; d = 80 makes the shaft mode overdamped."""
    h, w0, y0 = 2e-4, 110.0, [3e-3, 105.0]
    s = Slave(SHAFT, "shaft").start(twist_start=y0[0], wL_start=y0[1], w=w0, d=d)
    t = 0.0
    for _ in range(10):
        s.set(w=w0 + slope * t)  # the engine's sample of the ramp at the step's start
        if slope:
            s.fmu.setRealInputDerivatives([s.vr["w"]], [1], [slope])
        s.step(h)
        t += h
    w = (lambda t: w0 + slope * t) if slope else (lambda t: w0)
    ref = solve_ivp(_shaft_rhs(1e4, d, 0.1, 40.0, w), (0, t), y0, method="DOP853", rtol=1e-13, atol=1e-14)
    assert s.get("twist") == pytest.approx(ref.y[0, -1], rel=1e-10)
    assert s.get("wL") == pytest.approx(ref.y[1, -1], rel=1e-11)
    assert s.get("tau") == pytest.approx(-1e4 * ref.y[0, -1], rel=1e-10)


@pytest.mark.parametrize("fmu,name,value,message", [
    (MOTOR, "R", 0.0, "R = 0 is outside the allowed range: 1e-15 <= R <= 1e15"),
    (MOTOR, "w", float("nan"), "w = nan is outside the allowed range: a finite number"),
    (SHAFT, "J", -0.5, "J = -0.5 is outside the allowed range: 1e-15 <= J <= 1e15"),
    (SHAFT, "d", -1.0, "d = -1 is outside the allowed range: d >= 0"),
    (SHAFT, "w", float("-inf"), "w = -inf is outside the allowed range: a finite number"),
])
def test_bad_values_are_refused(fmu, name, value, message):
    s = Slave(fmu, "bad")
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        s.set(**{name: value})
    assert message in s.log.text()


def test_input_set_after_initialization_keeps_the_state():
    """Setting the input between steps changes the input only (no re-initialization)."""
    s = Slave(SHAFT, "keep").start(twist_start=1e-3, wL_start=50.0, w=50.0)
    s.step(1e-4)
    twist = s.get("twist")
    s.set(w=60.0)
    assert s.get("twist") == twist and s.get("time") == pytest.approx(1e-4, rel=1e-12)
    with pytest.raises(FMICallException):
        s.set(c=5.0)  # a parameter after initialization
    assert "can only be set before initialization ends" in s.log.text()


def test_model_exchange_matches_scipy():
    """Model Exchange of ShaftLoad under fmpy's CVode, constant input, against DOP853."""
    from fmpy import simulate_fmu

    res = simulate_fmu(str(SHAFT), fmi_type="ModelExchange", start_values={"w": 110.0, "twist_start": 3e-3,
                       "wL_start": 105.0}, stop_time=0.02, output_interval=1e-3, relative_tolerance=1e-10,
                       output=["twist", "wL"])
    ref = solve_ivp(_shaft_rhs(1e4, 0.5, 0.1, 40.0, lambda t: 110.0), (0, 0.02), [3e-3, 105.0],
                    method="DOP853", rtol=1e-13, atol=1e-14)
    assert res["wL"][-1] == pytest.approx(ref.y[1, -1], rel=1e-7)
    assert res["twist"][-1] == pytest.approx(ref.y[0, -1], rel=1e-6)
