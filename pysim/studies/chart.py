"""Two-parameter charts: the motion of the gear pair over a plane of parameters.

Every cell of an ``(x, y)`` grid of two model parameters is analysed
(:func:`pysim.dynamics.analysis.analyse_point`) either from zero initial conditions
(``start="zero"``, cells independent) or by continuation along each row
(``start="continuation"``: a row's first cell starts from zero, each next
cell from its left neighbour's final state; rows independent).

The chart is a NetCDF-4 file that xarray reads directly
(``xarray.open_dataset``): dimensions and coordinates named after the two
parameters (``y`` first), and per cell the motion type and period, the
largest Lyapunov exponent, the 0-1 test's K, the impact type, the extremes of
X and the sensitivity flag. The file is written as cells arrive: at every
sync (every :data:`SYNC_SECONDS`) the rows completed since the last one, so
only the rows in progress and the cells of the last few seconds are held in
memory; cells not yet computed hold the variables' fill values. Categorical variables are integer
codes described by CF ``flag_values`` / ``flag_meanings`` attributes.
"""

from __future__ import annotations

import itertools
import json
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from pysim.dynamics.analysis import analyse_point, continue_along
from pysim.dynamics.classify import MOTION_TYPES, UNBOUNDED
from pysim.dynamics.impact import IMPACT_TYPES
from pysim.dynamics.label_check import ShootingCheck, check_label, near_repeat
from pysim.dynamics.periodic_orbit import PeriodicOrbit
from pysim.dynamics.shooting import ShootingError, refine_orbit
from pysim.params import MODEL_PARAMETERS, PARAMETER_LONG_NAMES, PARAMETER_UNITS, ParameterError
from pysim.runs.parallel import imap_points
from pysim.runs.provenance import history_line, provenance, source_text
from pysim.runs.resumable import run_identity
from pysim.studies.sweep import START_MODES, sweep_values
from pysim.system import GearSystem, OrbitSettings

#: The CF version chart files follow.
CF_CONVENTIONS = "CF-1.10"
#: Seconds between syncs of the chart file while cells arrive.
SYNC_SECONDS = 2.0

#: Fill values: cells not computed (yet).
_INT_FILL = -1
_FLOAT_FILL = np.nan


class CellRecord(NamedTuple):
    """What a chart keeps of one analysed cell (and the state continuation goes on from)."""

    motion: int
    period: int
    lle: float
    k01: float
    impact: int
    x_min: float
    x_max: float
    sensitive: int
    x_final: float
    v_final: float
    brute_motion: int = _INT_FILL
    brute_period: int = _INT_FILL
    label_check: int = 0
    refined_period: int = 0
    refined_stability: int = _INT_FILL
    mu1_re: float = _FLOAT_FILL
    mu1_im: float = _FLOAT_FILL
    mu2_re: float = _FLOAT_FILL
    mu2_im: float = _FLOAT_FILL


#: What Newton shooting made of a cell's brute-force label (variable ``label_check``).
LABEL_CHECKS = ("not_checked", "confirmed", "corrected", "not_confirmed")
#: Stabilities of a refined orbit (variable ``refined_stability``).
STABILITIES = ("stable", "unstable", "neutral")


#: Chart variables: name -> (netCDF type, fill value, attributes).
VARIABLES = {
    "motion": ("i1", _INT_FILL, {"long_name": "motion type",
                                 "flag_values": np.arange(len(MOTION_TYPES), dtype="i1"),
                                 "flag_meanings": " ".join(m.replace("-", "_") for m in MOTION_TYPES)}),
    "period": ("i2", _INT_FILL, {"long_name": "period in excitation periods (0: not periodic)", "units": "1"}),
    "lle": ("f8", _FLOAT_FILL, {"long_name": "largest Lyapunov exponent per unit of dimensionless time tau "
                                             "(multiply by 2 pi / Omega for the exponent per excitation period)",
                                "units": "1"}),
    "k01": ("f8", _FLOAT_FILL, {"long_name": "0-1 test K (NaN where a period was found)", "units": "1"}),
    "impact": ("i1", _INT_FILL, {"long_name": "impact type", "flag_values": np.arange(len(IMPACT_TYPES), dtype="i1"),
                                 "flag_meanings": " ".join(t.replace("-", "_") for t in IMPACT_TYPES)}),
    "x_min": ("f8", _FLOAT_FILL, {"long_name": "minimum of the dynamic transmission error X (over the half "
                                               "backlash) over the sampled window", "units": "1"}),
    "x_max": ("f8", _FLOAT_FILL, {"long_name": "maximum of the dynamic transmission error X (over the half "
                                               "backlash) over the sampled window", "units": "1"}),
    "sensitive": ("i1", _INT_FILL, {"long_name": "another attractor from perturbed initial conditions",
                                    "flag_values": np.array([0, 1, 2], dtype="i1"),
                                    "flag_meanings": "no yes not_probed"}),
    "brute_motion": ("i1", _INT_FILL, {"long_name": "motion type of the brute-force run before the shooting check",
                                       "flag_values": np.arange(len(MOTION_TYPES), dtype="i1"),
                                       "flag_meanings": " ".join(m.replace("-", "_") for m in MOTION_TYPES)}),
    "brute_period": ("i2", _INT_FILL, {"long_name": "period of the brute-force run before the shooting check "
                                                    "(0: not periodic)", "units": "1"}),
    "label_check": ("i1", _INT_FILL, {"long_name": "Newton shooting from the run's last Poincare point: "
                                                   "the label confirmed, corrected to the refined orbit, or not",
                                      "flag_values": np.arange(len(LABEL_CHECKS), dtype="i1"),
                                      "flag_meanings": " ".join(LABEL_CHECKS)}),
    "refined_period": ("i2", _INT_FILL, {"long_name": "minimal period of the orbit refined by Newton shooting "
                                                      "(0: none refined)", "units": "1"}),
    "refined_stability": ("i1", _INT_FILL, {"long_name": "stability of the refined orbit",
                                            "flag_values": np.arange(len(STABILITIES), dtype="i1"),
                                            "flag_meanings": " ".join(STABILITIES)}),
    **{f"mu{k}_{part}": ("f8", _FLOAT_FILL, {"long_name": f"{'real' if part == 're' else 'imaginary'} part of "
                                                          f"Floquet multiplier {k} of the refined orbit (largest "
                                                          "modulus first, over its minimal period)", "units": "1"})
       for k in (1, 2) for part in ("re", "im")},
}


@dataclass(frozen=True)
class Axis:
    """One chart axis: a model parameter over an inclusive range.

    Raises
    ------
    ParameterError
        On an unknown parameter, an empty or reversed range or a count < 2.
    """

    name: str
    lo: float
    hi: float
    n: int

    def __post_init__(self) -> None:
        if self.name not in MODEL_PARAMETERS:
            raise ParameterError("parameter", self.name, f"one of {', '.join(MODEL_PARAMETERS)}",
                                 f"{self.name!r} is not a model parameter; allowed: {', '.join(MODEL_PARAMETERS)}")
        if not (isinstance(self.n, (int, np.integer)) and self.n >= 2):
            raise ParameterError("n", self.n, "a whole number >= 2",
                                 f"{self.n!r} cells along {self.name} is not allowed: a whole number >= 2")
        sweep_values(self.lo, self.hi, self.n)

    @property
    def values(self) -> np.ndarray:
        return sweep_values(self.lo, self.hi, self.n)


@dataclass(frozen=True)
class ChartSpec:
    """The grid and how each cell starts.

    Attributes
    ----------
    x, y : Axis
        Two different model parameters.
    start : {"zero", "continuation"}
        Zero initial conditions per cell, or continuation along each row (increasing x).
    probe : bool
        Probe each cell's sensitivity to the initial conditions (twice the cost).
    """

    x: Axis
    y: Axis
    start: str = START_MODES[0]
    probe: bool = False

    def __post_init__(self) -> None:
        if self.x.name == self.y.name:
            raise ParameterError("y", self.y.name, f"a parameter other than {self.x.name!r}",
                                 f"--x and --y are both {self.x.name!r}: a chart needs two different parameters")
        if self.start not in START_MODES:
            raise ParameterError("start", self.start, f"one of {', '.join(START_MODES)}",
                                 f"start = {self.start!r} is not allowed; choose one of {', '.join(START_MODES)}")

    def check(self, system: GearSystem) -> None:
        """Refuse, before any work, corner values the model does not accept."""
        for x in (self.x.lo, self.x.hi):
            for y in (self.y.lo, self.y.hi):
                system.with_value(self.x.name, x).with_value(self.y.name, y)


def _shooting_check(system: GearSystem, point) -> tuple[ShootingCheck | None, PeriodicOrbit | None]:
    """Newton from the run's last Poincaré point for a ``P<n>`` label or an ``unresolved`` near-repeat, and
    the orbit over its minimal period when it is the run's attractor."""
    motion, poincare = point.motion, point.orbit.poincare
    if point.impact == UNBOUNDED or len(poincare) < 2:
        return None, None
    period = motion.period if motion.label.startswith("P") else (
        near_repeat(poincare) if motion.label == "unresolved" else None)
    if not period:
        return None, None
    check = check_label(system, poincare, period)
    orbit = check.attractor
    if orbit is not None and orbit.minimal_period < orbit.period:
        # the multipliers of the orbit over its own period, not over a multiple of it
        try:
            orbit = refine_orbit(system, orbit.points[0], orbit.minimal_period)
        except ShootingError:
            pass
    return check, orbit if orbit is not None else check.orbit


def _record(point, x_final: float, v_final: float, system: GearSystem) -> CellRecord:
    motion = point.motion
    kind = "periodic" if motion.period else motion.label if motion.label in MOTION_TYPES else "unresolved"
    brute_motion, brute_period = MOTION_TYPES.index(kind), int(motion.period or 0)
    motion_code, period = brute_motion, brute_period
    check, orbit = _shooting_check(system, point)
    refined = {}
    if check is None:
        refined["label_check"] = LABEL_CHECKS.index("not_checked")
    elif check.attractor is None:
        refined["label_check"] = LABEL_CHECKS.index("not_confirmed")
    else:
        motion_code, period = MOTION_TYPES.index("periodic"), check.attractor.minimal_period
        same = (motion_code, period) == (brute_motion, brute_period)
        refined["label_check"] = LABEL_CHECKS.index("confirmed" if same else "corrected")
    if orbit is not None:
        mu = orbit.multipliers
        refined.update(refined_period=orbit.minimal_period, refined_stability=STABILITIES.index(orbit.stability),
                       mu1_re=float(mu[0].real), mu1_im=float(mu[0].imag), mu2_re=float(mu[1].real),
                       mu2_im=float(mu[1].imag))
    return CellRecord(
        motion=motion_code, period=period, brute_motion=brute_motion, brute_period=brute_period, **refined,
        lle=np.nan if point.orbit.lle is None else float(point.orbit.lle),
        k01=np.nan if motion.k01 is None else float(motion.k01),
        impact=IMPACT_TYPES.index(point.impact), x_min=float(point.orbit.x_min), x_max=float(point.orbit.x_max),
        sensitive=2 if point.sensitive is None else int(point.sensitive), x_final=x_final, v_final=v_final)


def chart_cell(system: GearSystem, lengths: OrbitSettings, x_name: str, x: float, y_name: str, y: float,
               probe: bool) -> CellRecord:
    """One cell from zero initial conditions, run for ``lengths``."""
    at = system.with_value(x_name, x).with_value(y_name, y)
    point = analyse_point(at, lengths, probe=probe)
    return _record(point, *point.orbit.final_state, at)


def chart_row(system: GearSystem, lengths: OrbitSettings, x_name: str, xs: tuple[float, ...], y_name: str,
              y: float, probe: bool) -> list[CellRecord]:
    """One row by continuation in increasing x, the first cell from zero initial conditions."""
    row = system.with_value(y_name, y)
    points = continue_along(row, lengths, x_name, xs, probe)
    return [_record(point, *point.orbit.final_state, row.with_value(x_name, x)) for point, x in zip(points, xs)]


class _Tasks(Sequence):
    """The chart's tasks, made on demand (a 10^6-cell grid is never listed)."""

    def __init__(self, system: GearSystem, lengths: OrbitSettings, spec: ChartSpec) -> None:
        self.system, self.lengths, self.spec = system, lengths, spec
        self.xs, self.ys = spec.x.values, spec.y.values
        self.rows = spec.start == "continuation"

    def __len__(self) -> int:
        return len(self.ys) if self.rows else len(self.ys) * len(self.xs)

    def __getitem__(self, k: int) -> tuple:
        s = self.spec
        if self.rows:
            return (self.system, self.lengths, s.x.name, tuple(float(v) for v in self.xs), s.y.name,
                    float(self.ys[k]), s.probe)
        j, i = divmod(k, len(self.xs))
        return (self.system, self.lengths, s.x.name, float(self.xs[i]), s.y.name, float(self.ys[j]), s.probe)


def chart_settings(system: GearSystem, lengths: OrbitSettings, spec: ChartSpec) -> dict:
    """The chart's run identity (:func:`pysim.runs.resumable.run_identity`): everything that determines its
    values, recorded alike by its point store and its NetCDF file."""
    return run_identity("chart", {**system.params.as_dict(), **asdict(system.solver), **asdict(lengths),
                                  "x": asdict(spec.x), "y": asdict(spec.y), "start": spec.start, "probe": spec.probe})


class _ChartFile:
    """The NetCDF file, created with every cell at its fill value and filled row by row.

    Cells arrive in any order; the rows whose cells are all in are written at
    the next sync, each run of consecutive rows as one slab per variable,
    because a netCDF call costs more than the client's work on a whole row (a
    call per cell would cost more than the client can afford). Rows still open
    when the run stops are written with fill values in their missing cells.
    """

    def __init__(self, path: Path, system: GearSystem, lengths: OrbitSettings, spec: ChartSpec) -> None:
        import netCDF4

        path.parent.mkdir(parents=True, exist_ok=True)
        # a new file, not the old one overwritten: worker processes of a killed run may still hold its HDF5 lock
        path.unlink(missing_ok=True)
        self.nx = spec.x.n
        self.ds = netCDF4.Dataset(path, "w", format="NETCDF4")
        ds = self.ds
        for axis in (spec.y, spec.x):
            ds.createDimension(axis.name, axis.n)
            coord = ds.createVariable(axis.name, "f8", (axis.name,))
            coord[:] = axis.values
            coord.long_name = PARAMETER_LONG_NAMES[axis.name]
            coord.units = PARAMETER_UNITS[axis.name]
        self.vars = {}
        for name, (kind, fill, attrs) in VARIABLES.items():
            var = ds.createVariable(name, kind, (spec.y.name, spec.x.name), fill_value=fill)
            var.setncatts(attrs)
            self.vars[name] = var
        settings = chart_settings(system, lengths, spec)
        record = provenance("chart", settings)
        ds.Conventions = CF_CONVENTIONS
        ds.title = f"gear-pair chart over ({spec.x.name}, {spec.y.name})"
        ds.institution = "spur-gear nonlinear dynamics project (pysim)"
        ds.source = source_text(record)
        ds.history = history_line(record)
        ds.references = "seed study: shared/seeds/000_2388099c6c0cf04b.txt; README.md of the pysim checkout"
        ds.comment = ("each cell is a brute-force run from the start given by 'start'; P<n> and near-repeating "
                      "unresolved labels are checked by Newton shooting (variables label_check, brute_motion, "
                      "brute_period, refined_period, refined_stability, mu*)")
        ds.provenance = json.dumps(record, sort_keys=True)
        ds.start = spec.start
        ds.settings = json.dumps(settings, sort_keys=True)
        ds.complete = 0
        self.open_rows: dict[int, tuple[list[CellRecord | None], list[int]]] = {}
        self.complete_rows: list[int] = []
        self.last_sync = time.monotonic()

    def write(self, j: int, i: int, records: list[CellRecord]) -> None:
        """Cells ``(j, i), (j, i + 1), ...`` of row ``j``."""
        # the records are kept as they come and made into the row's arrays once it is written: a numpy
        # assignment per variable and cell cost more than the rest of the client's work on a cell
        if j not in self.open_rows:
            self.open_rows[j] = ([None] * self.nx, [0])
        cells, filled = self.open_rows[j]
        cells[i:i + len(records)] = records
        filled[0] += len(records)
        if filled[0] == self.nx:
            self.complete_rows.append(j)
        if time.monotonic() - self.last_sync > SYNC_SECONDS:
            self._write_rows(sorted(self.complete_rows))
            self.complete_rows.clear()
            self.ds.sync()
            self.last_sync = time.monotonic()

    def _write_rows(self, rows: list[int]) -> None:
        """Rows ``rows`` (increasing), each run of consecutive ones in one slab per variable."""
        for _, pairs in itertools.groupby(enumerate(rows), key=lambda pair: pair[1] - pair[0]):
            run = [j for _, j in pairs]
            cells = [cell for j in run for cell in self.open_rows.pop(j)[0]]
            for name, (kind, fill, _) in VARIABLES.items():
                column = CellRecord._fields.index(name)
                values = np.array([fill if cell is None else cell[column] for cell in cells], dtype=kind)
                self.vars[name][run[0]:run[-1] + 1, :] = values.reshape(len(run), self.nx)

    def close(self, complete: bool) -> None:
        self._write_rows(sorted(self.open_rows))
        self.ds.complete = int(complete)
        self.ds.close()


@dataclass
class ChartResult:
    """Outcome of :func:`run_chart`: the file, whether every cell is in it, and cells per motion type."""

    path: Path
    complete: bool
    cells: int
    counts: dict


def run_chart(system: GearSystem, lengths: OrbitSettings, spec: ChartSpec, path: Path,
              progress: bool = True) -> ChartResult:
    """Compute every cell of ``spec``, each run for ``lengths``, and write the chart to ``path`` as cells arrive.

    Runs on the active engine and resumes from the active store
    (:mod:`pysim.runs.engines`, :mod:`pysim.runs.store`). Ctrl-C stops it with the
    finished cells in the file (``complete = 0``).
    """
    spec.check(system)
    tasks = _Tasks(system, lengths, spec)
    file = _ChartFile(path, system, lengths, spec)
    counts = dict.fromkeys(MOTION_TYPES, 0)
    cells = 0
    complete = False
    func = chart_row if tasks.rows else chart_cell
    try:
        for k, value in imap_points(func, tasks, desc=f"chart {spec.x.name} x {spec.y.name}", progress=progress):
            records = value if tasks.rows else [value]
            j, i = (k, 0) if tasks.rows else divmod(k, spec.x.n)
            file.write(j, i, records)
            for r in records:
                counts[MOTION_TYPES[r.motion]] += 1
            cells += len(records)
        complete = True
    except KeyboardInterrupt:
        pass
    finally:
        file.close(complete)
    return ChartResult(path, complete, cells, counts)
