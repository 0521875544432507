"""The defining systems of two-parameter curves on the stroboscopic map, and their corrector.

Unknowns ``u = (X, V, q1, q2)``, ``q_i = p_i / scale_i`` (each parameter scaled by the length of its range,
so one step length suits both). Three equations, so their zero set is a curve:

* ``P^n(x; p) - x = 0`` (two equations: a period-``n`` orbit), and
* one condition on that orbit, :func:`condition`:

  - fold: ``det(M - I) = 1 - tr M + det M = 0`` (a multiplier +1),
  - period doubling: ``det(M + I) = 1 + tr M + det M = 0`` (a multiplier -1),
  - grazing: ``e(x; p) - c = 0``, ``e`` the orbit's largest or smallest ``X`` and ``c = +-1``. The FMU
    returns the exact extremes of ``X`` over each step; at an interior extreme ``dX/dtau = V = 0``, so
    ``e = c`` is the pair "``X(t*) = c`` and ``dX/dt(t*) = 0``" with the time ``t*`` eliminated (the
    envelope theorem makes ``e`` as smooth in ``(x, p)`` as the orbit is).

``M = dP^n/dx`` is the FMU's monodromy (its ``dX_dX0..dV_dV0`` outputs multiplied over the ``n`` steps).
The Jacobian of the three equations: ``M - I`` for the state columns of the first two rows; central
differences (:data:`PARAM_FD_STEP`) for the parameter columns and for the whole third row (the monodromy,
or the extreme, at ``u +- h e_j``). The FMU has no output for derivatives in the parameters, and adding one
is outside this module (fmu_build/ belongs to others): these differences only steer Newton, the solution's
accuracy is that of the residual, which is evaluated exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pysim.dynamics.continuation.events import grazing_functions
from pysim.dynamics.periodic_orbit import PeriodicOrbit
from pysim.dynamics.shooting import MAX_PERIOD, MapEvaluation, evaluate_map
from pysim.fmu.contract import FmuError
from pysim.params import MODEL_PARAMETERS, ParameterError
from pysim.system import GearSystem

#: Kinds of curves (the event kinds of one-parameter continuation they continue).
CURVE_KINDS = ("period-doubling", "fold", "grazing")
#: Which extreme touches which contact level, for grazing curves (the names of ``grazing_functions``).
GRAZING_CONDITIONS = tuple(grazing_functions(0.0, 0.0))
#: Central-difference step in the scaled parameters and the state (relative to max(1, |u_j|)).
PARAM_FD_STEP = 1e-6
#: Corrector tolerance on the three residuals.
NEWTON_TOL = 1e-11


class CurveError(RuntimeError):
    """A curve could not be started (no solution of the defining system near the given point)."""


@dataclass(frozen=True)
class CurveSpec:
    """What a curve is: the condition, the orbit's period, the two parameters and their scales.

    Attributes
    ----------
    kind : str
        One of :data:`CURVE_KINDS`.
    period : int
        ``n``: the orbit is a fixed point of ``P^n``.
    params : (str, str)
        The two model parameters (``q1`` is the first).
    scales : (float, float)
        Lengths of the two ranges (the unknowns are the parameters divided by them).
    grazing : str or None
        For grazing curves, one of :data:`GRAZING_CONDITIONS` (e.g. ``"max X = +1"``).
    """

    kind: str
    period: int
    params: tuple[str, str]
    scales: tuple[float, float]
    grazing: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in CURVE_KINDS:
            raise ValueError(f"curve kind {self.kind!r} is not allowed; choose one of {', '.join(CURVE_KINDS)}")
        if not (isinstance(self.period, (int, np.integer)) and 1 <= self.period <= MAX_PERIOD):
            raise ValueError(f"period = {self.period!r} is not allowed: a whole number from 1 to {MAX_PERIOD}")
        if len(self.params) != 2 or self.params[0] == self.params[1] or \
                any(p not in MODEL_PARAMETERS for p in self.params):
            raise ValueError(f"params = {self.params!r} are not allowed: two different names of "
                             f"{', '.join(MODEL_PARAMETERS)}")
        if not all(s > 0 and math.isfinite(s) for s in self.scales):
            raise ValueError(f"scales = {self.scales!r} are not allowed: two positive finite numbers")
        if (self.kind == "grazing") != (self.grazing is not None):
            raise ValueError("a grazing curve needs its condition (one of "
                             f"{', '.join(GRAZING_CONDITIONS)}), and only a grazing curve has one")
        if self.grazing is not None and self.grazing not in GRAZING_CONDITIONS:
            raise ValueError(f"grazing = {self.grazing!r} is not allowed; choose one of {', '.join(GRAZING_CONDITIONS)}")


def monodromy_tests(monodromy: np.ndarray) -> tuple[float, float]:
    """``(det(M - I), det(M + I))`` of a 2 x 2 monodromy: the fold and period-doubling test functions."""
    tr, det = float(np.trace(monodromy)), float(np.linalg.det(monodromy))
    return 1.0 - tr + det, 1.0 + tr + det


def condition(spec: CurveSpec, ev: MapEvaluation) -> float:
    """The curve's third defining equation at one map evaluation (zero on the curve)."""
    if spec.kind == "grazing":
        return grazing_functions(ev.x_min, ev.x_max)[spec.grazing]
    fold, flip = monodromy_tests(ev.monodromy)
    return fold if spec.kind == "fold" else flip


@dataclass
class Solution:
    """A corrected point of the defining system: unknowns, unit tangent, the map there, Newton steps."""

    u: np.ndarray
    tangent: np.ndarray
    ev: MapEvaluation
    jacobian: np.ndarray
    iterations: int


@dataclass(frozen=True)
class CurveProblem:
    """The defining system of one curve at one base system (the other parameters)."""

    system: GearSystem
    spec: CurveSpec
    method: str  # "fmu" or "fd": where the monodromy comes from

    def system_at(self, q) -> GearSystem:
        (p1, p2), (s1, s2) = self.spec.params, self.spec.scales
        return self.system.with_value(p1, float(q[0]) * s1).with_value(p2, float(q[1]) * s2)

    def values(self, u: np.ndarray) -> tuple[float, float]:
        """The two parameters' values at ``u``."""
        return float(u[2]) * self.spec.scales[0], float(u[3]) * self.spec.scales[1]

    def map(self, u: np.ndarray, with_monodromy: bool = True) -> MapEvaluation:
        return evaluate_map(self.system_at(u[2:]), u[:2], self.spec.period, self.method if with_monodromy else None)

    def residual(self, u: np.ndarray) -> tuple[np.ndarray, MapEvaluation]:
        ev = self.map(u, self.spec.kind != "grazing")
        return np.array([*(ev.end - u[:2]), condition(self.spec, ev)]), ev

    def evaluate(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, MapEvaluation]:
        """Residual (3,), Jacobian (3, 4) and the map evaluation (with monodromy) at ``u``."""
        ev = self.map(u)
        g = np.array([*(ev.end - u[:2]), condition(self.spec, ev)])
        jac = np.empty((3, 4))
        jac[:2, :2] = ev.monodromy - np.eye(2)
        with_monodromy = self.spec.kind != "grazing"
        for j in range(4):
            h = PARAM_FD_STEP * max(1.0, abs(u[j]))
            step = np.zeros(4)
            step[j] = h
            plus, minus = self.map(u + step, with_monodromy), self.map(u - step, with_monodromy)
            if j >= 2:
                jac[:2, j] = (plus.end - minus.end) / (2 * h)
            jac[2, j] = (condition(self.spec, plus) - condition(self.spec, minus)) / (2 * h)
        return g, jac, ev

    def orbit(self, solution: Solution) -> PeriodicOrbit:
        """The curve point's orbit as the project's record (parameters, points, monodromy, extremes)."""
        ev = solution.ev
        return PeriodicOrbit(self.system_at(solution.u[2:]).params, self.spec.period, ev.points[:-1].copy(),
                             ev.monodromy, ev.x_min, ev.x_max, ev.contact_changes, ev.grazings, (), self.method)


def null_vector(jac: np.ndarray) -> np.ndarray:
    """Unit vector spanning the null space of a full-rank 3 x 4 Jacobian (the curve's tangent)."""
    _, singular, vt = np.linalg.svd(jac)
    if not singular[-1] > 0:
        raise np.linalg.LinAlgError("the curve's Jacobian is rank-deficient")
    return vt[-1]


def correct(problem: CurveProblem, u_pred: np.ndarray, normal: np.ndarray, *, tol: float = NEWTON_TOL,
            max_iter: int = 12) -> Solution | None:
    """Newton on the defining system plus ``normal . (u - u_pred) = 0``; None when it does not converge.

    A step that leaves a parameter's allowed range, a run the FMU refuses or a singular Jacobian is a
    failed correction (the caller retries with a shorter step).
    """
    u = np.array(u_pred, dtype=float)
    last_step = math.inf
    try:
        for iteration in range(max_iter + 1):
            g, jac, ev = problem.evaluate(u)
            residual = float(np.linalg.norm(g))
            if not math.isfinite(residual):
                return None
            if residual <= tol * (1.0 + float(np.linalg.norm(u[:2]))) and last_step <= 1e-8 * (1.0 + np.linalg.norm(u)):
                return Solution(u, null_vector(jac), ev, jac, iteration)
            if iteration == max_iter:
                return None
            du = -np.linalg.solve(np.vstack((jac, normal)), np.concatenate((g, [normal @ (u - u_pred)])))
            u = u + du
            last_step = float(np.linalg.norm(du))
    except (ParameterError, FmuError, np.linalg.LinAlgError):
        return None
    return None
