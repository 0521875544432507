"""Engines: a local Dask cluster gives the process pool's results, also when a worker dies.

The oracle of every comparison is the same points run one by one in this
process (``SerialEngine``): an engine may only change where a point runs,
never a bit of its result.
"""

from __future__ import annotations

import os
import signal
import sys
import time
from pathlib import Path

import cloudpickle
import numpy as np
import pytest

from pysim.dynamics.analysis import analyse_point
from pysim.runs.engine_choice import make_engine
from pysim.runs.engines import EngineError, ProcessEngine, SerialEngine, parse_cluster, use_engine
from pysim.runs.parallel import imap_points
from pysim.system import GearSystem, OrbitSettings

SHORT = GearSystem()
SHORT_RUN = OrbitSettings(n_transient=150, n_sample=40)
OMEGAS = np.round(np.linspace(0.7, 1.7, 24), 12)

# Dask workers import functions by name; this module is not on their path, so ship it by value.
cloudpickle.register_pickle_by_value(sys.modules[__name__])


def summary(point) -> tuple:
    """What must be identical: Poincaré points bit for bit, extremes, LLE, labels."""
    o = point.orbit
    return (o.poincare.tobytes(), o.x_min, o.x_max, o.lle, point.label, point.impact, point.motion.k01)


def omega_point(omega: float) -> tuple:
    return summary(analyse_point(SHORT.with_value("Omega", omega), SHORT_RUN))


def dying_point(omega: float, marker: str, victim: float) -> tuple:
    """``omega_point``, except that the process computing ``victim`` dies the first time."""
    if omega == victim and not os.path.exists(marker):
        Path(marker).write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    return omega_point(omega)


@pytest.fixture(scope="module")
def serial():
    with use_engine(SerialEngine()):
        return dict(imap_points(omega_point, [(w,) for w in OMEGAS], progress=False))


@pytest.fixture(scope="module")
def dask_engine():
    engine = make_engine(cluster="local:2")
    with use_engine(engine):
        yield engine


def test_process_pool_equals_serial(serial):
    assert dict(imap_points(omega_point, [(w,) for w in OMEGAS], jobs=2, progress=False)) == serial


def test_local_dask_cluster_equals_serial(serial, dask_engine):
    assert dask_engine.workers == 2
    assert dict(imap_points(omega_point, [(w,) for w in OMEGAS], progress=False)) == serial


def test_dask_worker_killed_mid_run_completes_identically(serial, dask_engine, tmp_path):
    marker = tmp_path / "killed"
    victim = float(OMEGAS[len(OMEGAS) // 2])
    got = dict(imap_points(dying_point, [(w, str(marker), victim) for w in OMEGAS], progress=False))
    assert marker.exists(), "no worker was killed: the test did not test anything"
    assert int(marker.read_text()) not in dask_engine.client.run(os.getpid).values()  # that process is gone
    assert got == serial


def test_process_pool_worker_killed_mid_run_completes_identically(serial, tmp_path):
    marker = tmp_path / "killed"
    victim = float(OMEGAS[3])
    engine = ProcessEngine(2)
    try:
        got = dict(engine.imap(dying_point, ((i, (w, str(marker), victim)) for i, w in enumerate(OMEGAS)),
                               total=len(OMEGAS)))
    finally:
        engine.close()
    assert marker.exists()
    assert got == serial


def test_back_pressure_reads_arguments_only_as_results_return():
    # the engine may not list an endless stream of points: it pulls a bounded window ahead
    pulled = []

    def endless():
        for i in range(10**9):
            pulled.append(i)
            yield i, (float(OMEGAS[i % len(OMEGAS)]),)

    engine = ProcessEngine(2)
    try:
        results = engine.imap(omega_point, endless(), total=None)
        for _ in range(5):
            next(results)
        results.close()
    finally:
        engine.close()
    assert len(pulled) < 200


@pytest.mark.parametrize("text", ["local", "local:0", "local:x", "remote:2", "local:-1"])
def test_malformed_cluster_refused(text):
    with pytest.raises(EngineError, match="--cluster"):
        parse_cluster(text)


def test_scheduler_and_cluster_exclude_each_other():
    with pytest.raises(EngineError, match="--scheduler and --cluster"):
        make_engine(scheduler="tcp://127.0.0.1:1", cluster="local:2")


def test_unreachable_scheduler_named():
    from pysim.runs.dask_engine import DaskEngine

    with pytest.raises(EngineError, match="--scheduler 'tcp://127.0.0.1:9': no Dask scheduler answered"):
        DaskEngine(scheduler="tcp://127.0.0.1:9", connect_timeout="1s")


def always_dying_point(omega: float) -> tuple:
    os.kill(os.getpid(), signal.SIGKILL)


def test_process_pool_gives_up_on_a_point_that_always_kills_its_worker():
    engine = ProcessEngine(2)
    try:
        with pytest.raises(RuntimeError, match=r"died 4 times on the points \[0\]"):
            list(engine.imap(always_dying_point, [(0, (0.7,))], total=1))
    finally:
        engine.close()


def meeting_point(index: int, folder: str) -> bool:
    """Points 0 and 1 each mark their start and wait (up to 20 s) for the other's mark: True when they
    met, that is, ran at the same time on two workers; every other point returns at once."""
    if index > 1:
        return True
    Path(folder, f"started{index}").touch()
    other = Path(folder, f"started{1 - index}")
    deadline = time.monotonic() + 20.0
    while not other.exists():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.01)
    return True


@pytest.mark.parametrize("engine_name", ["process", "dask"])
def test_chunk_of_one_puts_two_long_points_on_two_workers(engine_name, dask_engine, tmp_path) -> None:
    # 40 points: the default chunk (40 // 16 = 2 points) would queue points 0 and 1 in one task on one worker
    engine = ProcessEngine(2) if engine_name == "process" else dask_engine
    with use_engine(engine, close=engine_name == "process"):
        met = dict(imap_points(meeting_point, [(k, str(tmp_path)) for k in range(40)], chunk=1, progress=False))
    assert met[0] and met[1]
