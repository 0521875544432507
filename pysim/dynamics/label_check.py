"""Brute-force labels checked by Newton shooting: the orbit a periodic-looking run lands on, refined.

A run labelled ``P<n>`` (or ``unresolved`` while its last Poincaré points nearly repeat) may still be in a
slowly decaying transient whose pattern repeats with another period than the attractor's: at
``Omega = 1.0, zeta = 0.02`` the zero-start run repeats every 8 periods to 1e-6 while it converges to a
stable P4 (multipliers -0.9688, -0.3777). Newton shooting on ``P^n(x) = x`` from the run's last Poincaré
point (:func:`pysim.dynamics.shooting.refine_orbit`) finds the orbit itself; its minimal period,
multipliers and stability decide the label when the run's last point lies on that orbit and the orbit
is stable (an attractor), and leave the brute-force label otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from pysim.dynamics.periodic_orbit import PeriodicOrbit
from pysim.dynamics.shooting import MAX_PERIOD, ShootingError, refine_orbit
from pysim.fmu.contract import FmuError
from pysim.system import GearSystem

#: An ``unresolved`` run "nearly repeats" with period ``n`` when its last point is this close to the point
#: ``n`` periods before it, relative to the size of its last ``2 MAX_PERIOD`` points.
NEAR_REPEAT_TOL = 1e-3
#: Relative room of :func:`near_repeat`'s vectorised choice of candidates (far above round-off, far below the
#: tolerance).
NEAR_REPEAT_MARGIN = 1e-9
#: The run's last point must lie this close to the refined orbit (relative to the orbit's size, at least
#: 1) for the orbit to be the run's attractor.
ON_ORBIT_TOL = 1e-3


@dataclass(frozen=True)
class ShootingCheck:
    """Newton shooting from a run's last Poincaré point.

    Attributes
    ----------
    tried_period : int
        The period Newton solved ``P^n(x) = x`` for (the label's, or the near-repeat's).
    orbit : PeriodicOrbit or None
        The refined orbit; None when Newton did not converge.
    distance : float
        From the run's last point to the nearest point of the orbit (``inf`` without an orbit).
    reason : str
        Why the check confirms, corrects or leaves the label.
    """

    tried_period: int
    orbit: PeriodicOrbit | None
    distance: float
    reason: str

    @cached_property
    def attractor(self) -> PeriodicOrbit | None:
        """The refined orbit when it is the run's attractor: stable and through the run's last point (cached:
        a chart cell's record reads it several times, and the check is frozen)."""
        if self.orbit is None or not self.orbit.stable:
            return None
        scale = max(1.0, float(np.ptp(self.orbit.points[:, 0])))
        return self.orbit if self.distance <= ON_ORBIT_TOL * scale else None

    @property
    def label(self) -> str | None:
        """``P<m>``, ``m`` the refined orbit's minimal period, when it is the attractor; else None."""
        orbit = self.attractor
        return None if orbit is None else f"P{orbit.minimal_period}"


def near_repeat(poincare: np.ndarray, max_period: int = MAX_PERIOD, rel_tol: float = NEAR_REPEAT_TOL) -> int | None:
    """The smallest ``n <= max_period`` with the last Poincaré point within ``rel_tol`` of the one ``n`` before it.

    Parameters
    ----------
    poincare : numpy.ndarray
        ``(N, 2)`` Poincaré points of a run, last one last.
    max_period : int
    rel_tol : float
        Relative to the largest coordinate range of the last ``2 max_period`` points (at least 1).

    Returns
    -------
    int or None
    """
    pts = np.asarray(poincare, dtype=float)
    tail = pts[-2 * max_period:]
    scale = max(1.0, float(np.ptp(tail, axis=0).max())) if len(tail) else 1.0
    limit, n_max = rel_tol * scale, min(max_period, len(pts) - 1)
    if n_max < 1:
        return None
    # every n's distance at once picks the candidates, with room for the last bits by which the two ways
    # of summing the squares may differ; each candidate in turn is then judged as one distance alone
    back = np.linalg.norm(pts[-1] - pts[-2::-1][:n_max], axis=1)
    for n in np.flatnonzero(back <= limit * (1.0 + NEAR_REPEAT_MARGIN)) + 1:
        if np.linalg.norm(pts[-1] - pts[-1 - n]) <= limit:
            return int(n)
    return None


def check_label(system: GearSystem, poincare: np.ndarray, period: int) -> ShootingCheck:
    """Refine the period-``period`` orbit through the run's last Poincaré point and say what it is.

    Parameters
    ----------
    system : GearSystem
        The system of the run.
    poincare : numpy.ndarray
        ``(N, 2)`` Poincaré points of the run (at ``tau = k T``).
    period : int
        The brute-force period (or the near-repeat's).

    Returns
    -------
    ShootingCheck
    """
    last = np.asarray(poincare, dtype=float)[-1]
    try:
        orbit = refine_orbit(system, last, period)
    except (ShootingError, FmuError) as exc:
        return ShootingCheck(period, None, float("inf"), f"Newton for period {period} failed: {exc}")
    distance = float(np.linalg.norm(orbit.points - last, axis=1).min())
    check = ShootingCheck(period, orbit, distance, "")
    mu = ", ".join(f"{m:.4g}" for m in orbit.multipliers)
    if check.attractor is None:
        why = (f"the refined period-{orbit.minimal_period} orbit is {orbit.stability} (multipliers {mu})"
               if not orbit.stable else f"the run's last point is {distance:.3g} from the refined orbit")
        return ShootingCheck(period, orbit, distance, f"not confirmed: {why}")
    return ShootingCheck(period, orbit, distance, f"stable period-{orbit.minimal_period} orbit (multipliers {mu}) "
                                                  f"{distance:.2g} from the run's last point")
