"""The exact Co-Simulation solver on random parameter sets and starts against the DOP853 oracle.

150 seeded random sets (damping 0.002-0.1, Omega 0.3-2, the force, amplitude, stiffness and
contact ratio spread around the defaults, any phase, starts in |X| <= 3, |V| <= 2), 8 periods
each, from pysim.dynamics.reference.integrate_orbit at rtol = atol = 1e-12. Per period the
Poincare point (X, V) and the period's Xmin, Xmax are compared, relative to 1 + |oracle|. The
solver's crossing and turning-point searches (issue 21) must not lose accuracy
anywhere in this range, not only on the orbits the other tests follow.

Measured worst relative error: 2.1e-9 (set 82), before and after issue 21's solver changes; the
tolerance is about 10x that (tests/test_fmu_accuracy.py's convention).
"""

from __future__ import annotations

import numpy as np

from conftest import SOLVER_EXACT
from pysim.dynamics.reference import integrate_orbit
from pysim.params import GearParams

N_SETS = 150
N_PERIODS = 8
TOLERANCE = 2e-8


def random_sets(rng: np.random.Generator, n: int) -> list[tuple[GearParams, float, float]]:
    sets = []
    for _ in range(n):
        zeta, omega, fm, fah = rng.uniform(0.002, 0.1), rng.uniform(0.3, 2.0), rng.uniform(0.02, 0.3), \
            rng.uniform(0.02, 0.4)
        a, b, eps, phi = rng.uniform(0.0, 0.3), rng.uniform(0.1, 0.5), rng.uniform(1.2, 1.9), \
            rng.uniform(0.0, 2.0 * np.pi)
        x0, v0 = rng.uniform(-3.0, 3.0), rng.uniform(-2.0, 2.0)
        sets.append((GearParams(zeta=zeta, Omega=omega, Fm=fm, Fah=fah, a=a, b=b, eps=eps, phi=phi), x0, v0))
    return sets


def test_exact_solver_matches_the_oracle_on_random_sets(slaves):
    worst, worst_set = 0.0, None
    for i, (params, x0, v0) in enumerate(random_sets(np.random.default_rng(2112), N_SETS)):
        ref = integrate_orbit(params, x0, v0, N_PERIODS, rtol=1e-12, atol=1e-12)
        s = slaves("CS").initialize(params, x0, v0, solver=SOLVER_EXACT)
        rows = []
        for _ in range(N_PERIODS):
            s.step(s.period)
            rows.append(s.get("X", "V", "Xmin", "Xmax"))
        s.close()
        rows = np.array(rows)
        error = max(np.max(np.abs(rows[:, :2] - ref.poincare[1:]) / (1.0 + np.abs(ref.poincare[1:]))),
                    np.max(np.abs(rows[:, 2] - ref.period_x_min) / (1.0 + np.abs(ref.period_x_min))),
                    np.max(np.abs(rows[:, 3] - ref.period_x_max) / (1.0 + np.abs(ref.period_x_max))))
        if error > worst:
            worst, worst_set = error, i
    print(f"\nACCURACY exact vs oracle, {N_SETS} random sets x {N_PERIODS} periods: worst {worst:.2e} (set {worst_set})")
    assert worst < TOLERANCE, (worst, worst_set)
