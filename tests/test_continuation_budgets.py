"""Deterministic continuation: budgets counted in steps, points and branch slots; the wall-clock limit is
only a safety stop that marks the run incomplete.

Oracle: the same command's own output under other conditions (1 and 2 jobs, a busy CPU): the budgets do not
depend on time, so the bytes of branches.csv must not change; and hand-built branches for the slot rule.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from pysim.cli.continuation import INCOMPLETE_EXIT
from pysim.cli.main import main
from pysim.dynamics.continuation.branch import Branch, StopReason
from pysim.dynamics.continuation.cascade import CascadeOutcome, continue_orbits
from pysim.dynamics.continuation.problem import ContinuationSettings
from pysim.dynamics.shooting import orbit_from_run
from pysim.params import GearParams
from pysim.system import GearSystem, OrbitSettings

#: A small cascade: P2 at 0.76 and its P4 branch (a few seconds).
COMMAND = ["continue", "--param", "Omega", "--from", "0.76", "--to", "0.775", "--period", "2", "--max-period", "4",
           "--cloud-points", "3"]


def _run(out, *extra) -> int:
    return main([*COMMAND, "--out", str(out), *extra])


def test_branches_csv_is_byte_identical_with_1_or_2_jobs_and_under_load(tmp_path):
    assert _run(tmp_path / "one", "--jobs", "1") == 0
    hog = subprocess.Popen([sys.executable, "-c", "while True: pass"])  # a busy core beside the run
    try:
        assert _run(tmp_path / "two", "--jobs", "2") == 0
    finally:
        hog.kill()
        hog.wait()
    one, two = (tmp_path / d / "branches.csv" for d in ("one", "two"))
    assert one.read_bytes() == two.read_bytes()
    text = one.read_text()
    assert text.startswith("# software: pysim") and "# fmu_sha256: " in text and "period-doubling" in text
    meta = json.loads((tmp_path / "one" / "branches.json").read_text())["meta"]
    assert meta["incomplete"] is False and meta["provenance"]["git_commit"]


def test_the_safety_stop_marks_the_run_incomplete_and_exits_3(tmp_path, capsys):
    assert _run(tmp_path, "--time-limit", "1e-9") == INCOMPLETE_EXIT == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "incomplete" in err and "--time-limit" in err
    meta = json.loads((tmp_path / "branches.json").read_text())["meta"]
    assert meta["incomplete"] is True


def test_point_budget_stops_the_run_at_the_same_point_every_time():
    system = GearSystem(GearParams(Omega=0.76))
    start = orbit_from_run(system, OrbitSettings())
    settings = ContinuationSettings(max_period=4, max_points=12)
    runs = []
    for _ in range(2):
        outcome = CascadeOutcome()
        branches = continue_orbits(system, "Omega", [start], (0.76, 0.775), settings, outcome=outcome)
        runs.append([[p.points[0].tolist() for p in b.points] for b in branches])
        # every point after the first of each branch is a counted step (the first is the corrected start)
        assert sum(len(b.points) - 1 for b in branches) == 12 and not outcome.incomplete
        assert StopReason.POINT_BUDGET in [s for b in branches for s in b.stops]
    assert runs[0] == runs[1]


@pytest.mark.parametrize("points, stops, takes", [
    (1, (StopReason.TIME_LIMIT,), False),
    (1, (StopReason.POINT_BUDGET,), False),
    (1, (StopReason.STEP_LIMIT, StopReason.TIME_LIMIT), False),
    (2, (StopReason.TIME_LIMIT,), True),
    (1, (StopReason.MERGED,), True),
    (1, (StopReason.CORRECTOR_FAILED, StopReason.LEFT_RANGE), True),
])
def test_a_branch_stopped_by_a_budget_before_two_points_takes_no_slot(points, stops, takes):
    branch = Branch("Omega", 2, points=[object()] * points, stops=stops)
    assert branch.takes_slot is takes
