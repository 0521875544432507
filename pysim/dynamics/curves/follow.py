"""Following one curve: pseudo-arclength steps in ``(X, V, q1, q2)``, codimension-two points located
between steps, the Curve record.

Predictor ``u + ds t`` (``t`` the unit tangent, the null vector of the 3 x 4 Jacobian), corrector Newton on
the defining system plus ``t . (u - u_pred) = 0``; a step whose tangent turns by more than 30 degrees or that
jumps more than twice its length is refused and halved (the corrector may have jumped to another curve).
Budgets are counted in steps, never in seconds, so the same call gives the same curve on any machine.

Between two accepted points every codimension-two test function (:mod:`pysim.dynamics.curves.codim2`) that
changes sign is located by Brent's bracketing method (bisection-safe) on the chord, every trial point
corrected onto the curve in the hyperplane normal to the chord, until the bracket is shorter than
:data:`LOCATE_TOL` in the scaled unknowns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np
from scipy.optimize import brentq

from pysim.dynamics.curves.codim2 import CUSP, DEGENERATE_PD, LOCAL_GRAZING, test_values
from pysim.dynamics.continuation.problem import check_arclength_steps, next_arclength_step
from pysim.dynamics.curves.problem import CurveError, CurveProblem, CurveSpec, Solution, correct
from pysim.dynamics.periodic_orbit import PeriodicOrbit
from pysim.dynamics.shooting import resolve_jacobian
from pysim.params import ParameterError
from pysim.system import GearSystem

#: Location accuracy of codimension-two points, in the scaled unknowns.
LOCATE_TOL = 1e-10
#: A located sign change whose test value stays above this fraction of the bracket's end values is a jump
#: (e.g. of the normal-form differences across a grazing), not a zero, and is dropped.
POLE_RATIO = 1e-2
#: A curve whose orbit's multipliers exceed this is no longer resolved by the map.
MAX_MULTIPLIER = 1e9


class CurveStop(str, Enum):
    """Why one half of a curve stopped (the text is what the curve files show)."""

    LEFT_BOX = "left the parameter box"
    PARAMETER_EDGE = "reached the edge of a parameter's allowed values"
    CORRECTOR_FAILED = "corrector failed at the smallest step"
    LARGE_MULTIPLIERS = f"multipliers beyond {MAX_MULTIPLIER:.0e}"
    CLOSED_LOOP = "closed loop"
    STEP_LIMIT = "step limit"


@dataclass(frozen=True)
class CurveSettings:
    """Step control and the step budget of one curve (per direction).

    Attributes
    ----------
    ds, ds_min, ds_max : float
        Initial, smallest and largest step in the scaled unknowns.
    max_steps : int
        Steps per direction.
    """

    ds: float = 0.01
    ds_min: float = 1e-6
    ds_max: float = 0.04
    max_steps: int = 200

    def __post_init__(self) -> None:
        check_arclength_steps(self.ds_min, self.ds, self.ds_max, self.max_steps)


@dataclass(frozen=True)
class Codim2Point:
    """A located codimension-two point on a curve.

    Attributes
    ----------
    kind : str
        The test function that vanished (:mod:`pysim.dynamics.curves.codim2`).
    values : (float, float)
        The two parameters there.
    orbit : PeriodicOrbit
    index : int
        It lies between curve points ``index - 1`` and ``index``.
    bracket : float
        Length of the final bracket in the scaled unknowns.
    """

    kind: str
    values: tuple[float, float]
    orbit: PeriodicOrbit
    index: int
    bracket: float


@dataclass
class Curve:
    """A followed curve: its spec, its points (in arclength order), codimension-two points and stops."""

    spec: CurveSpec
    points: list[PeriodicOrbit] = field(default_factory=list)
    codim2: list[Codim2Point] = field(default_factory=list)
    stops: tuple[CurveStop, ...] = ()
    origin: str = ""

    def values(self) -> np.ndarray:
        """``(len(points), 2)``: the two parameters at each point."""
        return np.array([[p.value(self.spec.params[0]), p.value(self.spec.params[1])] for p in self.points])


@dataclass(frozen=True)
class CurveStart:
    """Where a curve starts: a point near it, e.g. a one-parameter continuation event.

    Attributes
    ----------
    x : (float, float)
        ``(X, V)`` of the orbit at ``tau = 0``.
    values : (float, float)
        The two parameters there (the second is held while the point is corrected onto the curve).
    origin : str
        What the point is, in words (recorded on the curve).
    """

    x: tuple[float, float]
    values: tuple[float, float]
    origin: str = ""

    @classmethod
    def from_orbit(cls, orbit: PeriodicOrbit, params: tuple[str, str], origin: str = "") -> "CurveStart":
        return cls((float(orbit.fixed_point[0]), float(orbit.fixed_point[1])),
                   (float(orbit.value(params[0])), float(orbit.value(params[1]))), origin)

    def vector(self, spec: CurveSpec) -> np.ndarray:
        """Unknowns ``(X, V, q1, q2)`` for a curve of ``spec``."""
        return np.array([*self.x, self.values[0] / spec.scales[0], self.values[1] / spec.scales[1]])


def start_vector(orbit: PeriodicOrbit, spec: CurveSpec) -> np.ndarray:
    """Unknowns ``(X, V, q1, q2)`` of an orbit (e.g. a curve point) for a curve of ``spec``."""
    return CurveStart.from_orbit(orbit, spec.params).vector(spec)


def solve_at(problem: CurveProblem, u_guess: np.ndarray, fixed: int) -> Solution:
    """The curve point with unknown ``fixed`` (2: q1, 3: q2) held at its value in ``u_guess``.

    Raises
    ------
    CurveError
        When Newton does not converge from ``u_guess``.
    """
    normal = np.zeros(4)
    normal[fixed] = 1.0
    found = correct(problem, u_guess, normal)
    if found is None:
        p1, p2 = problem.values(u_guess)
        raise CurveError(f"no {problem.spec.kind} point of a period-{problem.spec.period} orbit near "
                         f"(X, V) = ({u_guess[0]:.6g}, {u_guess[1]:.6g}), {problem.spec.params[0]} = {p1:.10g}, "
                         f"{problem.spec.params[1]} = {p2:.10g}")
    return found


def _locate(problem: CurveProblem, a: Solution, b: Solution, name: str, reference: np.ndarray | None,
            index: int) -> Codim2Point | None:
    direction = b.u - a.u
    length = float(np.linalg.norm(direction))
    normal = direction / length
    cache: dict[float, Solution] = {0.0: a, 1.0: b}

    def at(theta: float) -> Solution:
        if theta not in cache:
            found = correct(problem, a.u + theta * direction, normal)
            if found is None:
                raise CurveError(f"corrector failed inside a step at theta = {theta:.6g}")
            found.tangent = found.tangent if found.tangent @ a.tangent > 0 else -found.tangent
            cache[theta] = found
        return cache[theta]

    try:
        if name == LOCAL_GRAZING:
            # a local extreme of X touches +-1: the crossing count changes, located by bisection on it
            lo, hi = 0.0, 1.0
            while hi - lo > LOCATE_TOL / length:
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if at(mid).ev.contact_changes == a.ev.contact_changes else (lo, mid)
            found = at(hi)
            kind = f"{LOCAL_GRAZING}: crossings per orbit {a.ev.contact_changes} -> {b.ev.contact_changes}"
            return Codim2Point(kind, problem.values(found.u), problem.orbit(found), index, LOCATE_TOL)
        test = lambda th: test_values(problem, at(th), reference)[name]  # noqa: E731
        theta = brentq(test, 0.0, 1.0, xtol=LOCATE_TOL / length, rtol=4 * np.finfo(float).eps, maxiter=200)
        found = at(theta)
        if abs(test(theta)) > POLE_RATIO * max(abs(test(0.0)), abs(test(1.0))):
            return None  # a sign change through a jump or a pole, not through zero
    except CurveError:
        return None
    return Codim2Point(name, problem.values(found.u), problem.orbit(found), index, LOCATE_TOL)


def _at_parameter_edge(problem: CurveProblem, u: np.ndarray, t: np.ndarray) -> bool:
    """Whether a step of 1e-5 (scaled) along ``t`` leaves a parameter's allowed range (e.g. zeta < 0)."""
    try:
        problem.system_at(u[2:] + 1e-5 * np.sign(t[2:]))
    except ParameterError:
        return True
    return False


def _half(problem: CurveProblem, start: Solution, tangent: np.ndarray, box: np.ndarray, settings: CurveSettings
          ) -> tuple[list[Solution], list[tuple[int, str, Solution, Solution, np.ndarray | None]], CurveStop]:
    """Points of one direction and the sign changes of the test functions between them (unlocated)."""
    points = [start]
    changes = []
    current, t, ds = start, tangent, settings.ds
    tests_here = test_values(problem, start, None)
    for _ in range(settings.max_steps):
        nxt = correct(problem, current.u + ds * t, t)
        if nxt is not None:
            t_new = nxt.tangent if nxt.tangent @ t > 0 else -nxt.tangent
            if t_new @ t < math.cos(math.radians(30.0)) or np.linalg.norm(nxt.u - current.u) > 2.0 * ds:
                nxt = None
        if nxt is None:
            ds *= 0.5
            if ds < settings.ds_min:
                edge = _at_parameter_edge(problem, current.u, t)
                return points, changes, CurveStop.PARAMETER_EDGE if edge else CurveStop.CORRECTOR_FAILED
            continue
        nxt.tangent = t_new
        reference = t[2:] / max(float(np.linalg.norm(t[2:])), 1e-300)
        tests_next = test_values(problem, nxt, reference)
        tests_prev = dict(tests_here, **{CUSP: float(t[2:] @ reference)})
        smooth = current.ev.contact_changes == nxt.ev.contact_changes
        # on a grazing curve an extreme sits at +-1 all along, so the crossing count there flips with round-off:
        # no local-grazing points are sought on it (measured: 4 <-> 6 flips every 1e-7 on the P4 grazing curve)
        if not smooth and problem.spec.kind != "grazing":
            # the map is only C^1 there: the normal-form coefficient jumps, no zero is sought
            changes.append((len(points), LOCAL_GRAZING, current, nxt, None))
        for name, value in tests_next.items():
            if name in tests_prev and tests_prev[name] * value < 0 and (smooth or name != DEGENERATE_PD):
                changes.append((len(points), name, current, nxt, reference if name == CUSP else None))
        points.append(nxt)
        tests_here = tests_next
        if not (np.all(nxt.u[2:] >= box[:, 0]) and np.all(nxt.u[2:] <= box[:, 1])):
            return points, changes, CurveStop.LEFT_BOX
        if np.abs(nxt.ev.monodromy).max() > MAX_MULTIPLIER:
            return points, changes, CurveStop.LARGE_MULTIPLIERS
        if len(points) > 10 and np.linalg.norm(nxt.u - start.u) < 0.5 * ds:
            return points, changes, CurveStop.CLOSED_LOOP
        ds = next_arclength_step(ds, nxt.iterations, settings.ds_min, settings.ds_max)
        current, t = nxt, t_new
    return points, changes, CurveStop.STEP_LIMIT


def follow_curve(system: GearSystem, spec: CurveSpec, start: CurveStart | PeriodicOrbit,
                 box: tuple[tuple[float, float], ...], settings: CurveSettings = CurveSettings(), *,
                 jacobian: str = "auto", directions: tuple[int, ...] = (1, -1)) -> Curve:
    """Follow the curve of ``spec`` through (near) ``orbit`` within ``box``.

    Parameters
    ----------
    system : GearSystem
        Base system (its values of the two parameters are replaced along the curve).
    spec : CurveSpec
    start : CurveStart or PeriodicOrbit
        A point near the curve, e.g. a one-parameter continuation event of this kind; it is first corrected
        onto the curve with the second parameter held.
    box : ((lo1, hi1), (lo2, hi2))
        Parameter ranges in the parameters' own units; the curve stops just outside them.
    settings : CurveSettings
    jacobian : {"auto", "fmu", "fd"}
        Where the monodromy comes from.
    directions : tuple of +1/-1
        Directions along the tangent (+1 first increases the second parameter).

    Returns
    -------
    Curve
        Points in arclength order (the -1 half reversed in front of the +1 half).
    """
    problem = CurveProblem(system, spec, resolve_jacobian(system, jacobian))
    scaled_box = np.array([[lo / s, hi / s] for (lo, hi), s in zip((sorted(b) for b in box), spec.scales)])
    if isinstance(start, PeriodicOrbit):
        start = CurveStart.from_orbit(start, spec.params)
    origin = start.origin
    start = solve_at(problem, start.vector(spec), fixed=3)
    base = start.tangent if start.tangent[3] >= 0 else -start.tangent
    halves = {d: _half(problem, start, d * base, scaled_box, settings) for d in directions}
    back, back_changes, back_stop = halves.get(-1, ([start], [], None))
    fwd, fwd_changes, fwd_stop = halves.get(1, ([start], [], None))
    n_back = len(back)
    codim2 = []
    for changes, index_of in ((back_changes[::-1], lambda i: n_back - i), (fwd_changes, lambda i: n_back - 1 + i)):
        for i, name, a, b, reference in changes:
            found = _locate(problem, a, b, name, reference, index_of(i))
            inside = found is not None and all(lo <= v <= hi for v, (lo, hi) in zip(found.values, map(sorted, box)))
            if inside:
                codim2.append(found)
    ordered = back[::-1] + fwd[1:]
    stops = tuple(s for s in (back_stop, fwd_stop) if s is not None)
    return Curve(spec, [problem.orbit(s) for s in ordered], codim2, stops, origin)
