"""Continuation runs end to end, and the study's use of them: the computation.

:func:`run_continuation` is what ``pysim continue`` does: find the stable
periodic attractors at both ends of the range (brute-force runs from a few
initial conditions, refined by Newton: :mod:`pysim.dynamics.orbit_search`), follow
their branches with period doubling cascades
(:func:`pysim.dynamics.continuation.cascade.continue_orbits`), write
``branches.csv``/``branches.json`` and draw ``branches.png`` over a light
brute-force cloud. :func:`study_continuation` gives the study its continuation column (each
label-bisection boundary beside the bifurcation that continuation of the
orbit on its periodic side finds there, :func:`boundary_continuation`) and
the coexisting orbits, stable and unstable, at the seed's study points
(:func:`point_orbits`). Their records are in :mod:`pysim.studies.continuation_records`,
their text in ``REPORT.md`` in :mod:`pysim.studies.continuation_report`.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from pysim.dynamics.continuation.branch import Branch
from pysim.dynamics.continuation.cascade import CascadeOutcome, continue_orbits, same_orbit
from pysim.dynamics.continuation.events import Event
from pysim.dynamics.continuation.io import write_branches
from pysim.dynamics.continuation.problem import ContinuationSettings
from pysim.dynamics.orbit_search import NEWTON_PERIODS, orbits_by_newton, periodic_attractors
from pysim.dynamics.periodic_orbit import PeriodicOrbit
from pysim.dynamics.shooting import ShootingError, orbit_from_run
from pysim.plots.branches import branch_diagram
from pysim.runs.parallel import imap_points
from pysim.runs.provenance import csv_header_lines, provenance
from pysim.studies.continuation_records import (
    BOUNDARY_WINDOW,
    EXPLAINS,
    BoundaryContinuation,
    ContinuationStudy,
    PointOrbits,
)
from pysim.studies.sweep import run_sweep
from pysim.system import GearSystem, OrbitSettings

#: Events that explain a change of the attractor (a grazing alone changes the impact type, not the period);
#: a merge is the period doubling at which a doubled branch is born, seen from that branch.
STABILITY_EVENTS = ("period-doubling", "fold", "neimark-sacker", "merge")
#: Run lengths of the light brute-force cloud behind a branch diagram.
CLOUD_LENGTHS = OrbitSettings(n_transient=500, n_sample=64)


@dataclass
class ContinuationRun:
    """A finished run: its branches, start orbits and cost."""

    param: str
    bounds: tuple[float, float]
    starts: list[PeriodicOrbit]
    branches: list[Branch]
    wall_time: float
    files: dict
    incomplete: bool = False  # the wall-clock safety stop ended the run


def light_cloud(system: GearSystem, param: str, bounds: tuple[float, float], points: int = 201,
                jobs: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Brute-force Poincaré ``X`` from zero initial conditions on a coarse grid (the figure's background)."""
    values = np.linspace(bounds[0], bounds[1], points)
    result = run_sweep(system, CLOUD_LENGTHS, param, values, jobs=jobs, progress=False)
    xs, ys = [], []
    for (_, value), cloud in result.clouds.items():
        xs.append(np.full(len(cloud), value))
        ys.append(np.asarray(cloud)[:, 0])
    return (np.concatenate(xs), np.concatenate(ys)) if xs else (np.empty(0), np.empty(0))


def run_continuation(system: GearSystem, param: str, bounds: tuple[float, float], out: Path | None = None, *,
                     starts: list[PeriodicOrbit] | None = None, search: OrbitSettings = OrbitSettings(),
                     settings: ContinuationSettings = ContinuationSettings(), time_limit: float = math.inf,
                     cloud_points: int = 201, jobs: int | None = None, log=print) -> ContinuationRun:
    """Follow the branches of the stable periodic orbits at both ends of ``bounds`` (or of ``starts``).

    Parameters
    ----------
    system : GearSystem
        Base system (its value of ``param`` is replaced by each end of the range).
    param : str
    bounds : (float, float)
    out : Path, optional
        Folder for ``branches.csv``, ``branches.json`` and ``branches.png``.
    starts : list of PeriodicOrbit, optional
        Start orbits instead of the attractors at the ends.
    search : OrbitSettings
        Run lengths of the brute-force runs that find the attractors at the ends (unused with ``starts``).
    settings : ContinuationSettings
    time_limit : float
        Wall-clock safety stop of the branches in seconds (the cloud and the start search come on top);
        reaching it marks the run incomplete (``branches.json`` meta ``incomplete``). The budgets are those
        of ``settings``, counted in steps, points and branches.
    cloud_points : int
        Grid of the background cloud (0: none).
    jobs : int, optional
        Worker processes of the cloud.
    log : callable
        Progress lines.
    """
    t0 = time.perf_counter()
    if starts is None:
        starts = []
        for value in bounds:
            for orbit in periodic_attractors(system.with_value(param, value), search):
                log(f"start: stable period-{orbit.period} orbit at {param} = {value:g} through "
                    f"({orbit.fixed_point[0]:.6f}, {orbit.fixed_point[1]:.6f}), multipliers "
                    f"{', '.join(f'{abs(m):.4g}' for m in orbit.multipliers)} (moduli)")
                starts.append(orbit)

    def done(branch: Branch) -> None:
        kinds = ", ".join(f"{e.kind} {e.value:.8f}" for e in branch.events if e.kind != "grazing")
        n_graze = sum(e.kind == "grazing" for e in branch.events)
        log(f"branch P{branch.period} ({branch.origin}): {len(branch.points)} points, {branch.wall_time:.1f} s, "
            f"{n_graze} grazings; {kinds or 'no bifurcation'}; end: {branch.end}")

    outcome = CascadeOutcome()
    branches = continue_orbits(system, param, starts, bounds, settings, time_limit=time_limit, progress=done,
                               outcome=outcome)
    unfinished = outcome.unfinished
    if outcome.incomplete:
        log(f"incomplete: the wall-clock safety stop (--time-limit {time_limit:g} s) ended the run; "
            f"{len(unfinished)} branches still queued")
    elif unfinished:
        log(f"{len(unfinished)} branches still queued at the budget of {settings.max_branches} branches "
            f"(--max-branches) or {settings.max_points} points (--max-points), e.g. {unfinished[0]}")
    wall = time.perf_counter() - t0
    files = {}
    if out is not None:
        run_settings = {"param": param, "bounds": list(bounds), "base": system.params.as_dict(),
                        "solver": asdict(system.solver), "settings": asdict(settings),
                        "starts": [[o.period, *map(float, o.fixed_point)] for o in starts]}
        record = provenance("continue", run_settings)
        meta = {"param": param, "bounds": list(bounds), "base": system.params.as_dict(), "provenance": record,
                "solver": asdict(system.solver), "settings": asdict(settings), "wall_time": wall,
                "starts": [o.to_dict() for o in starts], "not_followed": unfinished,
                "incomplete": outcome.incomplete, "points": outcome.points, "slots": outcome.slots}
        csv_path, json_path = write_branches(branches, out, meta, csv_header_lines(record))
        cloud = light_cloud(system, param, bounds, cloud_points, jobs) if cloud_points else None
        figure = branch_diagram(branches, param, Path(out) / "branches.png",
                                f"branches in {param} (stable solid, unstable dashed) over the zero-start cloud",
                                cloud)
        files = {"csv": str(csv_path), "json": str(json_path), "figure": str(figure)}
    return ContinuationRun(param, tuple(bounds), starts, branches, wall, files, outcome.incomplete)


# ------------------------------------------------------------------ the study's use
def _nearest(events: list[tuple[Event, int]], value: float, kinds=STABILITY_EVENTS) -> tuple[Event, int] | None:
    chosen = [(e, n) for e, n in events if e.kind in kinds]
    return min(chosen, key=lambda item: abs(item[0].value - value)) if chosen else None


def _period_of(label: str) -> int | None:
    return int(label[1:]) if label.startswith("P") and label[1:].isdigit() else None


def boundary_continuation(system: GearSystem, lengths: OrbitSettings, param: str, boundary,
                          span: float) -> BoundaryContinuation:
    """Continue the orbit on the periodic side of a label boundary across it; the bifurcation nearest to it.

    Parameters
    ----------
    system : GearSystem
        The sweep's system (the one the labels came from, zero initial conditions).
    lengths : OrbitSettings
        The sweep's run lengths: the run whose last Poincaré point Newton starts from.
    param : str
    boundary : Boundary
        A result of :func:`pysim.studies.study.bisect_boundary`.
    span : float
        Length of the sweep's range; the window is ``boundary +- BOUNDARY_WINDOW * span``.
    """
    w = BOUNDARY_WINDOW * span
    lo, hi = boundary.lo - w, boundary.hi + w
    sides = [("below", boundary.lo, boundary.from_label), ("above", boundary.hi, boundary.to_label)]
    sides.sort(key=lambda side: _period_of(side[2]) or 10 ** 6)  # the lower period first
    tried = []
    for side, value, label in sides:
        n = _period_of(label)
        if n is None:
            continue
        at = system.with_value(param, value)
        try:
            orbit = orbit_from_run(at, lengths, period=n)
            # counted budgets only (ContinuationSettings): a wall-clock stop here would make the report
            # depend on the machine's load
            branch = continue_orbits(system, param, [orbit], (max(lo, _lowest(param)), hi),
                                     ContinuationSettings(max_period=n))[0]
        except (ShootingError, ValueError) as exc:
            tried.append(f"{side}: {exc}")
            continue
        values = branch.values
        covered = bool(values) and min(values) <= boundary.at <= max(values)
        events = [(e, branch.period) for e in branch.events]
        near = _nearest(events, boundary.at)
        graze = _nearest(events, boundary.at, ("grazing",))
        if near is None:
            return BoundaryContinuation(param, boundary.at, boundary.from_label, boundary.to_label, n, side, None,
                                        None, [], None if graze is None else graze[0].value, False, covered)
        e = near[0]
        return BoundaryContinuation(param, boundary.at, boundary.from_label, boundary.to_label, n, side, e.kind,
                                    e.value, [(float(m.real), float(m.imag)) for m in e.point.multipliers],
                                    None if graze is None else graze[0].value, abs(e.value - boundary.at) <= EXPLAINS,
                                    covered, e.criticality)
    return BoundaryContinuation(param, boundary.at, boundary.from_label, boundary.to_label, None,
                                "; ".join(tried) or "no periodic side", None, None, [], None, False)


def _lowest(param: str) -> float:
    """Smallest value of the window (zeta and Omega cannot go below 0)."""
    return 0.0 if param in ("zeta", "Omega") else -np.inf


def point_orbits(system: GearSystem, lengths: OrbitSettings, param: str, value: float) -> PointOrbits:
    """The coexisting orbits at one study point: Newton from a grid, and the attractors of brute-force runs
    of ``lengths``."""
    at = system.with_value(param, value)
    orbits = orbits_by_newton(at)
    for orbit in periodic_attractors(at, lengths):
        if not any(same_orbit(orbit, o) for o in orbits):
            orbits.append(orbit)
    orbits.sort(key=lambda o: (o.minimal_period, not o.stable, o.fixed_point[0]))
    return PointOrbits(param, value, orbits)


def study_continuation(sweeps: list[tuple[GearSystem, OrbitSettings, object]],
                       points: list[tuple[GearSystem, OrbitSettings, str, float]],
                       jobs: int | None = None) -> ContinuationStudy:
    """The study's continuation results: every computed boundary explained, orbits at the study points.

    Parameters
    ----------
    sweeps : list of (GearSystem, OrbitSettings, SweepStudy)
        Each sweep's system, run lengths and result (its ``param``, ``rows`` and ``boundaries``).
    points : list of (GearSystem, OrbitSettings, param, value)
        The seed's study points, with the run lengths of their brute-force runs.
    jobs : int, optional
        Worker processes.
    """
    t0 = time.perf_counter()
    tasks = []
    for system, lengths, sweep in sweeps:
        values = [r.value for r in sweep.rows]
        span = max(values) - min(values)
        tasks += [(system, lengths, sweep.param, b, span) for b in sweep.boundaries]
    # One pass over both kinds, the study points (a few seconds each, against a fraction of a second per
    # boundary) first and one point per task: the boundaries fill the workers while the points run,
    # instead of two passes each ending with a worker idle behind the last long point.
    work = [("point", *p) for p in points] + [("boundary", *t) for t in tasks]
    results = [r for _, r in sorted(imap_points(_continuation_task, work, jobs=jobs, chunk=1,
                                                desc="continuation (study points, boundaries)"), key=lambda t: t[0])]
    return ContinuationStudy(results[len(points):], results[:len(points)], BOUNDARY_WINDOW, NEWTON_PERIODS,
                             time.perf_counter() - t0)


def _continuation_task(kind: str, *args) -> PointOrbits | BoundaryContinuation:
    """One task of :func:`study_continuation`: :func:`point_orbits` or :func:`boundary_continuation`."""
    return point_orbits(*args) if kind == "point" else boundary_continuation(*args)
