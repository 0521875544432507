"""The seed study end to end: sweeps, boundaries, impact map, panels, readings.

``reproduce`` computes a typed :class:`pysim.studies.studydata.StudyData`, writes it to
``results/study.json`` with the figures, and :mod:`pysim.studies.report` turns it into
``REPORT.md``. The literal model (the FMU's defaults) is the headline; the
alternative readings of the seed's model are run on coarser grids to show
which rows they change.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from pysim.dynamics.analysis import analyse_point
from pysim.dynamics.hill import unstable_bands
from pysim.dynamics.orbit import Orbit, integrate_orbit
from pysim.params import GearParams, mean_stiffness
from pysim.plots import figures as plots
from pysim.records import to_data
from pysim.runs.engines import ProcessEngine, SerialEngine, active_engine, use_engine
from pysim.runs.parallel import default_jobs, imap_points
from pysim.runs.provenance import provenance
from pysim.seed import IMPACT_WINDOW, OMEGA_RANGE, STUDY_POINTS, TABLE2, TABLE2_ZETA, TABLE3, TABLE3_OMEGA, ZETA_RANGE
from pysim.studies.branchstudy import study_continuation
from pysim.studies.impactmap import ImpactMap, impact_map
from pysim.studies.report import reading_score, write_report
from pysim.studies.stiffness_dynamics import QUICK_RESOLUTION, REPORT_RESOLUTION, dynamics_section
from pysim.studies.stiffness_report import stiffness_section
from pysim.studies.studydata import (
    SEED_SYSTEM,
    Boundary,
    ClosestReading,
    ImpactSummary,
    Phase,
    Reading,
    Segment,
    StudyConfig,
    StudyData,
    StudyPoint,
    SweepStudy,
    ThirdLabel,
    segment,
)
from pysim.studies.sweep import DEFAULT_START, run_sweep, save_clouds
from pysim.system import GearSystem, OrbitSettings, SolverSettings

#: Samples per period and periods of the study points' dense histories: 120
#: periods hold a whole number of cycles of every period up to 6 and of 8, so
#: the spectral lines at n Omega / m fall on FFT bins.
PANEL_DENSE_PER_PERIOD = 64
PANEL_PERIODS = 120
#: Largest impact grid side of the closest reading's rerun (a cost bound).
CLOSEST_IMPACT_CELLS = 40
#: Omega grid of the large-amplitude stability scan (2001 points over the seed's range).
HILL_OMEGA_STEP = 0.0005


def grid(lo: float, hi: float, step: float) -> np.ndarray:
    """Inclusive grid with values rounded to the step's decimals (no drift)."""
    n = int(round((hi - lo) / step))
    decimals = max(0, -int(math.floor(math.log10(step))) + 2)
    return np.round(lo + step * np.arange(n + 1), decimals)


# ------------------------------------------------------------ boundaries
def bisect_boundary(system: GearSystem, lengths: OrbitSettings, param: str, lo: float, hi: float, label_lo: str,
                    label_hi: str, tol: float) -> Boundary:
    """Locate where the label changes from ``label_lo`` to ``label_hi`` in ``[lo, hi]`` to ``tol``.

    Stops early, and says so, when the midpoint carries a third label.
    """
    third = None
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        label = analyse_point(system.with_value(param, mid), lengths).label
        if label == label_lo:
            lo = mid
        elif label == label_hi:
            hi = mid
        else:
            third = ThirdLabel(mid, label)
            break
    return Boundary(lo=lo, hi=hi, at=0.5 * (lo + hi), from_label=label_lo, to_label=label_hi, third=third)


def boundary_tasks(system: GearSystem, lengths: OrbitSettings, param: str, values: list[float], labels: list[str],
                   tol: float) -> list[tuple]:
    """Bisection tasks for the edges of the stable segments."""
    segs = segment(values, labels)
    tasks = []
    for left, right in zip(segs, segs[1:]):
        if left.label == "mixed" and right.label == "mixed":
            continue
        i = values.index(left.hi)
        tasks.append((system, lengths, param, values[i], values[i + 1], labels[i], labels[i + 1], tol))
    return tasks


# ------------------------------------------------------------ pieces
Clouds = dict[tuple[str, float], np.ndarray]


def _sweep(param: str, values: np.ndarray, system: GearSystem, lengths: OrbitSettings, probe: bool, out: Path,
           jobs: int | None, tag: str) -> tuple[SweepStudy, Clouds]:
    result = run_sweep(system, lengths, param, values, probe=probe, jobs=jobs, csv_path=out / f"{tag}_sweep.csv")
    save_clouds(result, out / f"{tag}_poincare.npz", system, lengths)
    rows = result.sorted_rows()
    vals = [r.value for r in rows]
    labs = [r.label for r in rows]
    tol = min(1e-4, float(values[1] - values[0]) / 8) if len(values) > 1 else 1e-4
    tasks = boundary_tasks(system, lengths, param, vals, labs, tol)
    boundaries = [b for _, b in sorted(imap_points(bisect_boundary, tasks, jobs=jobs, desc=f"{param} boundaries"),
                                       key=lambda item: item[0])]
    study = SweepStudy(param=param, rows=rows, segments=segment(vals, labs), boundaries=boundaries, tolerance=tol,
                       complete=result.complete)
    return study, result.clouds


def _bifurcation_figure(sweep: SweepStudy, clouds: Clouds, path: Path, title: str) -> None:
    rows = sweep.rows
    plots.bifurcation(np.array([r.value for r in rows]), [clouds[(r.direction, r.value)] for r in rows],
                      [r.label for r in rows], np.array([np.nan if r.lle is None else r.lle for r in rows]),
                      sweep.param, path, title)


def _draw(figure, *args) -> None:
    """One figure of the report: ``figure(*args)`` (a module-level function, so that a worker can draw it)."""
    figure(*args)


def _study_point(system: GearSystem, lengths: OrbitSettings, param: str, value: float) -> tuple[StudyPoint, Orbit]:
    """One of the seed's study points: both solvers, the probe and the panel's dense history."""
    system = system.with_value(param, value)
    exact = analyse_point(system, lengths, probe=True)
    cvode = analyse_point(replace(system, solver=SolverSettings("cvode")), lengths)
    dense = integrate_orbit(system, OrbitSettings(lengths.n_transient, PANEL_PERIODS, PANEL_DENSE_PER_PERIOD))
    return StudyPoint(param, value, exact.record(), cvode.record()), dense


def _impact_summary(m: ImpactMap, shape: tuple[int, int]) -> ImpactSummary:
    return ImpactSummary(percentages=m.percentages(), attractors=m.attractors, shape=shape, complete=m.complete)


@dataclass(frozen=True)
class ReadingSpec:
    """An alternative reading of the seed's model: a change of parameters or of method."""

    name: str
    text: str
    change: dict[str, float] = field(default_factory=dict)
    meaning: str = ""
    start: str = DEFAULT_START
    lengths: OrbitSettings | None = None


def readings(cfg: StudyConfig) -> list[ReadingSpec]:
    """Alternative readings of the seed's model, each a change of parameters or method."""
    a, b, eps = SEED_SYSTEM.params.a, SEED_SYSTEM.params.b, SEED_SYSTEM.params.eps
    mean_k = mean_stiffness(a, b, eps)
    longer = OrbitSettings(n_transient=4 * cfg.orbit.n_transient, n_sample=cfg.orbit.n_sample)
    return [
        ReadingSpec("literal", "the seed's equations as written (the FMU defaults)"),
        ReadingSpec("stiffness phase", "single-tooth part first (forcing phase shifted by -2 pi (eps-1))",
                    {"phi": -2 * math.pi * (eps - 1)}),
        ReadingSpec("cosine excitation", "transmission error in cosine phase (phi = pi/2)", {"phi": math.pi / 2}),
        ReadingSpec("mean-normalised stiffness", f"k divided by its mean {mean_k:.4f}, so <k> = 1",
                    {"a": (1 + a) / mean_k - 1, "b": 1 - (1 - b) / mean_k}),
        ReadingSpec("duty cycle swapped", "double-tooth contact on (2 - eps) of the period (eps -> 3 - eps)",
                    {"eps": 3 - eps},
                    meaning=f"With a contact ratio of {eps:g}, two tooth pairs share the load for {eps - 1:.2f} of "
                            f"each mesh period; this reading has them share it for {2 - eps:.2f}, i.e. the seed's "
                            "piecewise stiffness with the durations of its two levels exchanged (1 + a for the short "
                            "part)."),
        ReadingSpec("continuation", "each point starts from the previous point's final state (forward)",
                    start="continuation"),
        ReadingSpec("longer transient", f"{longer.n_transient} transient periods instead of {cfg.orbit.n_transient}",
                    lengths=longer),
    ]


def _reading_sweeps(cfg: StudyConfig, jobs: int | None) -> list[Reading]:
    out = []
    for spec in readings(cfg):
        lengths = spec.lengths or cfg.orbit
        rows = {}
        for tag, param, values, params in (
            ("omega", "Omega", grid(*OMEGA_RANGE, cfg.reading_omega_step), GearParams(zeta=TABLE2_ZETA, **spec.change)),
            ("zeta", "zeta", grid(*ZETA_RANGE, cfg.reading_zeta_step), GearParams(Omega=TABLE3_OMEGA, **spec.change)),
        ):
            res = run_sweep(cfg.system(params), lengths, param, values, start=spec.start, jobs=jobs, progress=True)
            rows[tag] = res.sorted_rows()
        out.append(Reading(spec.name, spec.text, spec.change, spec.meaning, rows["omega"], rows["zeta"]))
    return out


def _closest_reading(cfg: StudyConfig, alt: list[Reading], out: Path, jobs: int | None) -> ClosestReading:
    """The alternative reading that agrees best with the seed, at the study's full resolution."""
    scored = [(reading_score(r), r) for r in alt if r.name != "literal"]
    score, best = max(scored, key=lambda item: item[0])
    change = best.change
    folder = out / "closest_reading"
    folder.mkdir(parents=True, exist_ok=True)
    # at the study's resolution, without the sensitivity probe
    omega, omega_clouds = _sweep("Omega", grid(*OMEGA_RANGE, cfg.omega_step),
                                 cfg.system(GearParams(zeta=TABLE2_ZETA, **change)), cfg.orbit, False, folder, jobs,
                                 "omega")
    zeta, zeta_clouds = _sweep("zeta", grid(*ZETA_RANGE, cfg.zeta_step),
                               cfg.system(GearParams(Omega=TABLE3_OMEGA, **change)), cfg.orbit, False, folder, jobs,
                               "zeta")
    shape = tuple(min(n, CLOSEST_IMPACT_CELLS) for n in cfg.impact_shape)
    imap = impact_map(cfg.system(GearParams(Omega=IMPACT_WINDOW.Omega, zeta=IMPACT_WINDOW.zeta, **change)),
                      cfg.impact_orbit, shape=shape, jobs=jobs)
    _bifurcation_figure(omega, omega_clouds, folder / "bifurcation_omega.png",
                        f"reading '{best.name}': Poincaré X vs Omega")
    _bifurcation_figure(zeta, zeta_clouds, folder / "bifurcation_zeta.png", f"reading '{best.name}': Poincaré X vs zeta")
    return ClosestReading(name=best.name, text=best.text, meaning=best.meaning, change=change, score=score,
                          scores={r.name: reading_score(r) for r in alt}, omega=omega, zeta=zeta,
                          impact=_impact_summary(imap, shape))


def reproduce(out: Path, jobs: int | None = None, quick: bool = False) -> int:
    """Run the seed study and write ``out/REPORT.md``, ``out/study.json`` and the figures.

    Every phase runs on the active engine, else on one pool of ``jobs`` local workers kept for the whole
    study (each worker loads the FMU once, instead of a new pool per sweep, boundary search and map).
    """
    jobs = jobs or default_jobs()
    if active_engine() is not None or jobs <= 1:
        return _reproduce(out, jobs, quick)
    with use_engine(ProcessEngine(jobs)):
        return _reproduce(out, jobs, quick)


def _reproduce(out: Path, jobs: int, quick: bool) -> int:
    t_start = time.perf_counter()
    cfg = StudyConfig.quick() if quick else StudyConfig()
    out.mkdir(parents=True, exist_ok=True)
    timings: list[Phase] = []

    def timed(name, seed_study, func, *args):
        t0 = time.perf_counter()
        value = func(*args)
        timings.append(Phase(name, time.perf_counter() - t0, seed_study))
        print(f"[{name}] {timings[-1].seconds:.1f} s", flush=True)
        return value

    omega, omega_clouds = timed("Omega sweep (Table 2, Fig. 3a)", True, _sweep, "Omega",
                                grid(*OMEGA_RANGE, cfg.omega_step), cfg.system(GearParams(zeta=TABLE2_ZETA)),
                                cfg.orbit, cfg.probe, out, jobs, "omega")
    zeta, zeta_clouds = timed("zeta sweep (Table 3, Fig. 3b)", True, _sweep, "zeta", grid(*ZETA_RANGE, cfg.zeta_step),
                              cfg.system(GearParams(Omega=TABLE3_OMEGA)), cfg.orbit, cfg.probe, out, jobs, "zeta")
    imap = timed("impact map (Table 4, Fig. 7)", True, impact_map,
                 cfg.system(GearParams(Omega=IMPACT_WINDOW.Omega, zeta=IMPACT_WINDOW.zeta)), cfg.impact_orbit,
                 IMPACT_WINDOW.x_range, IMPACT_WINDOW.v_range, cfg.impact_shape, jobs)
    points = timed("study points", True, lambda: [p for _, p in sorted(imap_points(
        _study_point, [(cfg.system(SEED_SYSTEM.params), cfg.orbit, p, v) for p, v, _, _ in STUDY_POINTS], jobs=jobs,
        desc="study points"), key=lambda item: item[0])])
    continuation = timed("continuation (boundaries, orbits at the study points)", False, study_continuation,
                         [(cfg.system(GearParams(zeta=TABLE2_ZETA)), cfg.orbit, omega),
                          (cfg.system(GearParams(Omega=TABLE3_OMEGA)), cfg.orbit, zeta)],
                         [(cfg.system(SEED_SYSTEM.params), cfg.orbit, p, v) for p, v, _, _ in STUDY_POINTS], jobs)
    hill_bands = timed("large-amplitude stability (Hill equation)", False, unstable_bands,
                       GearParams(zeta=TABLE2_ZETA), "Omega", grid(*OMEGA_RANGE, HILL_OMEGA_STEP))
    alt = timed("alternative readings", False, _reading_sweeps, cfg, jobs)
    closest = timed("closest reading at full resolution", False, _closest_reading, cfg, alt, out, jobs)
    stiffness = [timed("mesh stiffness from geometry", False, stiffness_section, out),
                 timed("dynamics with the computed stiffness", False, dynamics_section, out,
                       QUICK_RESOLUTION if quick else REPORT_RESOLUTION, jobs)]

    t_figures = time.perf_counter()
    names = [f"#{a.index} {a.label} type {a.impact} ({a.count})" for a in imap.attractors]
    figures = [(plots.study_panel, dense.t, dense.x, dense.v, dense.poincare, dense.params.Omega,
                out / f"panel_{p.param}_{p.value:g}.png",
                f"{p.param} = {p.value:g}: {p.exact.label} (exact), {p.cvode.label} (CVODE)") for p, dense in points]
    figures += [
        (_bifurcation_figure, omega, omega_clouds, out / "fig3a_bifurcation_omega.png",
         f"Poincaré X vs Omega (zeta = {TABLE2_ZETA:g}, zero initial conditions)"),
        (_bifurcation_figure, zeta, zeta_clouds, out / "fig3b_bifurcation_zeta.png",
         f"Poincaré X vs zeta (Omega = {TABLE3_OMEGA:g}, zero initial conditions)"),
        (plots.impact_state_map, imap.x0, imap.v0, imap.impact, out / "fig7_impact_states.png",
         f"impact states, Omega = {IMPACT_WINDOW.Omega:g}, zeta = {IMPACT_WINDOW.zeta:g}"),
        (plots.attractor_map, imap.x0, imap.v0, imap.attractor, names, out / "fig7_attractors.png",
         "attractor reached from each initial condition")]
    # drawn on the study's workers, a figure per task (most of a figure's time is matplotlib's rendering);
    # not through imap_points: a figure is not a point to store, it is redrawn on every run
    engine = active_engine() or SerialEngine()
    for _ in engine.imap(_draw, enumerate(figures), total=len(figures), chunk=1):
        pass
    timings.append(Phase("figures", time.perf_counter() - t_figures, False))

    data = StudyData(config=cfg, quick=quick, jobs=jobs, omega=omega, zeta=zeta,
                     impact=_impact_summary(imap, cfg.impact_shape), points=[p for p, _ in points], readings=alt,
                     closest=closest, seed_tables={"table2": list(TABLE2), "table3": list(TABLE3)},
                     timings=timings, wall_time=time.perf_counter() - t_start, continuation=continuation,
                     hill_bands=hill_bands, stiffness_sections=stiffness)
    data.to_json(out / "study.json", provenance("reproduce", {"quick": quick, "config": to_data(cfg)}))
    write_report(data, out / "REPORT.md")
    print(f"wrote {out / 'REPORT.md'}; total wall time {data.wall_time:.1f} s")
    return 0
