"""Branch switching and cascades: the doubled orbit at a period doubling, orbits on a branch at a value,
and continue_orbits, which follows every branch and the doublings they reach down to max_period.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from pysim.dynamics.continuation.branch import Branch, Budget, follow_branch
from pysim.dynamics.continuation.criticality import branch_side
from pysim.dynamics.continuation.events import Event
from pysim.dynamics.continuation.problem import ContinuationError, ContinuationSettings
from pysim.dynamics.periodic_orbit import PeriodicOrbit
from pysim.dynamics.shooting import ShootingError, orbit_at, refine_orbit, stroboscopic_map
from pysim.system import GearSystem


# ------------------------------------------------------------------ branch switching, cascades
def doubled_orbit_start(system: GearSystem, param: str, event: Event) -> tuple[PeriodicOrbit, np.ndarray]:
    """The period-``2n`` orbit and start tangent ``(w, 0)`` at a period doubling of a period-``n`` branch.

    Returns
    -------
    (PeriodicOrbit, numpy.ndarray)
        The period-``2n`` "orbit" at the doubling point (the period-``n`` orbit
        traversed twice, with the ``P^{2n}`` monodromy) and the tangent of the doubled branch.
    """
    at = system.with_value(param, event.value)
    n = len(event.point.points)
    ev = stroboscopic_map(at, event.point.points[0], 2 * n, "auto")
    values, vectors = np.linalg.eig(stroboscopic_map(at, event.point.points[0], n, "auto").monodromy)
    k = int(np.argmin(np.abs(values + 1.0)))
    w = np.real(vectors[:, k])
    w = w / np.linalg.norm(w)
    orbit = orbit_at(at, ev, 2 * n, (float(np.linalg.norm(ev.end - ev.points[0])),), "switch")
    return orbit, np.array([w[0], w[1], 0.0])


def _same_doubling(event: Event, period: int, other: Event, other_period: int) -> bool:
    """Whether ``other`` is the same period doubling (found again, or the merge end of its doubled branch)."""
    if other.kind == "period-doubling" and other_period == period:
        pass
    elif other.kind == "merge" and other_period == 2 * period:
        pass
    else:
        return False
    if abs(other.value - event.value) > 1e-7:
        return False
    distance = np.linalg.norm(other.point.points[:, None, :] - event.point.points[None, :, :], axis=2)
    return bool(distance.min() < 1e-5)


def orbits_on_branch(system: GearSystem, branch: Branch, value: float) -> list[PeriodicOrbit]:
    """The orbits of ``branch`` at ``param = value``: every crossing of that value, refined by Newton.

    Parameters
    ----------
    system : GearSystem
        The system the branch was followed in.
    branch : Branch
    value : float

    Returns
    -------
    list of PeriodicOrbit
        One per crossing (distinct orbits; a crossing whose Newton fails is left out).
    """
    at = system.with_value(branch.param, value)
    found: list[PeriodicOrbit] = []
    values = branch.values
    for (a, value_a), (b, value_b) in zip(zip(branch.points, values), zip(branch.points[1:], values[1:])):
        if not ((value_a - value) * (value_b - value) <= 0 and value_a != value_b):
            continue
        theta = (value - value_a) / (value_b - value_a)
        guess = a.points[0] + theta * (b.points[0] - a.points[0])
        try:
            orbit = refine_orbit(at, guess, branch.period)
        except (ShootingError, ValueError):
            continue
        if not any(same_orbit(orbit, other) for other in found):
            found.append(orbit)
    return found


def same_orbit(a: PeriodicOrbit, b: PeriodicOrbit, tol: float = 1e-6) -> bool:
    """Whether two refined orbits are the same closed orbit (any phase, either written period)."""
    if a.period % b.period and b.period % a.period:
        return False
    distance = np.linalg.norm(a.points[:, None, :] - b.points[None, :, :], axis=2)
    return bool(distance.min(axis=1).max() < tol and distance.min(axis=0).max() < tol)


def _on_branch(system: GearSystem, branch: Branch, orbit: PeriodicOrbit) -> bool:
    value = orbit.value(branch.param)
    return any(same_orbit(orbit, other) for other in orbits_on_branch(system, branch, value))


@dataclass
class CascadeOutcome:
    """How a run of :func:`continue_orbits` ended, beside its branches.

    Attributes
    ----------
    unfinished : list of str
        Origins of the branches still queued when a budget (``max_branches``, ``max_points``) or the safety
        stop ended the run.
    incomplete : bool
        The wall-clock safety stop ended the run: its branches depend on the machine's speed.
    points : int
        Branch points computed.
    slots : int
        ``max_branches`` slots taken (:attr:`Branch.takes_slot`).
    """

    unfinished: list[str] = field(default_factory=list)
    incomplete: bool = False
    points: int = 0
    slots: int = 0


def continue_orbits(system: GearSystem, param: str, orbits: list[PeriodicOrbit], bounds: tuple[float, float],
                    settings: ContinuationSettings = ContinuationSettings(), time_limit: float = math.inf,
                    progress=None, outcome: CascadeOutcome | None = None) -> list[Branch]:
    """Follow the branches through ``orbits`` and, at every period doubling, the doubled branch (cascades).

    Parameters
    ----------
    system, param, bounds, settings
        As in :func:`follow_branch`.
    orbits : list of PeriodicOrbit
        Start orbits (duplicates of an orbit already on a branch are skipped).
    time_limit : float
        Wall-clock safety stop in seconds (default none). It is no budget: reaching it stops the run, the open
        branch ends with :attr:`StopReason.TIME_LIMIT` and ``outcome.incomplete`` is set. The budgets are
        ``settings.max_steps`` (per half-branch), ``settings.max_points`` (per run) and
        ``settings.max_branches`` (slots), all counted, so the same call gives the same branches on any machine.
    progress : callable, optional
        Called with each finished branch.
    outcome : CascadeOutcome, optional
        Filled with how the run ended.

    Returns
    -------
    list of Branch
    """
    budget = Budget(points_left=settings.max_points, deadline=time.perf_counter() + time_limit)
    outcome = CascadeOutcome() if outcome is None else outcome
    branches: list[Branch] = []
    # (start orbit, start tangent, origin, the period doubling it switches at and that branch's period)
    queue: list[tuple[PeriodicOrbit, np.ndarray | None, str, Event | None, int]] = [
        (o, None, f"period-{o.period} orbit at {param} = {getattr(o.params, param):.6g}", None, 0) for o in orbits]
    switched: list[tuple[Event, int]] = []  # period doublings whose doubled branch is queued
    merges: list[tuple[Event, int]] = []  # ends of followed doubled branches
    while queue and outcome.slots < settings.max_branches and not budget.spent:
        orbit, tangent, origin, doubling, parent_period = queue.pop(0)
        if doubling is not None and any(_same_doubling(doubling, parent_period, e, p) for e, p in merges):
            continue  # a doubled branch followed since this was queued ended here: the same branch
        if tangent is None and any(_on_branch(system, b, orbit) for b in branches if b.points):
            continue
        try:
            branch = follow_branch(system, param, orbit, bounds, settings, tangent=tangent, origin=origin,
                                   directions=(1,) if tangent is not None else (1, -1), budget=budget)
        except (ContinuationError, ShootingError) as exc:
            branches.append(Branch(param, orbit.period, origin=origin, end=f"not started: {exc}"))
            outcome.slots += 1  # the branch's own end (deterministic), so it takes its slot
            continue
        branch.born_at = doubling
        branches.append(branch)
        outcome.slots += branch.takes_slot
        outcome.points += len(branch.points)
        if progress:
            progress(branch)
        merges += [(e, branch.period) for e in branch.events if e.kind == "merge"]
        for event in branch.events:
            if event.kind != "period-doubling" or 2 * branch.period > settings.max_period:
                continue
            if any(_same_doubling(event, branch.period, e, p) for e, p in switched + merges):
                continue  # this doubled branch is already followed or queued
            switched.append((event, branch.period))
            doubled, start_tangent = doubled_orbit_start(system, param, event)
            queue.append((doubled, start_tangent, f"period doubling of the period-{branch.period} branch at "
                                                  f"{param} = {event.value:.10g}", event, branch.period))
    outcome.unfinished += [origin for _, _, origin, _, _ in queue]
    outcome.incomplete = budget.timed_out
    return branches


def _side(value: float, at: float) -> float:
    return float(np.sign(value - at))


def doubling_sides(branches: list[Branch]) -> dict[tuple[int, int], str]:
    """Criticality of each period doubling from the branches (:func:`branch_side`): on which side of it the
    period-``n`` orbit is unstable, and on which side the doubled branch followed from it (or merging into it)
    lies.

    Returns
    -------
    dict
        ``(branch index, event index in branch.events) -> "supercritical" | "subcritical" | "degenerate"``,
        for the period doublings whose doubled branch was followed.
    """
    out: dict[tuple[int, int], str] = {}
    for k, branch in enumerate(branches):
        for i, event in enumerate(branch.events):
            if event.kind != "period-doubling" or not 0 < event.index < len(branch.points):
                continue
            around = [branch.points[event.index - 1], branch.points[event.index]]
            unstable = [p for p in around if np.abs(p.multipliers).max() > 1.0]
            if len(unstable) != 1:
                continue  # the doubling is not where the branch changes stability (e.g. already unstable)
            unstable_side = _side(unstable[0].value(branch.param), event.value)
            doubled_side = None
            for other in branches:
                if other.period != 2 * branch.period or len(other.points) < 2:
                    continue
                if other.born_at is not None and _same_doubling(event, branch.period, other.born_at, branch.period):
                    doubled_side = _side(other.points[1].value(other.param), event.value)
                    break
                merge = next((m for m in other.events if m.kind == "merge" and m.index >= 1
                              and _same_doubling(event, branch.period, m, other.period)), None)
                if merge is not None:
                    doubled_side = _side(other.points[merge.index - 1].value(other.param), event.value)
                    break
            if doubled_side is not None:
                out[(k, i)] = branch_side(unstable_side, doubled_side)
    return out
