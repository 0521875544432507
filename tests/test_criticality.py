"""Criticality of period doublings, each case decided three independent ways.

Oracles: the normal-form coefficient kappa of P^2n from the FMU's monodromy and its differences
(Kuznetsov's formula) against the Lyapunov-Schmidt reduction of map values only (no monodromy), and both
against the geometry of the continued branches: on which side of the doubling the period-n orbit is
unstable and on which side the doubled branch lies (supercritical: the same side).
"""

from __future__ import annotations

import numpy as np
import pytest

from pysim.dynamics.continuation.cascade import continue_orbits, doubling_sides
from pysim.dynamics.continuation.criticality import branch_side, criticality_of
from pysim.dynamics.continuation.io import branch_rows
from pysim.dynamics.continuation.problem import ContinuationSettings
from pysim.dynamics.shooting import orbit_from_run
from pysim.params import GearParams
from pysim.system import GearSystem, OrbitSettings


def _cascade(omega: float, bounds: tuple[float, float], max_period: int):
    system = GearSystem(GearParams(Omega=omega))
    start = orbit_from_run(system, OrbitSettings())
    assert start.stable
    return continue_orbits(system, "Omega", [start], bounds, ContinuationSettings(max_period=max_period))


def _doubling(branches, period: int, near: float):
    for k, b in enumerate(branches):
        for j, e in enumerate(b.events):
            if b.period == period and e.kind == "period-doubling" and abs(e.value - near) < 1e-3:
                return k, j, e
    raise AssertionError(f"no period doubling of a period-{period} branch near {near}")


@pytest.fixture(scope="module")
def p2_cascade():
    """The seed's P2 -> P4 doubling at Omega = 0.766012 (zeta = 0.02), with the P4 branch followed."""
    return _cascade(0.76, (0.76, 0.775), 4)


@pytest.fixture(scope="module")
def p3_cascade():
    """The P3 -> P6 doubling at Omega = 1.401466: the P6 branch runs backwards to a fold at 1.3219."""
    return _cascade(1.38, (1.315, 1.405), 6)


def test_p2_to_p4_is_supercritical_all_three_ways(p2_cascade):
    k, j, event = _doubling(p2_cascade, 2, 0.766012)
    assert event.coefficient < 0 and event.criticality == "supercritical"
    # the two coefficients agree to 1e-3 (measured 5e-5: -11270.46 and -11269.90)
    assert abs(event.coefficient - event.coefficient_check) < 1e-3 * abs(event.coefficient)
    assert doubling_sides(p2_cascade)[(k, j)] == "supercritical"
    # the P4 branch is born stable on the side where P2 is unstable (Omega above the doubling)
    p4 = next(b for b in p2_cascade if b.period == 4)
    assert p4.points[1].value("Omega") > event.value and p4.points[1].stable


def test_p3_to_p6_is_subcritical_and_its_branch_runs_back_to_a_fold(p3_cascade):
    k, j, event = _doubling(p3_cascade, 3, 1.401466)
    assert event.coefficient > 0 and event.criticality == "subcritical"
    assert abs(event.coefficient - event.coefficient_check) < 1e-2 * abs(event.coefficient)
    assert doubling_sides(p3_cascade)[(k, j)] == "subcritical"
    p6 = next(b for b in p3_cascade if b.period == 6 and b.born_at is not None)
    # born unstable below the doubling (where P3 is still stable), it turns at a fold near 1.3219
    assert p6.points[1].value("Omega") < event.value and not p6.points[1].stable
    folds = [e.value for e in p6.events if e.kind == "fold"]
    assert any(abs(f - 1.3219) < 1e-4 for f in folds) and min(p6.values) == pytest.approx(min(folds), abs=1e-3)


def test_criticality_columns_of_branches_csv(p3_cascade):
    rows = [r for r in branch_rows(p3_cascade) if r["event"] == "period-doubling"]
    assert rows and all(r["criticality"] in ("supercritical", "subcritical", "degenerate") for r in rows)
    first = min(rows, key=lambda r: abs(r["value"] - 1.401466))
    assert (first["criticality"], first["criticality_branch"]) == ("subcritical", "subcritical")
    assert np.isfinite(first["nf_coefficient"]) and np.isfinite(first["nf_coefficient_check"])
    others = [r for r in branch_rows(p3_cascade) if r["event"] != "period-doubling"]
    assert all(r["criticality"] == "" and r["nf_coefficient"] == "" for r in others)


@pytest.mark.parametrize("kappa, expected", [(-1.0, "supercritical"), (2.0, "subcritical"), (0.0, "degenerate"),
                                             (float("nan"), "degenerate")])
def test_sign_rule(kappa, expected):
    assert criticality_of(kappa) == expected


def test_branch_side_rule():
    assert branch_side(+1, +1) == branch_side(-1, -1) == "supercritical"
    assert branch_side(+1, -1) == "subcritical" and branch_side(0, 1) == "degenerate"
