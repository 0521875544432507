"""The optional batch entry point spurgear_run_periods (fmu_build/SpurGearPair/batch.h)."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest

from conftest import SOLVER_CVODE, SOLVER_EXACT
from pysim.params import GearParams

N_PERIODS = 10_000
REALS = ("X", "V", "Xmin", "Xmax", "tanLog", "tContact")
INTEGERS = ("nContact", "nGrazing")


class SpurGearPeriod(ctypes.Structure):
    _fields_ = [*((name, ctypes.c_double) for name in REALS), *((name, ctypes.c_int32) for name in INTEGERS)]


def _batch(slave, n, capacity=None, out=True, n_done=True):
    fn = slave.fmu.dll.spurgear_run_periods
    fn.argtypes = [ctypes.c_void_p, ctypes.c_int64, ctypes.POINTER(SpurGearPeriod), ctypes.c_size_t,
                   ctypes.POINTER(ctypes.c_int64)]
    fn.restype = ctypes.c_int
    records = (SpurGearPeriod * max(n, 1))()
    done = ctypes.c_int64(-1)
    status = fn(slave.fmu.component, n, records if out else None, n if capacity is None else capacity,
                ctypes.byref(done) if n_done else None)
    return status, done.value, records


def _rows(records, n):
    return np.array([[getattr(r, name) for name in REALS + INTEGERS] for r in records[:n]])


def test_record_layout_is_56_bytes():
    assert ctypes.sizeof(SpurGearPeriod) == 56


@pytest.mark.parametrize("solver, n", [(SOLVER_EXACT, N_PERIODS), (SOLVER_CVODE, 50)])
def test_batch_equals_plain_do_step_bit_for_bit(slaves, solver, n):
    params = GearParams(Omega=0.8)  # chaotic: any difference would grow
    plain = slaves("CS").initialize(params, 0.0, 0.0, solver=solver)
    rows = []
    for _ in range(n):
        plain.step(plain.period)
        rows.append([*plain.get(*REALS), *plain.get(*INTEGERS)])
    batch = slaves("CS").initialize(params, 0.0, 0.0, solver=solver)
    status, done, records = _batch(batch, n)
    assert status == 0 and done == n
    np.testing.assert_array_equal(_rows(records, n), np.array(rows))
    assert abs(batch.get("time") - n * plain.period) <= 1e-12 * n * plain.period
    assert batch.get("nContact") > 10  # the run did cross the backlash boundaries


@pytest.mark.parametrize("call, message", [
    (dict(n=10, capacity=5), "n_periods = 10 exceeds the capacity of out, 5 records"),
    (dict(n=-1, capacity=0), "n_periods = -1 is outside the allowed range: >= 0"),
    (dict(n=3, out=False), "out is a null pointer"),
    (dict(n=3, n_done=False), "n_done is a null pointer"),
])
def test_batch_refuses_bad_arguments_with_a_message(slaves, call, message):
    s = slaves("CS").initialize(GearParams(), 0.0, 0.0)
    s.log.clear()
    status, done, _ = _batch(s, **call)
    assert status == 3 and done <= 0
    assert s.log.errors() == [f"spurgear_run_periods: {message}"]
    assert s.get("time") == 0.0
    assert _batch(s, 2)[:2] == (0, 2)  # the instance stays usable


def test_batch_refuses_model_exchange_and_the_wrong_state(slaves):
    me = slaves("ME").initialize(GearParams(), 0.0, 0.0)
    me.log.clear()
    status, done, _ = _batch(me, 3)
    assert (status, done) == (3, -1)
    assert me.log.errors() == ["spurgear_run_periods: is a Co-Simulation function; this instance is Model Exchange"]
    cs = slaves("CS")  # instantiated, not initialized
    assert _batch(cs, 3)[0] == 3
    assert cs.log.errors() == ["spurgear_run_periods: not allowed in state Instantiated"]


def test_batch_stops_at_a_refused_step_with_the_periods_done(slaves):
    params = GearParams(Omega=1.0)
    T = params.period
    s = slaves("CS").initialize(params, 0.0, 0.0, start_time=(1e12 - 2.5) * T)  # |time| <= 1e12 T allowed
    s.log.clear()
    status, done, records = _batch(s, 5)
    assert (status, done) == (3, 2)
    assert len(s.log.errors()) == 1 and s.log.errors()[0].startswith("fmi2DoStep: ")
    assert np.isfinite(_rows(records, 2)).all()
