"""Regression check: a fast, deterministic subset of the study against a golden file.

``python -m pysim regression`` (``make regression``) recomputes

* the motion label, period, impact type and LLE at fixed check points along
  both sweeps of the seed study (``Omega`` in [0.7, 1.7] at ``zeta = 0.02``;
  ``zeta`` in [0, 0.025] at ``Omega = 0.7``), each from zero initial
  conditions with the run lengths of :data:`SYSTEM`, plus five
  runs from initial conditions perturbed by 1e-9 or 1e-8 (:data:`PROBES`);
* the Poincaré cycle (as a set) at a few robustly periodic check points;
* the impact-type and motion-label percentages on a 40 x 40 grid of initial
  conditions (``Omega = 0.7``, ``zeta = 0.02``, ``X0`` in [-2, 2], ``V0`` in
  [-2, 1], :func:`pysim.studies.impactmap.impact_map` defaults)

and compares them with ``tests/golden/regression.json`` within
:data:`TOLERANCES`. The golden file is data computed by this code when it was
last accepted (``--update``), not an independent truth: a difference means the
code's results changed, which is either a bug or an intended change to be
accepted with ``--update`` (which prints what changed).

Why the probes: from zero initial conditions many points of this model pass
through a long chaotic transient, so which attractor (or which phase of a
periodic cycle) a run ends on can change with a round-off-level change of the
integrator. Two builds of the exact solver that agree with the scipy oracle
to ~1e-9 over 20 periods gave different labels at 11 of the 56 check points.
A label is therefore compared exactly only where the golden run was robust
(all probes ended on the same attractor); elsewhere a change is printed as a
note. Aperiodic labels (chaos, quasi-periodic, unresolved) count as one class,
since a chaotic window's label depends on statistics near their thresholds;
for the same reason the impact type is not compared between two aperiodic
labels: it says whether the window held a back-side impact, which a chaotic
window at Omega = 1.55 or 1.575 does in some runs and not in others (of the six
runs of Omega = 1.55, probes included, three had one). The LLE of a periodic orbit over a finite window carries a bounded
term that depends on the tangent direction at the window's start (about
``1 / (n_sample T)``), so it is compared on that scale.
"""

from __future__ import annotations

import json
import platform
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from pysim.dynamics.analysis import analyse_point, same_attractor
from pysim.params import GearParams
from pysim.runs.parallel import imap_points
from pysim.seed import IMPACT_WINDOW, OMEGA_RANGE, TABLE3, ZETA_RANGE
from pysim.studies.impactmap import IMPACT_ORBIT, impact_map
from pysim.system import GearSystem, OrbitSettings, SolverSettings

GOLDEN_NAME = "regression.json"
FORMAT = 2

#: The check points' system: seed Table 1, the exact solver, 1000 transient and
#: 512 sampled periods (chaos needs >= 512).
SYSTEM = GearSystem(GearParams(), SolverSettings())
#: Their run lengths.
LENGTHS = OrbitSettings(n_transient=1000, n_sample=512)

#: Check points of the two seed sweeps, as (parameter, value); the rest of
#: the parameters are the seed's Table 1 (zeta 0.02, Omega 0.7).
OMEGA_POINTS = tuple(round(OMEGA_RANGE[0] + 0.025 * i, 4) for i in range(41)) + (1.219, 1.442)
ZETA_POINTS = tuple(round(ZETA_RANGE[0] + 0.0025 * i, 5) for i in range(11)) + (0.001, TABLE3[1].hi)
CHECK_POINTS = tuple(("Omega", v) for v in sorted(OMEGA_POINTS)) + tuple(("zeta", v) for v in sorted(ZETA_POINTS))

#: Check points whose Poincaré cycle is compared (robustly periodic there).
POINCARE_POINTS = (("Omega", 0.7), ("Omega", 1.3), ("Omega", 1.7), ("zeta", 0.02), ("zeta", 0.025))

#: Initial-condition perturbations (dX0, dV0) that probe each check point's robustness.
PROBES = ((1e-9, 0.0), (-1e-9, 0.0), (0.0, 1e-9), (0.0, -1e-9), (1e-8, 0.0))

#: Labels without a period: which of them a chaotic window gets depends on
#: statistics near their thresholds, so they are compared as one class.
APERIODIC = ("chaos", "quasi-periodic", "unresolved")

#: Grid of initial conditions for the impact percentages: the seed's window, coarser.
GRID = {"Omega": IMPACT_WINDOW.Omega, "zeta": IMPACT_WINDOW.zeta, "x_range": IMPACT_WINDOW.x_range,
        "v_range": IMPACT_WINDOW.v_range, "shape": (40, 40)}

#: Allowed differences. Labels, periods and impact types must match exactly.
TOLERANCES = {
    "poincare_abs": 1e-6,          # Poincaré cycle coordinates, absolute
    "lle_periodic_log_growth": 4.0,  # periodic LLE: |diff| * n_sample * T (direction term, measured <= 0.9)
    "percent_points": 0.5,         # grid percentages, percentage points (one cell is 0.0625)
}


def key(param: str, value: float) -> str:
    """Name of a check point, e.g. ``'Omega=1.219'``."""
    return f"{param}={value:g}"


def settings() -> dict:
    """The settings the golden data were computed with (commit independent)."""
    return {
        "check_points": {"zero initial conditions": True, "orbit": asdict(LENGTHS),
                         "solver": asdict(SYSTEM.solver), "base": SYSTEM.params.as_dict()},
        "grid": {**{k: list(v) if isinstance(v, tuple) else v for k, v in GRID.items()},
                 "orbit": "impact_map defaults", "solver": "impact_map defaults"},
    }


# ---------------------------------------------------------------- compute
def _check_point(system: GearSystem, lengths: OrbitSettings, param: str, value: float) -> dict:
    """One check point from zero initial conditions and from each of :data:`PROBES`."""
    system = system.with_value(param, value)
    runs = [analyse_point(system, lengths, dx, dv) for dx, dv in ((0.0, 0.0),) + PROBES]
    point = runs[0]
    robust = all(same_attractor(point.orbit, other.orbit, point.motion, other.motion) for other in runs[1:])
    n = point.motion.period
    cycle = sorted(map(tuple, point.orbit.poincare[-n:].tolist())) if n else None
    return {
        "param": param,
        "value": value,
        "label": point.label,
        "period": n,
        "impact": point.impact,
        "lle": float(point.orbit.lle),
        "robust": robust,
        "probe_labels": [other.label for other in runs[1:]],
        "cycle": [[float(x), float(v)] for x, v in cycle] if cycle else None,
    }


def compute_current(jobs: int | None = None, progress: bool | None = None) -> dict:
    """Recompute the regression subset (deterministic; ~10-20 s on 2 cores)."""
    if progress is None:
        progress = sys.stderr.isatty()
    t0 = time.perf_counter()
    rows: dict[str, dict] = {}
    tasks = [(SYSTEM, LENGTHS, param, value) for param, value in CHECK_POINTS]
    for index, row in imap_points(_check_point, tasks, jobs=jobs, desc="check points", progress=progress):
        rows[key(*CHECK_POINTS[index])] = row
    labels = {}
    for param, value in CHECK_POINTS:
        row = rows[key(param, value)]
        labels[key(param, value)] = {k: row[k] for k in ("param", "value", "label", "period", "impact", "lle",
                                                         "robust", "probe_labels")}
    poincare = {key(p, v): rows[key(p, v)]["cycle"] for p, v in POINCARE_POINTS}
    grid_system = GearSystem(GearParams(zeta=GRID["zeta"], Omega=GRID["Omega"]), SYSTEM.solver)
    m = impact_map(grid_system, IMPACT_ORBIT, GRID["x_range"], GRID["v_range"], GRID["shape"], jobs=jobs, progress=progress)
    if not m.complete:
        raise KeyboardInterrupt
    cells = m.labels.size
    names, counts = np.unique(m.labels, return_counts=True)
    return {
        "labels": labels,
        "poincare": poincare,
        "impact_percentages": {t: round(p, 6) for t, p in m.percentages().items()},
        "label_percentages": {str(n): round(100.0 * int(c) / cells, 6) for n, c in zip(names, counts)},
        "seconds": round(time.perf_counter() - t0, 1),
    }


# ---------------------------------------------------------------- compare
def _fmt(value) -> str:
    if value is None:
        return "none"
    if isinstance(value, float):
        return f"{value:.12g}"
    return str(value)


def _compare_labels(golden: dict, current: dict, notes: list[str]) -> list[str]:
    out = []
    for name in golden:
        if name not in current:
            out.append(f"labels {name}: in golden, not computed now")
            continue
        g, c = golden[name], current[name]
        changed = [f for f in ("label", "period", "impact") if g.get(f) != c.get(f)]
        lines = [f"labels {name}: {f} golden {_fmt(g.get(f))}, now {_fmt(c.get(f))}" for f in changed]
        if not g.get("robust", True):
            notes.extend(f"{line} (not robust in golden: not compared)" for line in lines)
            continue
        if g.get("label") in APERIODIC and c.get("label") in APERIODIC and set(changed) <= {"label", "impact"}:
            notes.extend(f"{line} (both aperiodic: not compared)" for line in lines)
            continue
        out.extend(lines)
        if g.get("period") and not changed:
            growth = abs(c["lle"] - g["lle"]) * LENGTHS.n_sample * SYSTEM.with_value(g["param"], g["value"]).period
            tol = TOLERANCES["lle_periodic_log_growth"]
            if not growth <= tol:
                out.append(f"labels {name}: lle golden {_fmt(g['lle'])}, now {_fmt(c['lle'])} "
                           f"(|diff| n T = {growth:.3g} > {tol:g})")
    out.extend(f"labels {name}: new check point (now {current[name].get('label')}), not in golden"
               for name in current if name not in golden)
    return out


def _compare_poincare(golden: dict, current: dict) -> list[str]:
    out = []
    tol = TOLERANCES["poincare_abs"]
    for name in golden:
        g, c = golden[name], current.get(name)
        if c is None or g is None or len(c) != len(g):
            size = lambda p: "no cycle" if p is None else f"{len(p)} points"  # noqa: E731
            out.append(f"poincare {name}: golden {size(g)}, now {'not computed' if name not in current else size(c)}")
            continue
        for i, (gp, cp) in enumerate(zip(g, c)):
            for axis, gv, cv in zip(("X", "V"), gp, cp):
                diff = abs(cv - gv)
                if not diff <= tol:
                    out.append(f"poincare {name}: cycle point {i} {axis} golden {gv:.12f}, now {cv:.12f} "
                               f"(|diff| {diff:.2g} > {tol:g})")
    out.extend(f"poincare {name}: new point, not in golden" for name in current if name not in golden)
    return out


def _compare_percentages(what: str, golden: dict, current: dict) -> list[str]:
    out = []
    tol = TOLERANCES["percent_points"]
    for name in sorted(set(golden) | set(current)):
        g, c = golden.get(name, 0.0), current.get(name, 0.0)
        diff = abs(c - g)
        if not diff <= tol:
            out.append(f"{what} {name}: golden {g:.4g} %, now {c:.4g} % (|diff| {diff:.3g} > {tol:g} percentage points)")
    return out


def compare(golden: dict, current: dict, notes: list[str] | None = None) -> list[str]:
    """Differences between a golden record and a current one, one readable line each.

    At check points that were robust in the golden run (the probes ended on
    the same attractor) labels, periods and impact types must match exactly
    (between aperiodic labels neither the label nor the impact type) and a
    periodic LLE within its finite-time direction term; elsewhere label
    changes are appended to ``notes`` instead. Poincaré cycles (as sets)
    and grid percentages must agree within :data:`TOLERANCES`. An empty list
    means no regression.
    """
    notes = [] if notes is None else notes
    if "format" in golden and "format" in current and golden["format"] != current["format"]:
        return [f"format: golden file format {golden['format']}, now {current['format']} (not comparable; "
                "rewrite it with --update)"]
    out = []
    g_settings, c_settings = golden.get("settings"), current.get("settings")
    c_settings = json.loads(json.dumps(c_settings))  # tuples as lists, as read from the file
    if g_settings is not None and c_settings is not None and g_settings != c_settings:
        out.append("settings: the golden file was computed with other settings "
                   f"(golden {json.dumps(g_settings, sort_keys=True)}, now {json.dumps(c_settings, sort_keys=True)})")
    out += _compare_labels(golden.get("labels", {}), current.get("labels", {}), notes)
    out += _compare_poincare(golden.get("poincare", {}), current.get("poincare", {}))
    out += _compare_percentages("impact %", golden.get("impact_percentages", {}), current.get("impact_percentages", {}))
    out += _compare_percentages("grid label %", golden.get("label_percentages", {}),
                                current.get("label_percentages", {}))
    return out


# ---------------------------------------------------------------- run
def golden_record(current: dict) -> dict:
    """The golden file's content: header, settings and the computed data."""
    return {
        "about": ("Regression golden of pysim: data computed by this code (python -m pysim regression --update), "
                  "not an independent reference. `python -m pysim regression` recomputes it and fails on any "
                  "change beyond the tolerances; labels, periods and impact types must match exactly."),
        "format": FORMAT,
        "settings": settings(),
        "tolerances": TOLERANCES,
        "generated_with": {"python": sys.version.split()[0], "numpy": np.__version__, "machine": platform.machine()},
        **{k: current[k] for k in ("labels", "poincare", "impact_percentages", "label_percentages")},
    }


def load_golden(golden_dir: Path) -> dict | None:
    path = Path(golden_dir) / GOLDEN_NAME
    if not path.is_file():
        return None
    with open(path) as f:
        return json.load(f)


def _print_list(header: str, lines: list[str]) -> None:
    print(header)
    for line in lines:
        print(f"  {line}")


def run_regression(update: bool, golden_dir: Path, jobs: int | None = None) -> int:
    """Recompute the subset and compare with (or, with ``update``, rewrite) the golden file.

    Returns
    -------
    int
        0 when nothing changed (or the golden file was updated), 1 on a
        regression or a missing golden file.
    """
    golden_dir = Path(golden_dir)
    path = golden_dir / GOLDEN_NAME
    golden = load_golden(golden_dir)
    if golden is None and not update:  # told before minutes of computing, not after
        print(f"regression: no golden file at {path}; create it with `python -m pysim regression --update`",
              file=sys.stderr)
        return 1
    current = compute_current(jobs)
    record = golden_record(current)
    n_labels, n_points = len(record["labels"]), len(record["poincare"])
    n_robust = sum(1 for r in record["labels"].values() if r.get("robust"))
    summary = (f"{n_labels} check-point labels ({n_robust} robust), {n_points} Poincaré cycles, impact % on a "
               f"{GRID['shape'][0]}x{GRID['shape'][1]} grid ({current.get('seconds', '?')} s)")
    if update:
        golden_dir.mkdir(parents=True, exist_ok=True)
        notes: list[str] = []
        changes = compare(golden, record, notes) + notes if golden is not None else None
        with open(path, "w") as f:
            json.dump(record, f, indent=1)
            f.write("\n")
        if changes is None:
            print(f"created {path}: {summary}")
        elif changes:
            _print_list(f"updated {path}; {len(changes)} change(s):", changes)
        else:
            print(f"rewrote {path}: no change beyond the tolerances ({summary})")
        return 0
    notes: list[str] = []
    diffs = compare(golden, record, notes)
    for line in notes:
        print(f"note: {line}")
    if diffs:
        _print_list(f"REGRESSION: {len(diffs)} difference(s) from {path} (golden vs now):", diffs)
        print("if the change is intended, accept it with `python -m pysim regression --update`")
        return 1
    print(f"regression OK: {summary} match {path}")
    return 0
