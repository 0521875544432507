"""Parameter sweeps: zero initial conditions per point, or continuation.

``start="zero"`` runs every point from ``X = V = 0`` (the seed's method) and
parallelises over points. ``start="continuation"`` starts each point from the
previous point's final state, forward (increasing parameter) and/or backward,
so hysteresis and coexisting attractors show; the two directions run in
parallel. Rows are written to the CSV as they complete, so an interrupted
sweep keeps the points already computed.
"""

from __future__ import annotations

import csv
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from pysim.dynamics.analysis import PointRecord, PointResult, analyse_point, continue_along
from pysim.params import MODEL_PARAMETERS, ParameterError
from pysim.records import csv_lines, from_text, to_text
from pysim.runs.atomic import atomic_path
from pysim.runs.parallel import imap_points
from pysim.runs.provenance import csv_header_lines, provenance
from pysim.system import GearSystem, OrbitSettings

@dataclass(frozen=True)
class SweepRow(PointRecord):
    """One point of a sweep: where it is, what was found there, where the run ended.

    Attributes
    ----------
    param : str
        The swept parameter.
    value : float
        Its value at this point.
    direction : str
        ``"zero"`` (zero initial conditions) or the continuation direction.
    x_final, v_final : float
        State at the end of the run (the next point's start under continuation).
    """

    param: str
    value: float
    direction: str
    x_final: float
    v_final: float

    @classmethod
    def of(cls, param: str, value: float, direction: str, point: PointResult) -> "SweepRow":
        x_final, v_final = point.orbit.final_state
        return cls(**asdict(point.record()), param=param, value=float(value), direction=direction,
                   x_final=x_final, v_final=v_final)

    def csv_cells(self) -> dict[str, str]:
        return {name: to_text(getattr(self, name)) for name in CSV_FIELDS}


#: Column order of the sweep CSV (every field of :class:`SweepRow`).
CSV_FIELDS = ("param", "value", "direction", "label", "period", "lle", "k01", "impact", "x_min", "x_max",
              "sensitive", "probe_label", "x_final", "v_final", "reason")

START_MODES = ("zero", "continuation")
DIRECTIONS = ("forward", "backward", "both")
DEFAULT_START, DEFAULT_DIRECTION = START_MODES[0], DIRECTIONS[0]


@dataclass
class SweepResult:
    """A finished (or interrupted) sweep.

    Attributes
    ----------
    param : str
    rows : list of SweepRow
        One record per computed point.
    clouds : dict
        ``(direction, value) -> (n_sample, 2)`` Poincaré points.
    complete : bool
        False when interrupted.
    """

    param: str
    rows: list[SweepRow] = field(default_factory=list)
    clouds: dict[tuple[str, float], np.ndarray] = field(default_factory=dict)
    complete: bool = True

    def sorted_rows(self) -> list[SweepRow]:
        return sorted(self.rows, key=lambda r: (r.direction, r.value))


def sweep_values(start: float, stop: float, points: int) -> np.ndarray:
    """Evenly spaced sweep values, validated.

    Raises
    ------
    ParameterError
        On an empty or reversed range or a non-positive point count.
    """
    if not (isinstance(points, (int, np.integer)) and points >= 1):
        raise ParameterError("points", points, "a whole number >= 1",
                             f"points = {points!r} is not allowed: a whole number >= 1")
    if not (np.isfinite(start) and np.isfinite(stop)):
        raise ParameterError("range", (start, stop), "finite ends", f"range {start!r} .. {stop!r} is not finite")
    if points > 1 and not stop > start:
        raise ParameterError("range", (start, stop), "stop > start",
                             f"range {start!r} .. {stop!r} is empty or reversed: need stop > start")
    # rounded so that 0.81 is printed and stored as 0.81, not 0.8099999999999999
    return np.round(np.linspace(start, stop, points), 12) if points > 1 else np.array([float(start)])


def _continuation(system: GearSystem, lengths: OrbitSettings, param: str, values: list[float],
                  probe: bool) -> list[tuple[float, PointResult]]:
    """Points along ``values`` in order, each started from the previous point's final state."""
    return list(zip(values, continue_along(system, lengths, param, values, probe)))


class _Writer:
    """Appends rows to a CSV as they arrive; at the end rewrites it in parameter order.

    Streaming keeps the finished points of an interrupted run; the final
    rewrite makes the file the same on every run whatever the completion order.
    """

    def __init__(self, path: Path | None, header: list[str] = ()) -> None:
        self.path, self.file, self.header = path, None, list(header)
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            self.file = open(path, "w", newline="")
            self.file.writelines(line + "\n" for line in self.header)
            self.csv = csv.DictWriter(self.file, fieldnames=CSV_FIELDS)
            self.csv.writeheader()

    def write(self, row: SweepRow) -> None:
        if self.file:
            self.csv.writerow(row.csv_cells())
            self.file.flush()

    def close(self, rows: list[SweepRow]) -> None:
        if not self.file:
            return
        self.file.close()
        with atomic_path(self.path) as partial, open(partial, "w", newline="") as f:
            f.writelines(line + "\n" for line in self.header)
            writer = csv.DictWriter(f, fieldnames=CSV_FIELDS)
            writer.writeheader()
            writer.writerows(row.csv_cells() for row in rows)


def run_sweep(
    system: GearSystem,
    lengths: OrbitSettings,
    param: str,
    values: np.ndarray,
    *,
    start: str = DEFAULT_START,
    direction: str = DEFAULT_DIRECTION,
    probe: bool = False,
    jobs: int | None = None,
    csv_path: Path | None = None,
    progress: bool = True,
) -> SweepResult:
    """Sweep one model parameter.

    Parameters
    ----------
    system : GearSystem
        The other parameters and the integrator of every point.
    lengths : OrbitSettings
        Run lengths of every point.
    param : str
        One of :data:`pysim.params.MODEL_PARAMETERS`.
    values : numpy.ndarray
        Parameter values (increasing).
    start : {"zero", "continuation"}
    direction : {"forward", "backward", "both"}
        Only for continuation; zero-start sweeps are labelled "zero".
    probe : bool
        Probe each point's sensitivity to the initial conditions.
    jobs : int, optional
        Worker processes (default: all local cores).
    csv_path : Path, optional
        Stream rows here as they complete.

    Returns
    -------
    SweepResult
        ``complete`` is False if the sweep was interrupted (Ctrl-C).
    """
    if param not in MODEL_PARAMETERS:
        raise ParameterError("param", param, f"one of {', '.join(MODEL_PARAMETERS)}",
                             f"unknown parameter {param!r}; allowed: {', '.join(MODEL_PARAMETERS)}")
    if start not in START_MODES:
        raise ParameterError("start", start, f"one of {', '.join(START_MODES)}",
                             f"start = {start!r} is not allowed; choose one of {', '.join(START_MODES)}")
    if direction not in DIRECTIONS:
        raise ParameterError("direction", direction, f"one of {', '.join(DIRECTIONS)}",
                             f"direction = {direction!r} is not allowed; choose one of {', '.join(DIRECTIONS)}")
    values = [float(v) for v in values]
    for v in (values[0], values[-1]):
        system.with_value(param, v)  # refuse out-of-range values before any work starts
    result = SweepResult(param)
    header = []
    if csv_path is not None:
        settings = {"param": param, "values": [values[0], values[-1], len(values)], "base": system.params.as_dict(),
                    "solver": asdict(system.solver), "lengths": asdict(lengths), "start": start,
                    "direction": direction, "probe": probe}
        header = csv_header_lines(provenance("sweep", settings))
    writer = _Writer(csv_path, header)

    def keep(value: float, dir_name: str, point: PointResult) -> None:
        row = SweepRow.of(param, value, dir_name, point)
        result.rows.append(row)
        result.clouds[(dir_name, float(value))] = point.orbit.poincare
        writer.write(row)

    try:
        if start == "zero":
            args = [(system.with_value(param, v), lengths, 0.0, 0.0, probe) for v in values]
            for index, point in imap_points(analyse_point, args, jobs=jobs, desc=f"sweep {param}",
                                            progress=progress):
                keep(values[index], "zero", point)
        else:
            dirs = ["forward", "backward"] if direction == "both" else [direction]
            args = [(system, lengths, param, values if d == "forward" else values[::-1], probe) for d in dirs]
            for index, points in imap_points(_continuation, args, jobs=jobs, desc=f"continuation {param}",
                                             progress=progress):
                for value, point in points:
                    keep(value, dirs[index], point)
    except KeyboardInterrupt:
        result.complete = False
    finally:
        writer.close(result.sorted_rows())
    return result


#: Arrays of a clouds file.
CLOUD_ARRAYS = ("values", "directions", "labels", "lle", "offsets", "points", "meta")


def save_clouds(result: SweepResult, path: Path, system: GearSystem, lengths: OrbitSettings) -> None:
    """Write the Poincaré clouds to a self-describing ``.npz``.

    The file holds ``values`` and ``directions`` per cloud, the concatenated
    ``points`` with ``offsets`` into them, the ``labels``, the ``lle`` (NaN
    where the run had none), and ``meta`` (a JSON
    string with the swept parameter, the base parameters and the settings).
    """
    keys = sorted(result.clouds)
    by_key = {(r.direction, r.value): r for r in result.rows}
    points = [result.clouds[k] for k in keys]
    offsets = np.cumsum([0] + [len(p) for p in points])
    meta = {
        "param": result.param,
        "base": system.params.as_dict(),
        "orbit": asdict(lengths),
        "solver": asdict(system.solver),
        "complete": result.complete,
        "columns": ["X", "V"],
        "sampling": "tau = n * 2 pi / Omega after n_transient periods",
    }
    if system.stiffness is not None:  # only then: the rectangle's files stay as they were
        meta["stiffness"] = asdict(system.stiffness)
    with atomic_path(path) as partial:
        _savez(partial, keys, by_key, offsets, points, meta)


def _savez(path: Path, keys, by_key, offsets, points, meta) -> None:
    np.savez_compressed(
        path,
        values=np.array([k[1] for k in keys]),
        directions=np.array([k[0] for k in keys]),
        labels=np.array([by_key[k].label for k in keys]),
        lle=np.array([np.nan if by_key[k].lle is None else by_key[k].lle for k in keys], dtype=float),
        offsets=offsets,
        points=np.vstack(points) if points else np.empty((0, 2)),
        meta=json.dumps(meta),
    )


def load_clouds(path: Path) -> dict:
    """Read a file written by :func:`save_clouds` into plain arrays and metadata.

    Raises
    ------
    KeyError
        When an array of the format is missing (not a file of :func:`save_clouds`).
    """
    with np.load(path, allow_pickle=False) as data:
        out = {k: data[k] for k in data.files}
    missing = [k for k in CLOUD_ARRAYS if k not in out]
    if missing:
        raise KeyError(f"no {', '.join(missing)} array")
    out["meta"] = json.loads(str(out["meta"]))
    return out


def read_rows(path: Path) -> list[SweepRow]:
    """The typed rows of a sweep CSV written by :func:`run_sweep` (its ``#`` provenance lines skipped)."""
    with open(path, newline="") as f:
        return [from_text(SweepRow, cells) for cells in csv.DictReader(csv_lines(f))]
