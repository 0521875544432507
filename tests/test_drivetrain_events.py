"""FMI 3.0 event mode and early return (issue 19 item 4): the event master of pysim/drivetrain/events.py
and fmpy's own single-FMU co-simulation with ``early_return_allowed``.

Oracles: the FMI 2.0 Jacobi master (pysim/drivetrain/extrapolating.py on the FMI 2.0 FMUs) for the
master with event mode off; the monolithic scipy reference (pysim/drivetrain/reference.py) for the
event master's accuracy and contact changes; the stiffness switch times in closed form
(``n T``, ``(n + eps - 1) T``) and the contact crossings of the dimensionless scipy oracle
(pysim/dynamics/reference.py, DOP853 with terminal events, no FMU code) for the early returns.
"""

from __future__ import annotations

import math
from pathlib import Path

import fmpy
import numpy as np
import pytest

from pysim.drivetrain.cases import periodic, startup
from pysim.drivetrain.drivetrain import SIGNALS, drivetrain_system
from pysim.drivetrain.events import run_events
from pysim.drivetrain.extrapolating import run_extrapolating
from pysim.drivetrain.reference import simulate
from pysim.drivetrain.study import FMI3_BUILD, compare
from pysim.dynamics.reference import integrate_orbit
from pysim.params import GearParams

ROOT = Path(__file__).resolve().parents[1]
GEAR_PAIR_FMI3 = ROOT / "build" / "fmi3" / "SpurGearPair.fmu"


@pytest.fixture(scope="module", autouse=True)
def _fmus_exist():
    for name in ("SpurGearPair", "SpurGearTorsional", "DriveMotor", "ShaftLoad"):
        assert (FMI3_BUILD / f"{name}.fmu").is_file(), f"build/fmi3/{name}.fmu is missing: build it with `make fmu`"


def _switch_times(eps: float, period: float, stop: float) -> np.ndarray:
    """The stiffness switches n T and (n + eps - 1) T in (0, stop], from the period index."""
    n = np.arange(0, math.ceil(stop / period) + 1)
    times = np.concatenate([n * period, (n + eps - 1.0) * period])
    return np.sort(times[(times > 0) & (times <= stop * (1 + 1e-12))])


def test_event_master_with_event_mode_off_is_the_fmi2_jacobi_master_bit_for_bit():
    case = periodic()
    h, stop = case.params.gear.mesh_period / 8, 2 * case.params.gear.mesh_period
    fmi2 = run_extrapolating(drivetrain_system(case), SIGNALS, h, stop, hold=True)
    fmi3, log = run_events(drivetrain_system(case, build=FMI3_BUILD), SIGNALS, h, stop, events=False)
    np.testing.assert_array_equal(fmi3.time, fmi2.time)
    for key in fmi2.values:
        np.testing.assert_array_equal(fmi3[key], fmi2[key], err_msg=key)
    assert log.times == {}  # event mode off: no FMU was instantiated with it


def test_event_master_stops_at_every_stiffness_switch_and_approaches_the_reference():
    case = periodic()
    g = case.params.gear
    h, stop = g.mesh_period / 16, 4 * g.mesh_period
    result, log = run_events(drivetrain_system(case, build=FMI3_BUILD), SIGNALS, h, stop)
    switches = _switch_times(g.eps, g.mesh_period, stop)
    events = np.asarray(log.times["gear"])
    # every event the gear reported is a switch (the teeth stay in contact in this case) ...
    assert np.min(np.abs(events[:, None] - switches[None, :]), axis=1).max() <= 1e-12 * stop
    # ... and every switch inside a step ended that step early; one on a grid point ends its step anyway
    # (whether the FMU flags it there depends on the last bit of the step end)
    off_grid = switches[np.abs(switches / h - np.round(switches / h)) > 1e-9]
    assert off_grid.size == 4
    np.testing.assert_allclose(log.early_returns["gear"], off_grid, rtol=0, atol=1e-12 * stop)
    # every step end is a grid point or an event, samples taken there
    assert result.time.size == round(stop / h) + off_grid.size
    row = compare(case, result, "exact", 16)
    held = compare(case, run_events(drivetrain_system(case, build=FMI3_BUILD), SIGNALS, h, stop, events=False)[0],
                   "exact", 16)
    # measured (4 periods, Tm/16): w1 0.0430 rad/s, w2 0.0270 rad/s, Fmesh 50.2 N; held inputs w1 0.0438
    assert row.w1 < 0.047 and row.w2 < 0.030 and row.Fmesh < 55.0, row
    assert row.w1 < 1.05 * held.w1, (row, held)  # ending steps at the switches costs no accuracy


def test_event_master_sees_the_reference_contact_changes_of_the_startup():
    case = startup()
    g = case.params.gear
    stop = 8 * g.mesh_period  # 12.6 ms, past the last contact change at 6.03 ms
    result, log = run_events(drivetrain_system(case, build=FMI3_BUILD), SIGNALS, g.mesh_period / 32, stop)
    reference = simulate(case.params, case.initial_state, stop, [stop])
    switches = _switch_times(g.eps, g.mesh_period, stop)
    events = np.asarray(log.times["gear"])
    contact_events = events[np.min(np.abs(events[:, None] - switches[None, :]), axis=1) > 1e-12 * stop]
    assert contact_events.size == reference.n_contact == 6
    changes = np.count_nonzero(np.diff(result["gear.contact"]))
    assert changes == 6  # each change sampled at its own event, none lost between communication points


def test_fmpy_early_return_stops_at_the_oracle_event_times():
    """fmpy's FMI 3.0 co-simulation with early return on SpurGearPair: a step returns early at each stiffness
    switch and contact crossing inside it, at the times of the closed form and of the scipy oracle."""
    p = GearParams(Omega=1.3)
    periods = 6
    stop = periods * p.period
    r = fmpy.simulate_fmu(str(GEAR_PAIR_FMI3), start_values={"Omega": p.Omega}, stop_time=stop,
                          output_interval=p.period, output=["X"], use_event_mode=True, early_return_allowed=True)
    grid = np.arange(periods + 1) * p.period
    times = np.unique(r["time"])
    returns = times[np.min(np.abs(times[:, None] - grid[None, :]), axis=1) > 1e-9 * stop]
    oracle = integrate_orbit(p, 0.0, 0.0, periods)
    expected = np.sort(np.concatenate([_switch_times(p.eps, p.period, stop), oracle.contact_times]))
    expected = expected[np.min(np.abs(expected[:, None] - grid[None, :]), axis=1) > 1e-9 * stop]
    assert returns.size == expected.size > 10
    np.testing.assert_allclose(returns, expected, rtol=0, atol=1e-8)
