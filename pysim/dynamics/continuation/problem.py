"""The continuation problem and its corrector: settings, limits, the map
F(x, p) = P^n(x; p) - x with its Jacobian, and the pseudo-arclength Newton corrector (the method:
:mod:`pysim.dynamics.continuation`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pysim.dynamics.periodic_orbit import PeriodicOrbit
from pysim.dynamics.shooting import MAX_PERIOD, MapEvaluation, evaluate_map
from pysim.fmu.contract import FmuError
from pysim.params import ParameterError
from pysim.system import GearSystem


#: Location accuracy of every event, in the parameter and in the state.
LOCATE_TOL = 1e-9
#: Kinds of events on a branch.
EVENT_KINDS = ("period-doubling", "fold", "neimark-sacker", "grazing", "merge")
#: Relative step of the central difference in the parameter.
PARAM_FD_STEP = 1e-7
#: Branches whose largest multiplier exceeds this are no longer resolved by the map.
MAX_MULTIPLIER = 1e9
#: Branches whose Poincaré X exceeds this (20 half-backlashes) are stopped: towards a resonance of the
#: stiffness alone the amplitude grows without bound.
MAX_AMPLITUDE = 20.0


class ContinuationError(RuntimeError):
    """The corrector failed at the start of a branch."""


def check_arclength_steps(ds_min: float, ds: float, ds_max: float, max_steps: int) -> None:
    """Refuse pseudo-arclength step settings that cannot work (one sentence naming the values).

    Raises
    ------
    ValueError
        Unless ``0 < ds_min <= ds <= ds_max`` and ``max_steps`` is a whole number >= 1.
    """
    if not (0 < ds_min <= ds <= ds_max):
        raise ValueError(f"steps ds_min = {ds_min!r}, ds = {ds!r}, ds_max = {ds_max!r} are not "
                         "allowed: 0 < ds_min <= ds <= ds_max")
    if not (isinstance(max_steps, int) and max_steps >= 1):
        raise ValueError(f"max_steps = {max_steps!r} is not allowed: a whole number >= 1")


def next_arclength_step(ds: float, iterations: int, ds_min: float, ds_max: float) -> float:
    """The next pseudo-arclength step after a corrector that took ``iterations`` Newton iterations: 1.5 times
    longer after an easy one (at most 3), half after a hard one (6 or more), within ``[ds_min, ds_max]``."""
    if iterations <= 3:
        return min(ds_max, ds * 1.5)
    return max(ds_min, ds * 0.5) if iterations >= 6 else ds


@dataclass(frozen=True)
class ContinuationSettings:
    """Step control and limits of a continuation run.

    Attributes
    ----------
    ds, ds_min, ds_max : float
        Initial, smallest and largest arclength step in ``(X, V, p / range)``.
    max_steps : int
        Steps per half-branch.
    max_points : int
        Branch points per run (all branches together): a budget counted in points, so a run stops at the
        same place on any machine.
    newton_tol : float
        Corrector tolerance on ``|P^n(x) - x|``.
    max_period : int
        Branch switching stops at this period.
    max_branches : int
        Branch slots per run (the cascade is cut there); a branch stopped by a budget before it produced
        two points takes none (:attr:`pysim.dynamics.continuation.branch.Branch.takes_slot`).
    jacobian : {"auto", "fmu", "fd"}
    """

    ds: float = 0.005
    ds_min: float = 1e-6
    ds_max: float = 0.02
    max_steps: int = 800
    max_points: int = 100_000
    newton_tol: float = 1e-10
    max_period: int = 32
    max_branches: int = 24
    jacobian: str = "auto"

    def __post_init__(self) -> None:
        check_arclength_steps(self.ds_min, self.ds, self.ds_max, self.max_steps)
        if not (isinstance(self.max_points, int) and self.max_points >= 1):
            raise ValueError(f"max_points = {self.max_points!r} is not allowed: a whole number >= 1")
        if not (isinstance(self.max_period, int) and 1 <= self.max_period <= MAX_PERIOD):
            raise ValueError(f"max_period = {self.max_period!r} is not allowed: a whole number from 1 to {MAX_PERIOD}")


@dataclass
class Problem:
    system: GearSystem
    param: str
    period: int
    scale: float
    method: str

    def system_at(self, q: float) -> GearSystem:
        return self.system.with_value(self.param, q * self.scale)

    def map(self, q: float, x: np.ndarray, method: str | None, period: int | None = None) -> MapEvaluation:
        return evaluate_map(self.system_at(q), x, period or self.period, method)

    def evaluate(self, u: np.ndarray, with_derivatives: bool = True) -> tuple[np.ndarray, np.ndarray | None,
                                                                              MapEvaluation]:
        """``F(u)``, its 2 x 3 Jacobian and the map evaluation at ``u = (X, V, q)``."""
        ev = self.map(u[2], u[:2], self.method if with_derivatives else None)
        f = ev.end - u[:2]
        if not with_derivatives:
            return f, None, ev
        h = PARAM_FD_STEP * max(1.0, abs(u[2]))
        up = self.map(u[2] + h, u[:2], None).end
        down = self.map(u[2] - h, u[:2], None).end
        jac = np.column_stack((ev.monodromy - np.eye(2), (up - down) / (2 * h)))
        return f, jac, ev

    def point(self, u: np.ndarray, ev: MapEvaluation) -> PeriodicOrbit:
        """The branch point at ``u = (X, V, q)`` from its map evaluation (the parameter's value is
        ``q * scale``, as :meth:`system_at` sets it)."""
        return PeriodicOrbit(self.system_at(u[2]).params, self.period, ev.points[:-1].copy(), ev.monodromy,
                             ev.x_min, ev.x_max, ev.contact_changes, ev.grazings, (), self.method)


def null_vector(jac: np.ndarray) -> np.ndarray:
    t = np.cross(jac[0], jac[1])
    norm = np.linalg.norm(t)
    if not norm > 0:
        raise np.linalg.LinAlgError("the branch Jacobian is rank-deficient")
    return t / norm


@dataclass
class Corrected:
    u: np.ndarray
    tangent: np.ndarray
    ev: MapEvaluation
    iterations: int


def correct(problem: Problem, u_pred: np.ndarray, normal: np.ndarray, tol: float, max_iter: int = 10
             ) -> Corrected | None:
    """Newton on ``F(u) = 0``, ``normal . (u - u_pred) = 0``; None when it does not converge."""
    try:
        return _newton(problem, u_pred, normal, tol, max_iter)
    except (ParameterError, FmuError, np.linalg.LinAlgError):
        # the step left the parameter's allowed range, the FMU refused the run, or the branch Jacobian is
        # singular there: a failed correction, retried with a shorter step
        return None


def _newton(problem: Problem, u_pred: np.ndarray, normal: np.ndarray, tol: float, max_iter: int
            ) -> Corrected | None:
    u = u_pred.copy()
    last_step = math.inf
    for steps in range(max_iter + 1):
        f, jac, ev = problem.evaluate(u)
        residual = float(np.linalg.norm(f))
        if not np.isfinite(residual):
            return None
        if residual <= tol * (1 + np.linalg.norm(u[:2])) and last_step <= 1e-7 * (1 + np.linalg.norm(u)):
            return Corrected(u, null_vector(jac), ev, steps)
        if steps == max_iter:
            return None
        rhs = np.concatenate((f, [normal @ (u - u_pred)]))
        try:
            du = -np.linalg.solve(np.vstack((jac, normal)), rhs)
        except np.linalg.LinAlgError:
            return None
        u = u + du
        last_step = float(np.linalg.norm(du))
    return None


# ------------------------------------------------------------------ test functions


def minimal_period(points: np.ndarray, period: int) -> int:
    size = max(1.0, float(np.ptp(points[:, 0])))
    closed = np.vstack((points, points[:1]))
    for d in range(1, period):
        if period % d == 0 and np.linalg.norm(closed[d] - closed[0]) <= 1e-6 * size:
            return d
    return period
