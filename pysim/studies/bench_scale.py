"""Scale-out benchmarks (issue 10): per-period cost, engines, chart throughput, memory, projection.

``pysim bench-scale --out results/bench_scale.json`` (``make
bench-scale``, run by ``make bench``) measures

* the cost per excitation period through pysim
  (:meth:`pysim.fmu.session.FmuSession.run_steps`) on the plain FMI path (one
  ``fmi2DoStep`` and one ``fmi2GetReal`` per period) and on the batch path (the
  FMU's ``spurgear_run_periods``, when it exports it), and inside the FMU (one
  ``fmi2DoStep`` over all the periods, so no per-period call overhead), with
  the exact solver;
* the same zero-start sweep on the local process pool and on a local Dask
  cluster of the same size (cluster start-up reported apart), and on one
  worker against two;
* chart cells per second per core on a small chart of the seed's plane;
* the peak memory (summed RSS of the process tree) of a chart run at two sizes;
* a projection, from the measured cost per cell, of a 1000 x 1000 chart on 1,
  2, 64 and 512 workers.

A measurement, not a test: every target is printed with its figure and PASS or
MISS; nothing fails on a slow or busy machine.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np
import psutil

from pysim.fmu.session import fmu_file, get_session
from pysim.runs.engine_choice import make_engine
from pysim.runs.engines import ProcessEngine, SerialEngine, default_jobs, use_engine
from pysim.runs.store import PointStore, point_key
from pysim.seed import OMEGA_RANGE, TABLE2_ZETA, ZETA_RANGE
from pysim.studies.chart import Axis, CellRecord, ChartSpec, _ChartFile, run_chart
from pysim.studies.sweep import run_sweep, sweep_values
from pysim.system import GearSystem, OrbitSettings

#: Targets of issue 10.
TARGET_PYSIM_US, TARGET_FMU_US = 3.0, 2.5
TARGET_DASK_OVERHEAD, TARGET_TWO_WORKERS = 0.10, 1.8
#: Issue 21: three times the 86.7 cells/s/core of the chart before it
TARGET_CHART_CELLS_PER_S_PER_CORE = 3 * 86.7
#: Periods timed per frequency, and the frequencies (periodic and chaotic motion).
PERIODS = 20_000
OMEGAS = (0.7, 0.9, 1.219, 1.3)
#: The sweep timed on every engine, at the seed's run lengths.
SWEEP_POINTS = 120
#: Chart sizes of the memory measurement (short orbits: memory, not physics, is measured).
MEMORY_SIZES = ((40, 25), (120, 80))
MEMORY_ORBIT = ("--transient", "20", "--sample", "32")
#: Runs of each timed sweep (the fastest counts).
REPEATS = 3
#: Cells of the projected chart and the worker counts.
PROJECTED_CELLS = 1000 * 1000
PROJECTED_WORKERS = (1, 2, 64, 512)


def batch_symbols(fmu: Path | None = None) -> list[str]:
    """Exported functions of the FMU's binary that are not FMI 2 functions (a batch entry point)."""
    with zipfile.ZipFile(fmu_file(fmu)) as z, tempfile.TemporaryDirectory() as tmp:
        name = next(n for n in z.namelist() if n.startswith("binaries/linux64/") and n.endswith(".so"))
        path = z.extract(name, tmp)
        out = subprocess.run(["nm", "-D", "--defined-only", path], capture_output=True, text=True, check=True).stdout
    return [line.split()[-1] for line in out.splitlines() if " T " in line and not line.split()[-1].startswith("fmi2")]


def _timed_periods(session, s, batch: bool) -> float:
    """Microseconds per period of :data:`PERIODS` steps through ``run_steps``, batch path or plain FMI."""
    saved = session._batch
    if not batch:
        session._batch = None  # the plain path: one fmi2DoStep and one fmi2GetReal per period
    try:
        session.start(s.params, 0.0, 0.0, s.solver)
        session.run_steps(500, s.period)  # past the start-up transient
        t0 = time.perf_counter()
        session.run_steps(PERIODS, s.period)
        return (time.perf_counter() - t0) / PERIODS * 1e6
    finally:
        session._batch = saved


def per_period_costs() -> dict:
    """Microseconds per excitation period, exact solver: through pysim (plain FMI, batch) and inside the FMU."""
    session = get_session()
    system = GearSystem()
    paths = ("plain", "batch") if session.uses_batch else ("plain",)
    rows = {}
    for omega in OMEGAS:
        s = system.with_value("Omega", omega)
        times: dict[str, list[float]] = {name: [] for name in (*paths, "fmu")}
        for _ in range(REPEATS):  # the same periods each time: the fastest run is the least disturbed
            for name in paths:
                times[name].append(_timed_periods(session, s, batch=name == "batch"))
            session.start(s.params, 0.0, 0.0, s.solver)
            session.run_steps(500, s.period)
            t0 = time.perf_counter()
            session.step(PERIODS * s.period)
            times["fmu"].append((time.perf_counter() - t0) / PERIODS * 1e6)
        rows[str(omega)] = {f"{name}_us": min(t) for name, t in times.items()}
    out = {"per_omega": rows}
    for name in (*paths, "fmu"):
        out[f"{name}_us"] = float(np.median([r[f"{name}_us"] for r in rows.values()]))
    out["pysim_us"] = out.get("batch_us", out["plain_us"])  # what pysim runs take
    return out


def _per_period_report(costs: dict, load: float) -> str:
    """The per-period targets with their figures and, for a missed one, what limits it."""
    fmu, pysim = costs["fmu_us"], costs["pysim_us"]
    lines = [f"per period, exact solver, median of {len(OMEGAS)} frequencies: through pysim plain FMI "
             f"{costs['plain_us']:.2f} us" + (f", batch {costs['batch_us']:.2f} us" if "batch_us" in costs else
                                             " (no batch entry point in this FMU)")]
    lines.append(f"  through pysim {pysim:.2f} us (target <= {TARGET_PYSIM_US}: {_verdict(pysim <= TARGET_PYSIM_US)})"
                 + ("" if pysim <= TARGET_PYSIM_US else
                    f"; limited by {'the FMU itself' if pysim - fmu < 0.5 * pysim else 'the per-call overhead'}: "
                    f"{fmu:.2f} us inside the FMU + {pysim - fmu:.2f} us of calls and copies"))
    lines.append(f"  inside the FMU (one fmi2DoStep over {PERIODS} periods) {fmu:.2f} us (target <= {TARGET_FMU_US}: "
                 f"{_verdict(fmu <= TARGET_FMU_US)})"
                 + ("" if fmu <= TARGET_FMU_US else
                    "; limited by the exact solver's own arithmetic (certified sub-steps, a sine-cosine pair and "
                    "an exponential per sub-step: instruction counts in fmu_build/README.md) and by the "
                    f"machine's load (load average {load:.1f} on {default_jobs()} cores)"))
    return "\n".join(lines)


def _timed_sweep(system: GearSystem, values: np.ndarray) -> tuple[float, list]:
    t0 = time.perf_counter()
    rows = run_sweep(system, OrbitSettings(), "Omega", values, progress=False).sorted_rows()
    return time.perf_counter() - t0, rows


def engine_comparison(workers: int) -> dict:
    """The same sweep on one process, the pool of ``workers`` and a Dask cluster of ``workers``.

    The three runs alternate :data:`REPEATS` times on engines started once, and
    the fastest of each counts: on a shared machine the minimum is the run
    least disturbed by other work.
    """
    system = GearSystem().with_value("zeta", TABLE2_ZETA)
    values = sweep_values(*OMEGA_RANGE, SWEEP_POINTS)
    t0 = time.perf_counter()
    dask = make_engine(cluster=f"local:{workers}")
    start_up = time.perf_counter() - t0
    engines = {"one_process_s": SerialEngine(), "pool_s": ProcessEngine(workers), "dask_s": dask}
    times: dict[str, list[float]] = {name: [] for name in engines}
    rows = {}
    try:
        for engine in engines.values():  # workers started and the FMU loaded before timing
            with use_engine(engine, close=False):
                _timed_sweep(system, values[:4 * workers])
        for _ in range(REPEATS):
            for name, engine in engines.items():
                with use_engine(engine, close=False):
                    wall, rows[name] = _timed_sweep(system, values)
                times[name].append(wall)
    finally:
        for engine in engines.values():
            engine.close()
    best = {name: min(t) for name, t in times.items()}
    return {"points": SWEEP_POINTS, "workers": workers, "repeats": REPEATS, **best, "all_s": times,
            "dask_start_s": start_up, "dask_over_pool": best["dask_s"] / best["pool_s"] - 1,
            "speedup": best["one_process_s"] / best["pool_s"],
            "identical": rows["pool_s"] == rows["one_process_s"] == rows["dask_s"],
            "ms_per_point_one_process": best["one_process_s"] / SWEEP_POINTS * 1e3}


def chart_throughput(workers: int, tmp: Path) -> dict:
    """Cells per second per core of a small zero-start chart of the seed's plane, at the seed's run lengths.

    The chart runs on one pool: first on new workers (``cold``: the pool's start and each worker's
    loading of the FMU included, as a one-off chart of this size sees them), then :data:`REPEATS` times
    on the same workers (``warm``: the steady rate, which a large chart runs at; the fastest of them, as
    for the sweeps). The warm figures are the headline.
    """
    spec = ChartSpec(Axis("Omega", *OMEGA_RANGE, 24), Axis("zeta", *ZETA_RANGE, 10))
    walls = {"warm": math.inf}
    with use_engine(ProcessEngine(workers)):
        for run in ("cold", *["warm"] * REPEATS):
            t0 = time.perf_counter()
            result = run_chart(GearSystem(), OrbitSettings(), spec, tmp / f"throughput_{run}.nc", progress=False)
            walls[run] = min(walls.get(run, math.inf), time.perf_counter() - t0)
            (tmp / f"throughput_{run}.nc").unlink()
    cells = result.cells
    return {"cells": cells, "workers": workers, "wall_s": walls["warm"],
            "cells_per_s_per_core": cells / walls["warm"] / workers, "core_s_per_cell": walls["warm"] * workers / cells,
            "cold_wall_s": walls["cold"], "cold_cells_per_s_per_core": cells / walls["cold"] / workers}


def client_rate(tmp: Path, cells: int = 4000) -> float:
    """Cells per second the client can take in: one store commit and one chart-file write per cell."""

    spec = ChartSpec(Axis("Omega", *OMEGA_RANGE, 100), Axis("zeta", *ZETA_RANGE, cells // 100))
    record = CellRecord(0, 1, -0.01, np.nan, 2, -1.2, 1.5, 2, 0.3, -0.1)
    store = PointStore(tmp / "rate.sqlite", {"bench": "client rate"})
    file = _ChartFile(tmp / "rate.nc", GearSystem(), OrbitSettings(), spec)
    t0 = time.perf_counter()
    for k in range(cells):
        store.put(point_key(client_rate, (k,)), record)
        file.write(*divmod(k, 100), [record])
    wall = time.perf_counter() - t0
    file.close(True)
    store.close()
    return cells / wall


def _tree_rss(process: psutil.Process) -> int:
    total = 0
    for p in [process, *process.children(recursive=True)]:
        try:
            total += p.memory_info().rss
        except psutil.NoSuchProcess:
            pass
    return total


def chart_memory(tmp: Path) -> list[dict]:
    """Peak summed RSS of ``pysim chart`` runs of two sizes (short orbits)."""
    out = []
    for nx, ny in MEMORY_SIZES:
        folder = tmp / f"mem_{nx}x{ny}"
        cmd = [sys.executable, "-m", "pysim", "chart", "--x", "Omega", *map(str, OMEGA_RANGE), "--nx", str(nx),
               "--y", "zeta", *map(str, ZETA_RANGE), "--ny", str(ny), *MEMORY_ORBIT, "--out", str(folder)]
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        handle, peak = psutil.Process(proc.pid), 0
        while proc.poll() is None:
            peak = max(peak, _tree_rss(handle))
            time.sleep(0.1)
        out.append({"cells": nx * ny, "peak_mib": peak / 2**20, "wall_s": time.perf_counter() - t0,
                    "status": proc.returncode})
    return out


def projection(one_core_s_per_cell: float, efficiency: float, client_cells_per_s: float) -> list[dict]:
    """Wall time of a 1000 x 1000 chart.

    The workers need ``cells * cost / (workers * efficiency)`` (efficiency 1 on
    one worker); the client, which writes every cell, needs ``cells / rate``;
    the run takes the longer of the two.
    """
    rows = []
    client_h = PROJECTED_CELLS / client_cells_per_s / 3600
    for workers in PROJECTED_WORKERS:
        eff = 1.0 if workers == 1 else efficiency
        compute_h = PROJECTED_CELLS * one_core_s_per_cell / (workers * eff) / 3600
        rows.append({"workers": workers, "compute_hours": compute_h, "client_hours": client_h,
                     "hours": max(compute_h, client_h), "limit": "workers" if compute_h >= client_h else "client"})
    return rows


def _verdict(ok: bool) -> str:
    return "PASS" if ok else "MISS"


def run(out: Path) -> dict:
    """Measure every scale-out figure, print them and write them to ``out`` (JSON); the figures."""
    workers = min(2, default_jobs())
    results: dict = {"cores": default_jobs(), "load_average": os.getloadavg()}
    symbols = batch_symbols()
    results["batch_symbols"] = symbols
    print(f"batch entry point: {', '.join(symbols) if symbols else 'not exported by this FMU (plain FMI only)'}")
    costs = results["per_period"] = per_period_costs()
    print(_per_period_report(costs, os.getloadavg()[0]))
    eng = results["engines"] = engine_comparison(workers)
    print(f"sweep of {eng['points']} points: 1 process {eng['one_process_s']:.2f} s, pool of {workers} "
          f"{eng['pool_s']:.2f} s, Dask local:{workers} {eng['dask_s']:.2f} s (+{eng['dask_start_s']:.1f} s start-up); "
          f"Dask vs pool {100 * eng['dask_over_pool']:+.1f} % (target <= +{100 * TARGET_DASK_OVERHEAD:.0f} %: "
          f"{_verdict(eng['dask_over_pool'] <= TARGET_DASK_OVERHEAD)}); two workers {eng['speedup']:.2f}x one "
          f"(target >= {TARGET_TWO_WORKERS}: {_verdict(eng['speedup'] >= TARGET_TWO_WORKERS)}); "
          f"results identical: {eng['identical']}")
    with tempfile.TemporaryDirectory() as tmp:
        chart = results["chart"] = chart_throughput(workers, Path(tmp))
        print(f"chart: {chart['cells']} cells in {chart['wall_s']:.2f} s on {workers} warm workers = "
              f"{chart['cells_per_s_per_core']:.1f} cells/s/core ({1e3 * chart['core_s_per_cell']:.1f} ms per cell; "
              f"target >= {TARGET_CHART_CELLS_PER_S_PER_CORE:.0f}: "
              f"{_verdict(chart['cells_per_s_per_core'] >= TARGET_CHART_CELLS_PER_S_PER_CORE)}); on new workers "
              f"{chart['cold_wall_s']:.2f} s = {chart['cold_cells_per_s_per_core']:.1f} cells/s/core")
        rate = results["client_cells_per_s"] = client_rate(Path(tmp))
        print(f"client: {rate:.0f} cells/s taken in (store commit + chart-file write per cell)")
        memory = results["memory"] = chart_memory(Path(tmp))
    small, large = memory
    flat = large["peak_mib"] <= 1.1 * small["peak_mib"]
    print(f"chart peak memory: {small['cells']} cells {small['peak_mib']:.0f} MiB, {large['cells']} cells "
          f"{large['peak_mib']:.0f} MiB (independent of cells within 10 %: {_verdict(flat)})")
    efficiency = eng["speedup"] / workers
    # the chart ran on `workers` processes: its cost per cell on one core is the core time times the efficiency
    one_core = chart["core_s_per_cell"] * efficiency
    results["projection"] = projection(one_core, efficiency, rate)
    print(f"projected 1000 x 1000 chart, zero start, seed run lengths (1000 + 512 periods), no probe. Assumed: "
          f"{1e3 * one_core:.1f} ms per cell on one core (the chart above times the efficiency), the parallel "
          f"efficiency {efficiency:.2f} measured on {workers} workers holds on every cluster size, the cells cost "
          "what the seed's plane costs on average, the scheduler keeps up (16-cell chunks), the client's "
          "measured intake bounds the rate:")
    for row in results["projection"]:
        print(f"  {row['workers']:4d} workers: {row['hours']:8.3f} h (workers {row['compute_hours']:.3f} h, "
              f"client {row['client_hours']:.3f} h; limited by the {row['limit']})")
    results["targets"] = {"pysim_us": costs["pysim_us"] <= TARGET_PYSIM_US, "fmu_us": costs["fmu_us"] <= TARGET_FMU_US,
                          "dask_overhead": eng["dask_over_pool"] <= TARGET_DASK_OVERHEAD,
                          "two_workers": eng["speedup"] >= TARGET_TWO_WORKERS, "flat_memory": flat,
                          "chart_cells_per_s_per_core": chart["cells_per_s_per_core"] >= TARGET_CHART_CELLS_PER_S_PER_CORE}
    out.write_text(json.dumps(results, indent=1))
    print(f"wrote {out}")
    return results
