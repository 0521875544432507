"""One branch: the Branch record, why a half-branch stops (StopReason), and the step loop that follows
a branch in both directions from a refined orbit.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from enum import Enum

import numpy as np

from pysim.dynamics.continuation.events import Event, events_between, merge_at
from pysim.dynamics.continuation.problem import (
    MAX_AMPLITUDE,
    MAX_MULTIPLIER,
    ContinuationError,
    ContinuationSettings,
    Corrected,
    Problem,
    correct,
    minimal_period,
    next_arclength_step,
)
from pysim.dynamics.periodic_orbit import PeriodicOrbit
from pysim.dynamics.shooting import ShootingError, resolve_jacobian
from pysim.params import MODEL_PARAMETERS, ParameterError
from pysim.system import GearSystem


class StopReason(str, Enum):
    """Why a half-branch stopped (the text is what branch files and reports show)."""

    TIME_LIMIT = "wall-clock safety stop (the run is incomplete)"
    POINT_BUDGET = "point budget of the run spent (max_points)"
    MERGED = "merged into an orbit of lower period"
    PARAMETER_EDGE = "reached the edge of the allowed values of the parameter"
    CORRECTOR_FAILED = "corrector failed at the smallest step"
    EVENT_NOT_LOCATED = "corrector failed while locating an event"
    LEFT_RANGE = "left the parameter range"
    LARGE_AMPLITUDE = f"|X| beyond {MAX_AMPLITUDE:g} (the branch runs off to large amplitudes)"
    LARGE_MULTIPLIERS = f"multipliers beyond {MAX_MULTIPLIER:.0e} (not resolved)"
    CLOSED_LOOP = "closed loop"
    STEP_LIMIT = "step limit"
    NOT_FOLLOWED = "not followed"


#: Stops set by a budget of the run, not by the branch itself: a branch that stops on one of these with fewer
#: than :data:`SLOT_POINTS` points takes no ``max_branches`` slot (:attr:`Branch.takes_slot`).
BUDGET_STOPS = frozenset({StopReason.TIME_LIMIT, StopReason.POINT_BUDGET, StopReason.STEP_LIMIT})
#: Points a budget-stopped branch needs to take a ``max_branches`` slot.
SLOT_POINTS = 2


@dataclass
class Budget:
    """What a continuation run may still spend, shared by its branches.

    Attributes
    ----------
    points_left : float
        Branch points the run may still add (``ContinuationSettings.max_points``; counted, so the same
        command stops at the same point on any machine).
    deadline : float
        ``time.perf_counter()`` value of the wall-clock safety stop (``inf``: none). Reaching it stops the run
        and marks it incomplete; it is no budget (its point depends on the machine's load).
    timed_out : bool
        Whether the safety stop was reached.
    """

    points_left: float = math.inf
    deadline: float = math.inf
    timed_out: bool = False

    def stop_reason(self) -> StopReason | None:
        """The budget reason to stop now, if any (the safety stop is checked on the clock)."""
        if self.points_left <= 0:
            return StopReason.POINT_BUDGET
        if time.perf_counter() > self.deadline:
            self.timed_out = True
            return StopReason.TIME_LIMIT
        return None

    @property
    def spent(self) -> bool:
        return self.timed_out or self.points_left <= 0


@dataclass
class Branch:
    """A followed branch of period-``n`` orbits.

    Attributes
    ----------
    param : str
    period : int
    points : list of PeriodicOrbit
        In arclength order, each at its own value of ``param`` (:attr:`values`).
    events : list of Event
    origin : str
        How it was started (from an orbit, or switched at an event of another branch).
    end : str
        Why each end stopped, in words (decreasing side first).
    stops : tuple of StopReason
        The same as data: one per half followed (decreasing side first).
    wall_time : float
        Seconds spent on this branch.
    born_at : Event or None
        The period doubling of the period-``n / 2`` branch this branch was switched onto at (None: started
        from an orbit).
    """

    param: str
    period: int
    points: list[PeriodicOrbit] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    origin: str = ""
    end: str = ""
    stops: tuple[StopReason, ...] = ()
    wall_time: float = 0.0
    born_at: Event | None = None

    @property
    def takes_slot(self) -> bool:
        """Whether the branch counts against ``max_branches``: it does unless a budget of the run
        (:data:`BUDGET_STOPS`) stopped it before it produced :data:`SLOT_POINTS` points."""
        return len(self.points) >= SLOT_POINTS or not any(s in BUDGET_STOPS for s in self.stops)

    @property
    def values(self) -> list[float]:
        """The value of :attr:`param` at each point, in arclength order."""
        return [p.value(self.param) for p in self.points]



def _at_parameter_limit(problem: Problem, q: float, direction: float) -> bool:
    """Whether a small step from ``q`` along ``direction`` leaves the parameter's allowed range (e.g. zeta < 0)."""
    try:
        problem.system_at(q + math.copysign(1e-6, direction))
    except ParameterError:
        return True
    return False


def _half_branch(problem: Problem, start: Corrected, tangent: np.ndarray, bounds: tuple[float, float],
                 settings: ContinuationSettings, budget: Budget) -> tuple[list[Corrected], list[Event], StopReason]:
    """Follow the branch from ``start`` along ``tangent`` until a stop condition; return points, events, reason."""
    points, events = [start], []
    current, t, ds = start, tangent, settings.ds
    skip_first = minimal_period(start.ev.points[:-1], problem.period) < problem.period
    lo, hi = bounds
    for _ in range(settings.max_steps):
        stop = budget.stop_reason()
        if stop is not None:
            return points, events, stop
        nxt = correct(problem, current.u + ds * t, t, settings.newton_tol)
        on_parent = False
        if nxt is not None:
            t_new = nxt.tangent if nxt.tangent @ t > 0 else -nxt.tangent
            # the lower-period orbit solves P^n(x) = x too: landing on it is a jump, not a step
            on_parent = minimal_period(nxt.ev.points[:-1], problem.period) < problem.period
            jumped = np.linalg.norm(nxt.u - current.u) > 2.0 * ds
            if t_new @ t < math.cos(math.radians(30.0)) or on_parent or jumped:
                nxt = None  # the corrector may have jumped to another branch: take a shorter step
        if nxt is None:
            ds *= 0.5
            if ds < settings.ds_min:
                if on_parent and problem.period % 2 == 0:
                    merge = merge_at(problem, current, len(points))
                    if merge is not None:
                        return points, events + [merge], StopReason.MERGED
                if _at_parameter_limit(problem, current.u[2], t[2]):
                    return points, events, StopReason.PARAMETER_EDGE
                return points, events, StopReason.CORRECTOR_FAILED
            continue
        nxt.tangent = t_new
        try:
            new_events = events_between(problem, current, nxt, len(points), settings.newton_tol)
        except ShootingError:
            ds *= 0.5
            if ds < settings.ds_min:
                return points, events, StopReason.EVENT_NOT_LOCATED
            continue
        if skip_first:
            # the switched branch starts on its parent, where P^2n has the multiplier +1
            new_events = [e for e in new_events if e.kind not in ("fold", "period-doubling", "merge")]
            skip_first = False
        points.append(nxt)
        budget.points_left -= 1
        q = nxt.u[2]
        merged = False
        for e in new_events:
            if e.kind in ("fold", "period-doubling") and minimal_period(e.point.points, problem.period) < problem.period:
                continue  # the multiplier +1 of the merge point, reported as the merge
            if not (lo <= e.value / problem.scale <= hi):
                continue  # beyond the requested range (the last step may overshoot it)
            events.append(e)
            merged = merged or e.kind == "merge"
        if merged:
            return points, events, StopReason.MERGED
        if not (lo <= q <= hi):
            return points, events, StopReason.LEFT_RANGE
        if np.abs(nxt.ev.points[:, 0]).max() > MAX_AMPLITUDE:
            return points, events, StopReason.LARGE_AMPLITUDE
        if np.abs(nxt.ev.monodromy).max() > MAX_MULTIPLIER:
            return points, events, StopReason.LARGE_MULTIPLIERS
        if len(points) > 10 and np.linalg.norm(nxt.u - start.u) < 0.5 * ds:
            return points, events, StopReason.CLOSED_LOOP
        ds = next_arclength_step(ds, nxt.iterations, settings.ds_min, settings.ds_max)
        current, t = nxt, t_new
    return points, events, StopReason.STEP_LIMIT


def _start(problem: Problem, orbit_point: np.ndarray, q: float, settings: ContinuationSettings,
           tangent: np.ndarray | None = None) -> Corrected:
    u = np.array([orbit_point[0], orbit_point[1], q])
    normal = np.array([0.0, 0.0, 1.0]) if tangent is None else tangent
    found = correct(problem, u, normal, settings.newton_tol)
    if found is None:
        raise ContinuationError(f"no period-{problem.period} orbit near (X, V) = ({u[0]:.6g}, {u[1]:.6g}) at "
                                f"{problem.param} = {q * problem.scale:.10g}")
    return found


def follow_branch(system: GearSystem, param: str, orbit: PeriodicOrbit, bounds: tuple[float, float],
                  settings: ContinuationSettings = ContinuationSettings(), *, directions: tuple[int, ...] = (1, -1),
                  tangent: np.ndarray | None = None, origin: str = "", budget: Budget | None = None) -> Branch:
    """Follow the branch through ``orbit`` in ``param`` within ``bounds``.

    Parameters
    ----------
    system : GearSystem
        The system; its value of ``param`` is replaced along the branch.
    param : str
        One of :data:`pysim.params.MODEL_PARAMETERS`.
    orbit : PeriodicOrbit
        A refined orbit at ``system`` with ``param`` at ``orbit.params``' value.
    bounds : (float, float)
        Parameter range; the branch stops just outside it.
    settings : ContinuationSettings
    directions : tuple of +1/-1
        Directions along the branch tangent (default both; +1 first increases ``param``).
    tangent : array_like, optional
        ``(dX, dV, dp)`` start direction (branch switching); default the branch's own tangent.
    origin : str
        Recorded on the branch.
    budget : Budget, optional
        The run's budget (points, safety stop), shared with its other branches; default none.

    Returns
    -------
    Branch
        Points in arclength order (the ``-1`` half reversed in front of the ``+1`` half).
    """
    if param not in MODEL_PARAMETERS:
        raise ValueError(f"unknown parameter {param!r}; allowed: {', '.join(MODEL_PARAMETERS)}")
    lo, hi = sorted(bounds)
    scale = hi - lo
    if not scale > 0:
        raise ValueError(f"parameter range {bounds!r} is empty: need two different values")
    started = time.perf_counter()
    problem = Problem(system, param, orbit.period, scale, resolve_jacobian(system, settings.jacobian))
    q0 = getattr(orbit.params, param) / scale
    if tangent is None:
        start = _start(problem, orbit.fixed_point, q0, settings)
        base_tangent = start.tangent if start.tangent[2] >= 0 else -start.tangent
    else:
        base_tangent = np.asarray(tangent, float)
        base_tangent = base_tangent / np.linalg.norm(base_tangent)
        f, jac, ev = problem.evaluate(np.array([*orbit.fixed_point, q0]))
        start = Corrected(np.array([*orbit.fixed_point, q0]), base_tangent, ev, 0)
    budget = Budget() if budget is None else budget
    halves = {}
    for d in directions:
        halves[d] = _half_branch(problem, start, d * base_tangent, (lo / scale, hi / scale), settings, budget)
    branch = Branch(param, orbit.period, origin=origin)
    back_points, back_events, back_end = halves.get(-1, ([start], [], StopReason.NOT_FOLLOWED))
    fwd_points, fwd_events, fwd_end = halves.get(1, ([start], [], StopReason.NOT_FOLLOWED))
    ordered = back_points[::-1] + fwd_points[1:]
    branch.points = [problem.point(c.u, c.ev) for c in ordered]
    n_back = len(back_points)
    branch.events = [replace(e, index=n_back - e.index) for e in back_events[::-1]] + \
                    [replace(e, index=n_back - 1 + e.index) for e in fwd_events]
    branch.stops = (back_end, fwd_end) if tangent is None else (fwd_end,)
    branch.end = (f"decreasing side: {back_end.value}; increasing side: {fwd_end.value}" if tangent is None
                  else fwd_end.value)
    branch.wall_time = time.perf_counter() - started
    return branch
