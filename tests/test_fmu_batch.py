"""The optional batch entry point spurgear_run_periods (fmu_build/SpurGearPair/batch.h)."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest

from conftest import SOLVER_CVODE, SOLVER_EXACT
from pysim.params import GearParams

N_PERIODS = 10_000


class SpurGearPeriod(ctypes.Structure):
    _fields_ = [("X", ctypes.c_double), ("V", ctypes.c_double), ("Xmin", ctypes.c_double),
                ("Xmax", ctypes.c_double), ("tanLog", ctypes.c_double), ("nContact", ctypes.c_int32),
                ("nGrazing", ctypes.c_int32)]


def _batch(slave, n, capacity=None):
    fn = slave.fmu.dll.spurgear_run_periods
    fn.argtypes = [ctypes.c_void_p, ctypes.c_int64, ctypes.POINTER(SpurGearPeriod), ctypes.c_size_t,
                   ctypes.POINTER(ctypes.c_int64)]
    fn.restype = ctypes.c_int
    out = (SpurGearPeriod * max(n, 1))()
    done = ctypes.c_int64(-1)
    status = fn(slave.fmu.component, n, out, n if capacity is None else capacity, ctypes.byref(done))
    return status, done.value, out


def _records(out, n):
    return np.array([[r.X, r.V, r.Xmin, r.Xmax, r.tanLog, r.nContact, r.nGrazing] for r in out[:n]])


@pytest.mark.parametrize("solver, n", [(SOLVER_EXACT, N_PERIODS), (SOLVER_CVODE, 50)])
def test_batch_equals_plain_do_step_bit_for_bit(slaves, solver, n):
    params = GearParams(Omega=0.8)  # chaotic: any difference would grow
    plain = slaves("CS").initialize(params, 0.0, 0.0, solver=solver)
    rows = []
    for _ in range(n):
        plain.step(plain.period)
        rows.append([*plain.get("X", "V", "Xmin", "Xmax", "tanLog"), *plain.get("nContact", "nGrazing")])
    batch = slaves("CS").initialize(params, 0.0, 0.0, solver=solver)
    status, done, out = _batch(batch, n)
    assert status == 0 and done == n
    np.testing.assert_array_equal(_records(out, n), np.array(rows))
    assert batch.get("time") == plain.get("time")


def test_batch_refuses_bad_arguments_and_reports_a_failed_step(slaves):
    s = slaves("CS").initialize(GearParams(), 0.0, 0.0)
    assert _batch(s, 10, capacity=5)[0] == 3
    assert _batch(s, -1, capacity=0)[0] == 3
    me = slaves("ME").initialize(GearParams(), 0.0, 0.0)
    status, done, _ = _batch(me, 3)
    assert status == 3 and done == 0  # doStep refuses a Model Exchange instance
