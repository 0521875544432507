"""pysim's batch path: the FMU's optional ``spurgear_run_periods`` against plain FMI stepping.

:meth:`pysim.fmu.session.FmuSession.run_steps` sends whole excitation periods
through the batch entry point when the FMU exports it and falls back to one
``fmi2DoStep`` and ``fmi2GetReal`` per period otherwise. The two must agree
bit for bit, counters and the FMU's time included.
"""

from __future__ import annotations

import numpy as np
import pytest

import pysim.fmu.session as session_module
from pysim.fmu.contract import FmuError
from pysim.fmu.session import BATCH_MIN_PERIODS, FmuSession, fmu_file, get_session
from pysim.params import GearParams
from pysim.system import SolverSettings

#: Chaotic at the seed's damping: a difference in any bit would grow into a visible one.
CHAOTIC = GearParams(zeta=0.02, Omega=0.8)


@pytest.fixture(scope="module")
def session() -> FmuSession:
    s = get_session()
    if not s.uses_batch:
        pytest.fail(f"{fmu_file()} does not export {session_module.BATCH_SYMBOL}: rebuild it with `make fmu`",
                    pytrace=False)
    return s


class _CountingDoStep:
    """Wraps the session's fmi2DoStep prototype and counts the Python-side calls."""

    def __init__(self, do_step) -> None:
        self.do_step, self.calls = do_step, 0

    def __call__(self, *args):
        self.calls += 1
        return self.do_step(*args)


def _run(session: FmuSession, monkeypatch, n: int, solver: str, batch: bool, params=CHAOTIC, start_time=0.0):
    """Rows, counters, FMU time and the number of plain fmi2DoStep calls of one run from rest."""
    with monkeypatch.context() as m:
        if not batch:
            m.setattr(session, "_batch", None)
        counter = _CountingDoStep(session._do_step)
        m.setattr(session, "_do_step", counter)
        session.start(params, 0.0, 0.0, SolverSettings(solver=solver), start_time=start_time)
        rows = session.run_steps(n, params.period).copy()
    return rows, session.counters(), session.read(["time"])[0], counter.calls


@pytest.mark.parametrize("solver, n", [("exact", 10_000), ("cvode", 200)])
def test_batch_path_equals_plain_fmi_stepping_bit_for_bit(session, monkeypatch, solver, n):
    batch = _run(session, monkeypatch, n, solver, batch=True)
    plain = _run(session, monkeypatch, n, solver, batch=False)
    assert batch[3] == 0 and plain[3] == n  # one foreign call against n doSteps
    np.testing.assert_array_equal(batch[0], plain[0])
    assert batch[1] == plain[1] and batch[2] == plain[2]
    assert batch[1][1] > 100  # contact changes: the run did cross the backlash boundaries
    assert abs(batch[2] - n * CHAOTIC.period) <= 1e-12 * n * CHAOTIC.period


def test_fallback_to_plain_fmi_on_an_fmu_without_the_batch_symbol(session, monkeypatch):
    n = 1000
    expected = _run(session, monkeypatch, n, "exact", batch=True)
    # the session's look-up as on a binary without the symbol (a second session in
    # the process would take over fmpy's logger proxy, so the same one is re-bound)
    monkeypatch.setattr(session.fmi, "batch_entry_point", lambda: None)
    session._bind_fast_path()
    try:
        assert not session.uses_batch
        got = _run(session, monkeypatch, n, "exact", batch=True)
    finally:
        monkeypatch.undo()
        session._bind_fast_path()
    assert session.uses_batch
    assert got[3] == n
    np.testing.assert_array_equal(got[0], expected[0])
    assert got[1:3] == expected[1:3]


def test_short_runs_and_other_step_sizes_take_the_plain_path(session, monkeypatch):
    counter = _CountingDoStep(session._do_step)
    monkeypatch.setattr(session, "_do_step", counter)
    session.start(CHAOTIC)
    session.run_steps(BATCH_MIN_PERIODS - 1, CHAOTIC.period)
    session.run_steps(20, CHAOTIC.period / 4)
    assert counter.calls == BATCH_MIN_PERIODS - 1 + 20
    session.run_steps(BATCH_MIN_PERIODS, CHAOTIC.period)
    assert counter.calls == BATCH_MIN_PERIODS - 1 + 20


def test_a_refused_period_raises_the_fmus_message_on_both_paths(session, monkeypatch):
    # |time| <= 1e12 T is allowed: from 1e12 T - 2.5 T the third period is refused
    params = GearParams(Omega=1.0)
    start = (1e12 - 2.5) * params.period
    outcomes = []
    for batch in (True, False):
        with monkeypatch.context() as m:
            if not batch:
                m.setattr(session, "_batch", None)
            session.start(params, start_time=start)
            out = np.full((10, 6), np.nan)
            with pytest.raises(FmuError, match="outside the allowed range") as err:
                session.run_steps(10, params.period, out)
            outcomes.append((out[:2].copy(), np.isnan(out[2:]).all(), session.read(["time"])[0]))
            assert "fmi2DoStep" in str(err.value)
    (rows_b, rest_b, time_b), (rows_p, rest_p, time_p) = outcomes
    np.testing.assert_array_equal(rows_b, rows_p)
    assert np.isfinite(rows_b).all() and rest_b and rest_p and time_b == time_p
