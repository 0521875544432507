"""The two-parameter curve study: curves started from one-parameter continuation events, run as resumable
points, de-duplicated, written as files, and compared with a chart's boundaries.

Each start (an event of ``branches.json`` of ``pysim continue``) is one point of the multi-point machinery
(:func:`pysim.runs.parallel.imap_points`): with a point store active, an interrupted run keeps its finished
curves and a rerun computes only the others, and the output is the same. Several events often lie on one
curve (e.g. the two period doublings that bound a period-doubling bubble); a curve whose start lies on a
curve of an earlier start is dropped (:func:`distinct_curves`), so the files do not list it twice.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pysim.dynamics.curves.follow import Curve, CurveSettings, CurveStart, follow_curve
from pysim.dynamics.curves.problem import CURVE_KINDS, GRAZING_CONDITIONS, CurveError, CurveSpec
from pysim.dynamics.curves.records import CSV_FIELDS, curve_rows, curves_record
from pysim.params import GearParams
from pysim.runs.atomic import atomic_path
from pysim.runs.parallel import imap_points
from pysim.system import GearSystem

#: Output files of the study.
CURVES_CSV, CURVES_JSON = "curves.csv", "curves.json"
#: A start within this distance (scaled parameters) of an earlier curve's polyline, with an orbit point within
#: :data:`SAME_ORBIT` of that curve's nearest orbit, is on that curve.
ON_CURVE = 2e-3
SAME_ORBIT = 1e-2


class StartsError(ValueError):
    """A branches file that cannot give curve starts (the message names the file and what is wrong)."""


@dataclass(frozen=True)
class CurveTask:
    """One curve to follow: what it is and where it starts (the argument tuple of one resumable point)."""

    spec: CurveSpec
    start: CurveStart


def _grazing_condition(detail: str) -> str | None:
    for name in GRAZING_CONDITIONS:
        if detail.startswith(name + ":"):
            return name
    return None  # a local extreme touching +-1 (a change of the crossing count): not continued here


def starts_from_branches(path: Path, params: tuple[str, str], scales: tuple[float, float],
                         periods: tuple[int, ...], kinds: tuple[str, ...] = CURVE_KINDS
                         ) -> tuple[GearParams, list[CurveTask], int]:
    """Curve tasks from the events of a ``branches.json``: base parameters, tasks, events not continued.

    Events of branches of a period in ``periods`` and of a kind in ``kinds``; the branch's parameter must
    be one of ``params``. Grazings of a local extreme (a change of the crossing count) have no defining
    system here and are counted as not continued.

    Raises
    ------
    StartsError
        When the file is missing, not a branches file, or its parameter is not one of ``params``.
    """
    try:
        data = json.loads(Path(path).read_text())
        meta, branches = data["meta"], data["branches"]
        base = GearParams(**meta["base"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise StartsError(f"{path} is not a branches.json of `pysim continue` ({exc})") from None
    tasks, skipped = [], 0
    for k, branch in enumerate(branches):
        if branch["param"] not in params:
            raise StartsError(f"{path}: branch {k} is continued in {branch['param']}, not in one of "
                              f"{', '.join(params)}")
        if branch["period"] not in periods:
            continue
        for event in branch["events"]:
            if event["kind"] not in kinds:
                continue
            grazing = _grazing_condition(event["detail"]) if event["kind"] == "grazing" else None
            if event["kind"] == "grazing" and grazing is None:
                skipped += 1
                continue
            at = base.with_value(branch["param"], event["value"])
            x = event["orbit"]["points"][0]
            values = (float(getattr(at, params[0])), float(getattr(at, params[1])))
            spec = CurveSpec(event["kind"], int(branch["period"]), params, scales, grazing)
            origin = (f"{event['kind']} of the period-{branch['period']} branch {k} at {branch['param']} = "
                      f"{event['value']:.10g}")
            tasks.append(CurveTask(spec, CurveStart((float(x[0]), float(x[1])), values, origin)))
    return base, tasks, skipped


def run_curve(system: GearSystem, task: CurveTask, box: tuple[tuple[float, float], tuple[float, float]],
              settings: CurveSettings, jacobian: str) -> Curve | str:
    """One resumable point: the curve of ``task``, or the reason it could not start (a string)."""
    try:
        return follow_curve(system, task.spec, task.start, box, settings, jacobian=jacobian)
    except CurveError as exc:
        return str(exc)


def _scaled(curve: Curve) -> np.ndarray:
    return curve.values() / np.array(curve.spec.scales)


def _on_curve(task: CurveTask, curve: Curve) -> bool:
    if (curve.spec.kind, curve.spec.period, curve.spec.grazing) != (task.spec.kind, task.spec.period,
                                                                    task.spec.grazing):
        return False
    q = np.array(task.start.values) / np.array(task.spec.scales)
    line = _scaled(curve)
    if len(line) < 2:
        return False
    a, b = line[:-1], line[1:]
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", q - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0.0, 1.0)
    dist = np.linalg.norm(a + t[:, None] * d - q, axis=1)
    k = int(np.argmin(dist))
    if dist[k] > ON_CURVE:
        return False
    near = curve.points[k] if t[k] < 0.5 else curve.points[k + 1]
    return bool(np.min(np.linalg.norm(near.points - np.array(task.start.x), axis=1)) < SAME_ORBIT)


def distinct_curves(tasks: list[CurveTask], results: list[Curve | str]) -> tuple[list[Curve], list[str]]:
    """Curves in task order, without those whose start lies on an earlier curve; and the failures' lines."""
    kept: list[Curve] = []
    failures = []
    for task, result in zip(tasks, results):
        if isinstance(result, str):
            failures.append(f"{task.start.origin}: {result}")
        elif not any(_on_curve(task, c) for c in kept):
            kept.append(result)
    return kept, failures


def compute_curves(system: GearSystem, tasks: list[CurveTask], box, settings: CurveSettings, jacobian: str = "auto",
                   jobs: int | None = None, progress: bool = True) -> tuple[list[Curve], list[str]]:
    """Every task's curve on the active engine (and store), in task order, de-duplicated."""
    results: list[Curve | str | None] = [None] * len(tasks)
    arguments = [(system, task, tuple(map(tuple, box)), settings, jacobian) for task in tasks]
    for index, value in imap_points(run_curve, arguments, jobs=jobs, desc="curves", progress=progress):
        results[index] = value
    return distinct_curves(tasks, results)


def write_curves(curves: list[Curve], out: Path, meta: dict) -> tuple[Path, Path]:
    """``curves.csv`` and ``curves.json`` in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    csv_path, json_path = out / CURVES_CSV, out / CURVES_JSON
    with atomic_path(csv_path) as partial, open(partial, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=CSV_FIELDS)
        writer.writeheader()
        writer.writerows(curve_rows(curves))
    with atomic_path(json_path) as partial:
        partial.write_text(json.dumps({"meta": meta, "curves": curves_record(curves)}, indent=1))
    return csv_path, json_path
