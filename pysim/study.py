"""The seed study end to end: sweeps, boundaries, impact map, panels, readings.

``reproduce`` computes everything into ``results/study.json`` and the
figures, then :mod:`pysim.report` turns that data into ``REPORT.md``. The
literal model (the FMU's defaults) is the headline; the alternative readings
of the seed's model are run on coarser grids to show which rows they change.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from . import plots
from .analysis import analyse_point
from .impactmap import IMPACT_ORBIT, impact_map
from .orbit import OrbitSettings, integrate_orbit
from .parallel import default_jobs, imap_points
from .params import GearParams
from .report import row_agreement, rows_in, write_report
from .seed import IMPACT_WINDOW, OMEGA_RANGE, STUDY_POINTS, TABLE2, TABLE2_ZETA, TABLE3, TABLE3_OMEGA, ZETA_RANGE
from .session import SolverSettings
from .sweep import run_sweep, save_clouds
from .system import GearSystem

#: The seed's Table 1 parameters, exact solver.
SEED_SYSTEM = GearSystem()
#: Samples per period and periods of the study points' dense histories: 120
#: periods hold a whole number of cycles of every period up to 6 and of 8, so
#: the spectral lines at n Omega / m fall on FFT bins.
PANEL_DENSE_PER_PERIOD = 64
PANEL_PERIODS = 120
#: Largest impact grid side of the closest reading's rerun (a cost bound).
CLOSEST_IMPACT_CELLS = 40


@dataclass(frozen=True)
class StudyConfig:
    """Resolution of the study (the seed's settings unless ``quick``)."""

    omega_step: float = 0.001
    zeta_step: float = 0.0001
    impact_shape: tuple = IMPACT_WINDOW.shape
    orbit: OrbitSettings = OrbitSettings()
    impact_orbit: OrbitSettings = IMPACT_ORBIT
    reading_omega_step: float = 0.01
    reading_zeta_step: float = 0.001
    probe: bool = True

    @classmethod
    def quick(cls) -> "StudyConfig":
        """Coarse grids and shorter runs: a smoke run of the whole pipeline, not the study."""
        return cls(omega_step=0.02, zeta_step=0.001, impact_shape=(12, 12), reading_omega_step=0.05,
                   reading_zeta_step=0.005, orbit=OrbitSettings(n_transient=500, n_sample=256))

    def system(self, params: GearParams) -> GearSystem:
        """The exact-solver system of a sweep point with this study's run lengths."""
        return replace(SEED_SYSTEM, params=params, orbit=self.orbit)

    def impact_system(self, params: GearParams) -> GearSystem:
        """The system of one initial condition of an impact map."""
        return replace(SEED_SYSTEM, params=params, orbit=self.impact_orbit)


def grid(lo: float, hi: float, step: float) -> np.ndarray:
    """Inclusive grid with values rounded to the step's decimals (no drift)."""
    n = int(round((hi - lo) / step))
    decimals = max(0, -int(math.floor(math.log10(step))) + 2)
    return np.round(lo + step * np.arange(n + 1), decimals)


# ------------------------------------------------------------ boundaries
def bisect_boundary(system: GearSystem, param: str, lo: float, hi: float, label_lo: str, label_hi: str,
                    tol: float) -> dict:
    """Locate where the label changes from ``label_lo`` to ``label_hi`` in ``[lo, hi]`` to ``tol``.

    Stops early, and says so, when the midpoint carries a third label.
    """
    third = None
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        label = analyse_point(system.with_value(param, mid)).label
        if label == label_lo:
            lo = mid
        elif label == label_hi:
            hi = mid
        else:
            third = {"value": mid, "label": label}
            break
    return {"lo": lo, "hi": hi, "at": 0.5 * (lo + hi), "from": label_lo, "to": label_hi, "third": third}


def segment(values: list[float], labels: list[str], min_run: int = 3) -> list[dict]:
    """Runs of equal labels along a sweep; runs shorter than ``min_run`` merge into 'mixed' segments."""
    runs = []
    for v, lab in zip(values, labels):
        if runs and runs[-1]["label"] == lab:
            runs[-1]["values"].append(v)
        else:
            runs.append({"label": lab, "values": [v]})
    out: list[dict] = []
    for run in runs:
        stable = len(run["values"]) >= min_run
        if not stable and out and out[-1]["label"] == "mixed":
            out[-1]["values"] += run["values"]
            out[-1]["labels"].add(run["label"])
        elif stable:
            out.append({"label": run["label"], "values": run["values"], "labels": {run["label"]}})
        else:
            out.append({"label": "mixed", "values": run["values"], "labels": {run["label"]}})
    return [{"label": s["label"], "lo": s["values"][0], "hi": s["values"][-1], "n": len(s["values"]),
             "labels": sorted(s["labels"])} for s in out]


def boundary_tasks(system: GearSystem, param: str, values: list[float], labels: list[str],
                   tol: float) -> list[tuple]:
    """Bisection tasks for the edges of the stable segments."""
    segs = segment(values, labels)
    tasks = []
    for left, right in zip(segs, segs[1:]):
        if left["label"] == "mixed" and right["label"] == "mixed":
            continue
        i = values.index(left["hi"])
        tasks.append((system, param, values[i], values[i + 1], labels[i], labels[i + 1], tol))
    return tasks


# ------------------------------------------------------------ pieces
def _sweep(param: str, values: np.ndarray, system: GearSystem, probe: bool, out: Path, jobs: int | None,
           tag: str) -> dict:
    result = run_sweep(system, param, values, probe=probe, jobs=jobs, csv_path=out / f"{tag}_sweep.csv")
    save_clouds(result, out / f"{tag}_poincare.npz", system)
    rows = [asdict(r) for r in result.sorted_rows()]
    vals = [r["value"] for r in rows]
    labs = [r["label"] for r in rows]
    tol = min(1e-4, float(values[1] - values[0]) / 8) if len(values) > 1 else 1e-4
    tasks = boundary_tasks(system, param, vals, labs, tol)
    boundaries = [b for _, b in sorted(imap_points(bisect_boundary, tasks, jobs=jobs, desc=f"{param} boundaries"),
                                       key=lambda item: item[0])]
    return {"param": param, "rows": rows, "segments": segment(vals, labs), "boundaries": boundaries,
            "tolerance": tol, "complete": result.complete,
            "clouds": {f"{d}:{v}": c.tolist() for (d, v), c in result.clouds.items()}}


def _bifurcation_figure(sweep: dict, path: Path, title: str) -> None:
    rows = sweep["rows"]
    clouds = [np.array(sweep["clouds"][f"{r['direction']}:{r['value']}"]) for r in rows]
    plots.bifurcation(np.array([r["value"] for r in rows]), clouds, [r["label"] for r in rows],
                      np.array([r["lle"] for r in rows]), sweep["param"], path, title)


def _study_point(system: GearSystem, param: str, value: float) -> dict:
    """One of the seed's study points: both solvers, the probe and the panel's dense history."""
    system = system.with_value(param, value)
    exact = analyse_point(system, probe=True)
    cvode = analyse_point(replace(system, solver=SolverSettings("cvode")))
    dense = integrate_orbit(replace(system, orbit=OrbitSettings(system.orbit.n_transient, PANEL_PERIODS,
                                                                PANEL_DENSE_PER_PERIOD)))
    return {"param": param, "value": value, "exact": asdict(exact.record()), "cvode": asdict(cvode.record()),
            "dense": {"t": dense.t.tolist(), "x": dense.x.tolist(), "v": dense.v.tolist(),
                      "poincare": dense.poincare.tolist()}}


def readings(cfg: StudyConfig) -> list[dict]:
    """Alternative readings of the seed's model, each a change of parameters or method."""
    a, b, eps = SEED_SYSTEM.params.a, SEED_SYSTEM.params.b, SEED_SYSTEM.params.eps
    mean_k = (eps - 1) * (1 + a) + (2 - eps) * (1 - b)
    longer = OrbitSettings(n_transient=4 * cfg.orbit.n_transient, n_sample=cfg.orbit.n_sample)
    return [
        {"name": "literal", "text": "the seed's equations as written (the FMU defaults)", "change": {}},
        {"name": "stiffness phase", "text": "single-tooth part first (forcing phase shifted by -2 pi (eps-1))",
         "change": {"phi": -2 * math.pi * (eps - 1)}},
        {"name": "cosine excitation", "text": "transmission error in cosine phase (phi = pi/2)",
         "change": {"phi": math.pi / 2}},
        {"name": "mean-normalised stiffness", "text": f"k divided by its mean {mean_k:.4f}, so <k> = 1",
         "change": {"a": (1 + a) / mean_k - 1, "b": 1 - (1 - b) / mean_k}},
        {"name": "duty cycle swapped", "text": "double-tooth contact on (2 - eps) of the period (eps -> 3 - eps)",
         "change": {"eps": 3 - eps},
         "meaning": f"With a contact ratio of {eps:g}, two tooth pairs share the load for {eps - 1:.2f} of each mesh "
                    f"period; this reading has them share it for {2 - eps:.2f}, i.e. the seed's piecewise "
                    "stiffness with the durations of its two levels exchanged (1 + a for the short part)."},
        {"name": "continuation", "text": "each point starts from the previous point's final state (forward)",
         "change": {}, "start": "continuation"},
        {"name": "longer transient", "text": f"{longer.n_transient} transient periods instead of "
                                             f"{cfg.orbit.n_transient}", "change": {}, "orbit": longer},
    ]


def _reading_sweeps(cfg: StudyConfig, jobs: int | None) -> list[dict]:
    out = []
    for reading in readings(cfg):
        orbit = reading.get("orbit", cfg.orbit)
        start = reading.get("start", "zero")
        entry = {"name": reading["name"], "text": reading["text"], "change": reading["change"],
                 "meaning": reading.get("meaning", "")}
        for tag, param, values, params in (
            ("omega", "Omega", grid(*OMEGA_RANGE, cfg.reading_omega_step),
             GearParams(zeta=TABLE2_ZETA, **reading["change"])),
            ("zeta", "zeta", grid(*ZETA_RANGE, cfg.reading_zeta_step), GearParams(Omega=TABLE3_OMEGA, **reading["change"])),
        ):
            res = run_sweep(replace(cfg.system(params), orbit=orbit), param, values, start=start, jobs=jobs,
                            progress=True)
            entry[tag] = [{"value": r.value, "label": r.label} for r in res.sorted_rows()]
        out.append(entry)
    return out


def reading_score(reading: dict) -> float:
    """Mean share of grid points agreeing with the seed over the rows of Tables 2 and 3."""
    fractions = []
    for seed_rows, key in ((TABLE2, "omega"), (TABLE3, "zeta")):
        for k, seed in enumerate(seed_rows):
            inside = rows_in(reading[key], seed.lo, seed.hi, k == len(seed_rows) - 1)
            fractions.append(row_agreement(seed, inside)["fraction"])
    return float(np.mean(fractions))


def _closest_reading(cfg: StudyConfig, alt: list[dict], out: Path, jobs: int | None) -> dict:
    """The alternative reading that agrees best with the seed, at the study's full resolution."""
    scored = [(reading_score(r), r) for r in alt if r["name"] != "literal"]
    score, best = max(scored, key=lambda item: item[0])
    change = best["change"]
    folder = out / "closest_reading"
    folder.mkdir(parents=True, exist_ok=True)
    # at the study's resolution, without the sensitivity probe
    omega = _sweep("Omega", grid(*OMEGA_RANGE, cfg.omega_step), cfg.system(GearParams(zeta=TABLE2_ZETA, **change)),
                   False, folder, jobs, "omega")
    zeta = _sweep("zeta", grid(*ZETA_RANGE, cfg.zeta_step), cfg.system(GearParams(Omega=TABLE3_OMEGA, **change)),
                  False, folder, jobs, "zeta")
    shape = tuple(min(n, CLOSEST_IMPACT_CELLS) for n in cfg.impact_shape)
    imap = impact_map(cfg.impact_system(GearParams(Omega=IMPACT_WINDOW.Omega, zeta=IMPACT_WINDOW.zeta, **change)),
                      shape=shape, jobs=jobs)
    _bifurcation_figure(omega, folder / "bifurcation_omega.png", f"reading '{best['name']}': Poincaré X vs Omega")
    _bifurcation_figure(zeta, folder / "bifurcation_zeta.png", f"reading '{best['name']}': Poincaré X vs zeta")
    for sweep in (omega, zeta):
        sweep.pop("clouds")
    return {"name": best["name"], "text": best["text"], "meaning": best.get("meaning", ""), "change": change,
            "score": score,
            "scores": {r["name"]: reading_score(r) for r in alt}, "omega": omega, "zeta": zeta,
            "impact": {"percentages": imap.percentages(), "attractors": imap.attractors, "shape": list(shape)}}


def reproduce(out: Path, jobs: int | None = None, quick: bool = False) -> int:
    """Run the seed study and write ``out/REPORT.md``, ``out/study.json`` and the figures."""
    t_start = time.perf_counter()
    cfg = StudyConfig.quick() if quick else StudyConfig()
    jobs = jobs or default_jobs()
    out.mkdir(parents=True, exist_ok=True)
    timings = {}

    def timed(name, func, *args):
        t0 = time.perf_counter()
        value = func(*args)
        timings[name] = time.perf_counter() - t0
        print(f"[{name}] {timings[name]:.1f} s", flush=True)
        return value

    omega = timed("Omega sweep (Table 2, Fig. 3a)", _sweep, "Omega", grid(*OMEGA_RANGE, cfg.omega_step),
                  cfg.system(GearParams(zeta=TABLE2_ZETA)), cfg.probe, out, jobs, "omega")
    zeta = timed("zeta sweep (Table 3, Fig. 3b)", _sweep, "zeta", grid(*ZETA_RANGE, cfg.zeta_step),
                 cfg.system(GearParams(Omega=TABLE3_OMEGA)), cfg.probe, out, jobs, "zeta")
    imap = timed("impact map (Table 4, Fig. 7)", impact_map,
                 cfg.impact_system(GearParams(Omega=IMPACT_WINDOW.Omega, zeta=IMPACT_WINDOW.zeta)),
                 IMPACT_WINDOW.x_range, IMPACT_WINDOW.v_range, cfg.impact_shape, jobs)
    points = timed("study points", lambda: [p for _, p in sorted(imap_points(
        _study_point, [(cfg.system(SEED_SYSTEM.params), p, v) for p, v, _, _ in STUDY_POINTS], jobs=jobs,
        desc="study points"))])
    alt = timed("alternative readings", _reading_sweeps, cfg, jobs)
    closest = timed("closest reading at full resolution", _closest_reading, cfg, alt, out, jobs)

    t_figures = time.perf_counter()
    _bifurcation_figure(omega, out / "fig3a_bifurcation_omega.png",
                        f"Poincaré X vs Omega (zeta = {TABLE2_ZETA:g}, zero initial conditions)")
    _bifurcation_figure(zeta, out / "fig3b_bifurcation_zeta.png",
                        f"Poincaré X vs zeta (Omega = {TABLE3_OMEGA:g}, zero initial conditions)")
    for p in points:
        d = p["dense"]
        plots.study_panel(np.array(d["t"]), np.array(d["x"]), np.array(d["v"]), np.array(d["poincare"]),
                          SEED_SYSTEM.with_value(p["param"], p["value"]).params.Omega,
                          out / f"panel_{p['param']}_{p['value']:g}.png",
                          f"{p['param']} = {p['value']:g}: {p['exact']['label']} (exact), "
                          f"{p['cvode']['label']} (CVODE)")
    plots.impact_state_map(imap.x0, imap.v0, imap.impact, out / "fig7_impact_states.png",
                           f"impact states, Omega = {IMPACT_WINDOW.Omega:g}, zeta = {IMPACT_WINDOW.zeta:g}")
    names = [f"#{a['index']} {a['label']} type {a['impact']} ({a['count']})" for a in imap.attractors]
    plots.attractor_map(imap.x0, imap.v0, imap.attractor, names, out / "fig7_attractors.png",
                        "attractor reached from each initial condition")

    timings["figures"] = time.perf_counter() - t_figures
    for sweep in (omega, zeta):
        sweep.pop("clouds")
    for p in points:
        p.pop("dense")
    data = {
        "config": asdict(cfg),
        "quick": quick,
        "jobs": jobs,
        "omega": omega,
        "zeta": zeta,
        "impact": {"percentages": imap.percentages(), "attractors": imap.attractors,
                   "shape": list(cfg.impact_shape), "complete": imap.complete},
        "points": points,
        "readings": alt,
        "closest": closest,
        "seed_tables": {"table2": [asdict(r) for r in TABLE2], "table3": [asdict(r) for r in TABLE3]},
        "timings": timings,
    }
    data["wall_time"] = time.perf_counter() - t_start
    data["study_time"] = sum(v for k, v in timings.items() if "reading" not in k and k != "figures")
    (out / "study.json").write_text(json.dumps(data, indent=1, default=str))
    write_report(data, out / "REPORT.md")
    print(f"wrote {out / 'REPORT.md'}; total wall time {data['wall_time']:.1f} s")
    return 0
