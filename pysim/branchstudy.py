"""Continuation runs end to end: start orbits, branches, files and figure; the study's use of them.

:func:`run_continuation` is what ``pysim continue`` does: find the stable
periodic attractors at both ends of the range (brute-force runs from a few
initial conditions, refined by Newton), follow their branches with period
doubling cascades (:func:`pysim.continuation.continue_orbits`), write
``branches.csv``/``branches.json`` and draw ``branches.png`` over a light
brute-force cloud. :func:`boundary_events` and :func:`orbits_at_points` give
the study its continuation column (each label-bisection boundary beside the
bifurcation the continuation finds there) and the coexisting orbits at the
seed's study points.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .branchplot import branch_diagram
from .continuation import (
    Branch,
    ContinuationSettings,
    Event,
    continue_orbits,
    orbits_on_branch,
    same_orbit,
    write_branches,
)
from .shooting import PeriodicOrbit, ShootingError, orbit_from_run

if TYPE_CHECKING:
    from .system import GearSystem

#: Initial conditions tried for attractors at the ends of a range: rest, then a 3 x 3 grid over the seed's
#: impact-map window [-2, 2] x [-2, 1].
START_GRID = ((0.0, 0.0),) + tuple((x, v) for x in (-2.0, 0.0, 2.0) for v in (-2.0, -0.5, 1.0))
#: Events that explain a change of the attractor (a grazing alone changes the impact type, not the period).
STABILITY_EVENTS = ("period-doubling", "fold", "neimark-sacker")


@dataclass
class ContinuationRun:
    """A finished run: its branches, start orbits and cost."""

    param: str
    bounds: tuple[float, float]
    starts: list[PeriodicOrbit]
    branches: list[Branch]
    wall_time: float
    files: dict


def periodic_attractors(system: GearSystem, starts=START_GRID, max_period: int = 64) -> list[PeriodicOrbit]:
    """Distinct stable periodic orbits reached by brute-force runs from ``starts``, refined by Newton."""
    found: list[PeriodicOrbit] = []
    for x0, v0 in starts:
        try:
            orbit = orbit_from_run(system, x0, v0)
        except ShootingError:
            continue
        if orbit.period <= max_period and orbit.stable and not any(same_orbit(orbit, o) for o in found):
            found.append(orbit)
    return found


def light_cloud(system: GearSystem, param: str, bounds: tuple[float, float], points: int = 201,
                jobs: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Brute-force Poincaré ``X`` from zero initial conditions on a coarse grid (the figure's background)."""
    from .sweep import run_sweep

    values = np.linspace(bounds[0], bounds[1], points)
    light = replace(system, orbit=replace(system.orbit, n_transient=500, n_sample=64))
    result = run_sweep(light, param, values, jobs=jobs, progress=False)
    xs, ys = [], []
    for (_, value), cloud in result.clouds.items():
        xs.append(np.full(len(cloud), value))
        ys.append(np.asarray(cloud)[:, 0])
    return (np.concatenate(xs), np.concatenate(ys)) if xs else (np.empty(0), np.empty(0))


def run_continuation(system: GearSystem, param: str, bounds: tuple[float, float], out: Path | None = None, *,
                     starts: list[PeriodicOrbit] | None = None, settings: ContinuationSettings = ContinuationSettings(),
                     time_limit: float = 900.0, cloud_points: int = 201, jobs: int | None = None,
                     log=print) -> ContinuationRun:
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
    settings : ContinuationSettings
    time_limit : float
        Seconds for the branches (the cloud and the start search come on top).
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
            for orbit in periodic_attractors(system.with_value(param, value)):
                log(f"start: stable period-{orbit.period} orbit at {param} = {value:g} through "
                    f"({orbit.fixed_point[0]:.6f}, {orbit.fixed_point[1]:.6f}), multipliers "
                    f"{', '.join(f'{abs(m):.4g}' for m in orbit.multipliers)} (moduli)")
                starts.append(orbit)

    def done(branch: Branch) -> None:
        kinds = ", ".join(f"{e.kind} {e.value:.8f}" for e in branch.events if e.kind != "grazing")
        n_graze = sum(e.kind == "grazing" for e in branch.events)
        log(f"branch P{branch.period} ({branch.origin}): {len(branch.points)} points, {branch.wall_time:.1f} s, "
            f"{n_graze} grazings; {kinds or 'no bifurcation'}; end: {branch.end}")

    branches = continue_orbits(system, param, starts, bounds, settings, time_limit=time_limit, progress=done)
    wall = time.perf_counter() - t0
    files = {}
    if out is not None:
        meta = {"param": param, "bounds": list(bounds), "base": system.params.as_dict(),
                "solver": asdict(system.solver), "settings": asdict(settings), "wall_time": wall,
                "starts": [o.to_dict() for o in starts]}
        csv_path, json_path = write_branches(branches, out, meta)
        cloud = light_cloud(system, param, bounds, cloud_points, jobs) if cloud_points else None
        figure = branch_diagram(branches, param, Path(out) / "branches.png",
                                f"branches in {param} (stable solid, unstable dashed) over the zero-start cloud",
                                cloud)
        files = {"csv": str(csv_path), "json": str(json_path), "figure": str(figure)}
    return ContinuationRun(param, tuple(bounds), starts, branches, wall, files)


# ------------------------------------------------------------------ the study's use
def _nearest(events: list[tuple[Event, int]], value: float, kinds=STABILITY_EVENTS) -> tuple[Event, int] | None:
    chosen = [(e, n) for e, n in events if e.kind in kinds]
    return min(chosen, key=lambda item: abs(item[0].value - value)) if chosen else None


def boundary_events(branches: list[Branch], boundaries: list[dict]) -> list[dict]:
    """For each label-bisection boundary, the nearest bifurcation on the continued branches.

    Parameters
    ----------
    branches : list of Branch
        Branches in the boundaries' parameter.
    boundaries : list of Boundary
        Results of :func:`pysim.study.bisect_boundary` (``at``, ``from_label``, ``to_label``).

    Returns
    -------
    list of dict
        Per boundary: the bisection value and labels, the nearest stability event (kind, value, period,
        multipliers, distance) and the nearest grazing.
    """
    events = [(e, b.period) for b in branches for e in b.events]
    out = []
    for boundary in boundaries:
        at = boundary.at
        row = {"bisection": at, "from": boundary.from_label, "to": boundary.to_label}
        for key, kinds in (("bifurcation", STABILITY_EVENTS), ("grazing", ("grazing",))):
            near = _nearest(events, at, kinds)
            if near is None:
                row[key] = None
                continue
            e, n = near
            row[key] = {"kind": e.kind, "value": e.value, "period": n, "distance": abs(e.value - at),
                        "multipliers": [[m.real, m.imag] for m in e.point.multipliers], "detail": e.detail,
                        "stable_side": _stable_side(e)}
        out.append(row)
    return out


def _stable_side(event: Event) -> str:
    return "multiplier modulus " + ", ".join(f"{abs(m):.4g}" for m in event.point.multipliers)


def orbits_at_points(system: GearSystem, branches: list[Branch], param: str, values: list[float]) -> list[dict]:
    """Coexisting periodic orbits at each parameter value: every branch crossing, plus the attractors found there.

    Returns
    -------
    list of dict
        Per value: the refined orbits (period, points, multipliers, stability, impact), distinct.
    """
    out = []
    for value in values:
        at = system.with_value(param, value)
        orbits: list[PeriodicOrbit] = []
        for branch in branches:
            if branch.param != param or not branch.points:
                continue
            for orbit in orbits_on_branch(system, branch, value):
                if not any(same_orbit(orbit, o) for o in orbits):
                    orbits.append(orbit)
        for orbit in periodic_attractors(at):
            if not any(same_orbit(orbit, o) for o in orbits):
                orbits.append(orbit)
        out.append({"param": param, "value": value,
                    "orbits": [_orbit_row(o) for o in sorted(orbits, key=lambda o: (o.minimal_period, -o.stable))]})
    return out


def _orbit_row(orbit: PeriodicOrbit) -> dict:
    return {"period": orbit.minimal_period, "point": orbit.fixed_point.tolist(),
            "multipliers": [[m.real, m.imag] for m in orbit.multipliers],
            "abs_multipliers": np.abs(orbit.multipliers).tolist(), "stability": orbit.stability,
            "impact": orbit.impact, "x_min": orbit.x_min, "x_max": orbit.x_max}
