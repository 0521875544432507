"""Responses that grow without bound are a label, not a crash.

Far outside the backlash the dead zone is the identity up to a constant, so the
large-amplitude motion obeys the damped Hill equation X'' + 2 zeta X' + k(tau) X = ...
Where that equation is parametrically unstable (a monodromy eigenvalue outside the unit
circle: Omega about 0.92 to 1.01 at the seed's zeta = 0.02) a run that reaches large
amplitude grows without bound; the FMU refuses the step where |X| or |V| passes 1e6 and
pysim labels the point ``unbounded``.
"""

from __future__ import annotations

import numpy as np
import pytest

from pysim.dynamics.analysis import analyse_point
from pysim.dynamics.classify import MOTION_TYPES, UNBOUNDED
from pysim.dynamics.hill import spectral_radius as hill_monodromy_radius
from pysim.params import GearParams
from pysim.studies.chart import _record
from pysim.studies.impactmap import impact_map
from pysim.system import GearSystem, OrbitSettings, SolverSettings

LARGE_START = (50.0, 0.0)


#: Run lengths of every run here.
SHORT_RUN = OrbitSettings(n_transient=200, n_sample=64)


def system_at(omega: float, solver: str = "exact") -> GearSystem:
    return GearSystem(GearParams(Omega=omega), solver=SolverSettings(solver=solver))


@pytest.mark.parametrize("solver", ["exact", "cvode"])
def test_a_point_inside_the_resonance_tongue_is_labelled_unbounded(solver):
    system = system_at(0.97, solver)
    assert hill_monodromy_radius(system.params) > 1.1
    point = analyse_point(system, SHORT_RUN, *LARGE_START, probe=True)
    assert point.label == UNBOUNDED and point.impact == UNBOUNDED
    assert "left the allowed range" in point.motion.reason
    assert point.sensitive is False and point.probe_label == UNBOUNDED  # the probe escapes too
    record = point.record()
    assert record.x_min == -np.inf and record.x_max == np.inf and record.lle is None
    assert point.orbit.final_state == LARGE_START  # continuation goes on from where the run started


def test_the_same_start_outside_the_tongue_stays_bounded():
    system = system_at(0.8)
    assert hill_monodromy_radius(system.params) < 0.95
    point = analyse_point(system, SHORT_RUN, *LARGE_START)
    assert point.label != UNBOUNDED
    assert np.isfinite(point.orbit.x_max) and point.orbit.x_max < 50.0


def test_a_chart_cell_records_an_unbounded_point():
    point = analyse_point(system_at(0.97), SHORT_RUN, *LARGE_START)
    cell = _record(point, *point.orbit.final_state, system_at(0.97))
    assert MOTION_TYPES[cell.motion] == UNBOUNDED and np.isnan(cell.lle)
    assert cell.refined_period == 0 and np.isnan(cell.mu1_re)  # no shooting check of an unbounded run


def test_an_impact_map_types_an_unbounded_attractor_unbounded():
    """Issue 20: the map recomputed the type from the extremes (-inf, inf) and wrote III."""
    system = system_at(0.97)
    assert hill_monodromy_radius(system.params) > 1.1  # independent: expm monodromy of the Hill equation
    m = impact_map(system, SHORT_RUN, (49.0, 50.0), (0.0, 1.0), (2, 1), jobs=1)
    assert [(a.label, a.impact, a.count) for a in m.attractors] == [(UNBOUNDED, UNBOUNDED, 2)]
    assert m.percentages()[UNBOUNDED] == 100.0 and m.percentages()["III"] == 0.0
