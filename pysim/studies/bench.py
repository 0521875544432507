"""Speed and accuracy benchmark of the ways to integrate the gear pair.

``pysim bench --out results/bench.json`` (``make bench``) times the
same work, a start from rest at a fixed set of excitation frequencies, with

* ``fmpy_me``: fmpy's Model Exchange driver (``simulate_fmu``, CVode, events);
* ``cvode_cs``: the FMU's Co-Simulation with its built-in CVODE, through the session;
* ``exact_cs``: the FMU's closed-form piecewise-linear integrator, through the session;
* ``solve_ivp``: the scipy script a Python user would write (:mod:`pysim.dynamics.reference`
  at a moderate tolerance, DOP853 with contact events and stiffness breaks).

For each it reports the cost per excitation period (median of repeats) and its
accuracy: the largest Poincaré-point error over the first periods against the
oracle (:mod:`pysim.dynamics.reference` at ``rtol = atol = 1e-12``). Only the first
periods are compared because the chaotic cases diverge from any reference.
Then the cost per period on issue 21's two orbits (impacting P3 at Omega = 1.3, P1 at
Omega = 0.7, zeta = 0.0025 through (2.7251, -1.1765)) inside the FMU and through the batch
entry point, the cost per period with a 64-level stiffness profile against the
rectangle (:mod:`pysim.studies.bench_profile`, a ratio from one run), the wall time and peak memory of the full seed study
(``python -m pysim reproduce``) and the speed-up from one to two worker
processes on a fixed parallel sweep.

This is a measurement, not a test: nothing here fails on a slow machine; the
targets are printed with PASS or MISS.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from pysim.dynamics import reference
from pysim.dynamics.orbit import integrate_orbit
from pysim.fmu.session import get_session
from pysim.params import GearParams
from pysim.studies.bench_profile import describe as describe_profile_cost, profile_cost
from pysim.system import GearSystem, OrbitSettings, SolverSettings

#: Excitation frequencies of the common workload.
OMEGAS = (0.8, 1.0, 1.3, 1.6)
#: Periods per frequency for the fast methods and for the slow ones.
FAST_PERIODS = 200
SLOW_PERIODS = 100
#: Periods compared against the oracle.
ACCURACY_PERIODS = 20
EARLY_PERIODS = 3
REPEATS = 3

CVODE_SETTINGS = SolverSettings("cvode", rtol=1e-10, atol=1e-12)
EXACT_SETTINGS = SolverSettings("exact")
ME_SETTINGS = SolverSettings("fmpy-me", rtol=1e-10)
#: The "typical user" scipy tolerance.
USER_RTOL, USER_ATOL = 1e-9, 1e-12

#: Targets: (name, numerator method, denominator method, least ratio).
RATIO_TARGETS = (
    ("exact_cs vs cvode_cs", "cvode_cs", "exact_cs", 10.0),
    ("exact_cs vs solve_ivp", "solve_ivp", "exact_cs", 500.0),
    ("cvode_cs vs fmpy_me", "fmpy_me", "cvode_cs", 20.0),
)
SPEEDUP_TARGET = 1.8
#: The whole seed study: wall seconds and peak memory (MiB) of its process group.
STUDY_WALL_TARGET = 60.0
STUDY_MEMORY_TARGET = 1024.0

#: Parallel sweep workload: frequencies x periods with the exact integrator.
SWEEP_OMEGAS = tuple(np.linspace(0.7, 1.7, 96))
SWEEP_PERIODS = 6000


# ---------------------------------------------------------------- the methods
def _poincare(params: GearParams, solver: SolverSettings, n_periods: int, dense_per_period: int = 0) -> np.ndarray:
    """Poincaré points 1..n from rest through pysim's driver of ``solver``."""
    return integrate_orbit(GearSystem(params, solver), OrbitSettings(0, n_periods, dense_per_period)).poincare


def run_exact(params: GearParams, n_periods: int) -> np.ndarray:
    return _poincare(params, EXACT_SETTINGS, n_periods)


def run_cvode(params: GearParams, n_periods: int) -> np.ndarray:
    return _poincare(params, CVODE_SETTINGS, n_periods)


def run_fmpy_me(params: GearParams, n_periods: int) -> np.ndarray:
    # one output row per period, as a user of simulate_fmu would ask for
    return _poincare(params, ME_SETTINGS, n_periods, dense_per_period=1)


def run_solve_ivp(params: GearParams, n_periods: int) -> np.ndarray:
    orbit = reference.integrate_orbit(params, 0.0, 0.0, n_periods, rtol=USER_RTOL, atol=USER_ATOL)
    return np.asarray(orbit.poincare)[1:]


METHODS = {
    "fmpy_me": (run_fmpy_me, SLOW_PERIODS, "fmpy simulate_fmu ModelExchange, CVode rtol 1e-10, output every T"),
    "cvode_cs": (run_cvode, FAST_PERIODS, "FMU Co-Simulation, CVODE rtol 1e-10 atol 1e-12, one doStep per T"),
    "exact_cs": (run_exact, FAST_PERIODS, "FMU Co-Simulation, exact piecewise-linear, one doStep per T"),
    "solve_ivp": (run_solve_ivp, SLOW_PERIODS,
                  f"pysim.dynamics.reference (DOP853, events, breaks) rtol {USER_RTOL:g} atol {USER_ATOL:g}"),
}


def oracle_points(omegas, n_periods: int) -> dict[float, np.ndarray]:
    return {om: np.asarray(reference.integrate_orbit(GearParams(Omega=om), 0.0, 0.0, n_periods,
                                           rtol=1e-12, atol=1e-12).poincare)[1:]
            for om in omegas}


def time_method(name: str, oracle: dict[float, np.ndarray], repeats: int, omegas) -> dict:
    func, n_periods, description = METHODS[name]
    func(GearParams(Omega=omegas[0]), 2)  # warm-up: imports, FMU load
    per_period = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for om in omegas:
            func(GearParams(Omega=om), n_periods)
        per_period.append((time.perf_counter() - t0) / (n_periods * len(omegas)))
    errors, early = {}, {}
    for om in omegas:
        points = func(GearParams(Omega=om), ACCURACY_PERIODS)
        errors[str(om)] = float(np.max(np.abs(points - oracle[om])))
        # before chaotic transients amplify the oracle's own error
        early[str(om)] = float(np.max(np.abs(points[:EARLY_PERIODS] - oracle[om][:EARLY_PERIODS])))
    return {
        "description": description,
        "periods_per_omega": n_periods,
        "seconds_per_period": statistics.median(per_period),
        "seconds_per_period_repeats": per_period,
        "max_poincare_error": max(errors.values()),
        "poincare_error_by_omega": errors,
        f"max_poincare_error_first_{EARLY_PERIODS}": max(early.values()),
    }


def exact_c_only(omegas, n_periods: int = 20000, repeats: int = REPEATS) -> dict:
    """Cost of the exact integrator without Python: one doStep over many periods."""
    session = get_session()
    out = {}
    for om in omegas:
        params = GearParams(Omega=om)
        best = []
        for _ in range(repeats):
            session.start(params, 0.0, 0.0, EXACT_SETTINGS)
            t0 = time.perf_counter()
            session.step(n_periods * params.period)
            best.append((time.perf_counter() - t0) / n_periods)
        out[str(om)] = statistics.median(best)
    return {"periods": n_periods, "seconds_per_period_by_omega": out,
            "seconds_per_period": statistics.median(out.values())}


#: The orbits of issue 21's targets: (name, parameters, a start on or near the attractor).
BENCH_ORBITS = (
    ("P3 Omega=1.3", GearParams(Omega=1.3), (0.0, 0.0)),
    ("P1 Omega=0.7 zeta=0.0025", GearParams(Omega=0.7, zeta=0.0025), (2.7251, -1.1765)),
)
#: Periods run onto the attractor before timing, and periods timed.
ORBIT_SETTLE_PERIODS = 2000
ORBIT_TIMED_PERIODS = 20000
#: Targets in seconds per period: inside the FMU (one doStep over many periods) and through
#: pysim's batch entry point (one doStep(T) per period, a record per period).
FMU_PERIOD_TARGET = 1.2e-6
BATCH_PERIOD_TARGET = 1.5e-6
#: The callgrind probe (mk/bench.mk builds it) and its two run lengths: instructions per period =
#: (count over the longer - count over the shorter) / their difference, on the attractor.
ORBIT_COST_PROGRAM = Path(__file__).resolve().parents[2] / "build" / "orbit_cost"
CALLGRIND_PERIODS = (2000, 4000)
#: Instructions per period on the orbits before issue 21 (callgrind, the same probe and method, FMU of
#: main at 61d9b57; fmu_build/README.md, "Cost per period").
INSTRUCTIONS_BEFORE = {"P3 Omega=1.3": 19_503, "P1 Omega=0.7 zeta=0.0025": 28_570}


def orbit_cost(repeats: int = REPEATS) -> dict:
    """Seconds per period on the issue-21 orbits, inside the FMU and through the batch entry point.

    Each orbit is first run onto its attractor; then the median over ``repeats`` of the
    process CPU time (the machine may be shared: wall time would count other work) of one
    ``doStep`` over ``ORBIT_TIMED_PERIODS`` periods, and of ``integrate_orbit`` over as many
    periods (the batch entry point, one record per period).
    """
    session = get_session()
    out = {}
    for name, params, (x0, v0) in BENCH_ORBITS:
        system = GearSystem(params, EXACT_SETTINGS)
        settled = integrate_orbit(system, OrbitSettings(0, ORBIT_SETTLE_PERIODS), x0, v0).poincare[-1]
        xa, va = float(settled[0]), float(settled[1])
        inside, batch = [], []
        for _ in range(repeats):
            session.start(params, xa, va, EXACT_SETTINGS)
            c0 = time.process_time()
            session.step(ORBIT_TIMED_PERIODS * params.period)
            inside.append((time.process_time() - c0) / ORBIT_TIMED_PERIODS)
            c0 = time.process_time()
            integrate_orbit(system, OrbitSettings(0, ORBIT_TIMED_PERIODS), xa, va)
            batch.append((time.process_time() - c0) / ORBIT_TIMED_PERIODS)
        out[name] = {"start": [xa, va], "periods": ORBIT_TIMED_PERIODS,
                     "fmu_seconds_per_period": statistics.median(inside),
                     "batch_seconds_per_period": statistics.median(batch)}
    return out


# ------------------------------------------------------------ the seed study
def _callgrind_count(params: GearParams, start: tuple[float, float], periods: int) -> int:
    """Instructions callgrind counts for one run of the probe over ``periods`` periods."""
    fmu_library = Path(get_session().unzip_dir) / "binaries" / "linux64" / "SpurGearPair.so"
    if not ORBIT_COST_PROGRAM.is_file():
        raise FileNotFoundError(f"{ORBIT_COST_PROGRAM} is missing: `make bench` builds it (mk/bench.mk)")
    cmd = ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", str(ORBIT_COST_PROGRAM),
           str(fmu_library), repr(params.Omega), repr(params.zeta), repr(start[0]), repr(start[1]), str(periods)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=True)
    for line in done.stderr.splitlines():
        if "Collected :" in line:
            return int(line.split("Collected :")[1])
    raise RuntimeError(f"no callgrind count in the output of {' '.join(cmd)}:\n{done.stderr[-400:]}")


def instruction_counts() -> dict:
    """Instructions per period on the issue-21 orbits (callgrind), beside the counts before issue 21."""
    short, long = CALLGRIND_PERIODS
    out = {}
    for name, params, start in BENCH_ORBITS:
        counts = [_callgrind_count(params, start, n) for n in CALLGRIND_PERIODS]
        out[name] = {"before": INSTRUCTIONS_BEFORE[name], "now": (counts[1] - counts[0]) / (long - short),
                     "counts": dict(zip(map(str, CALLGRIND_PERIODS), counts))}
    return out


def _group_pss_kib(pgid: int) -> int:
    """Memory of all processes in a process group (Linux /proc).

    Proportional set size (Pss: shared pages split between the processes
    sharing them), so forked workers' copy-on-write pages are not counted
    once per worker as a sum of VmRSS would.
    """
    total = 0
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            if int(fields[2]) != pgid:  # field 5 of stat: the process group
                continue
            with open(f"/proc/{entry}/smaps_rollup") as f:
                total += next(int(line.split()[1]) for line in f if line.startswith("Pss:"))
        except (OSError, StopIteration, IndexError, ValueError):
            continue  # the process ended while we looked
    return total


def _run_reproduce(jobs: int | None, quick: bool, timeout: float) -> dict:
    with tempfile.TemporaryDirectory(prefix="bench-reproduce-") as tmp:
        cmd = [sys.executable, "-m", "pysim", "reproduce", "--out", tmp]
        if jobs is not None:
            cmd += ["--jobs", str(jobs)]
        if quick:
            cmd.append("--quick")
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                start_new_session=True)
        peak_kib = 0
        # the study's own process group (parent and workers), sampled while it runs
        while proc.poll() is None:
            peak_kib = max(peak_kib, _group_pss_kib(proc.pid))
            if time.perf_counter() - t0 > timeout:
                proc.kill()
                return {"command": " ".join(cmd), "status": f"timed out after {timeout:.0f} s"}
            time.sleep(0.2)
        wall = time.perf_counter() - t0
        stderr = proc.stderr.read()
        study_json = Path(tmp) / "study.json"
        timings = json.loads(study_json.read_text()) if study_json.exists() else {}
    result = {"command": " ".join(cmd), "wall_seconds": wall, "returncode": proc.returncode,
              "peak_pss_mib": peak_kib / 1024.0,
              "seed_studies_seconds": timings.get("study_time"),
              "timings": timings.get("timings")}
    result["status"] = "ok" if proc.returncode == 0 else "failed: " + stderr.strip()[-400:]
    return result


# ------------------------------------------------------------ parallel sweep
def _sweep_point(om: float) -> float:
    points = run_exact(GearParams(Omega=float(om)), SWEEP_PERIODS)
    return float(points[-1, 0])


def parallel_sweep(jobs: int) -> float:
    """Wall time of the fixed sweep on 'jobs' worker processes (fork, so no re-import)."""
    ctx = mp.get_context("fork")
    t0 = time.perf_counter()
    with ctx.Pool(jobs) as pool:
        pool.map(_sweep_point, SWEEP_OMEGAS, chunksize=1)
    return time.perf_counter() - t0


# ------------------------------------------------------------------ report
def _fmt_seconds(s: float) -> str:
    if s < 1e-3:
        return f"{s * 1e6:.2f} us"
    if s < 1:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.2f} s"


def _print_summary(data: dict) -> None:
    """The measured figures and the targets, as a table on stdout."""
    print()
    print(f"{'method':10} {'per period':>12} {'err 20 T':>9} {'err 3 T':>9}  description")
    for name, m in data["methods"].items():
        print(f"{name:10} {_fmt_seconds(m['seconds_per_period']):>12} {m['max_poincare_error']:>9.1e} "
              f"{m[f'max_poincare_error_first_{EARLY_PERIODS}']:>9.1e}  {m['description']}")
    c = data["exact_c_only"]["seconds_per_period"]
    print(f"{'exact C':10} {_fmt_seconds(c):>12} {'':>19}  one doStep of {data['exact_c_only']['periods']} "
          f"periods (no Python)")
    print("\n".join(describe_profile_cost(data["stiffness_profile"])))
    for name, count in data["instructions_per_period"].items():
        print(f"{name}: {count['now']:,.0f} instructions per period (callgrind; before issue 21 "
              f"{count['before']:,}: {100 * (count['now'] / count['before'] - 1):+.0f} %)")
    print()
    for t in data["targets"]:
        print(f"{'PASS' if t['pass'] else 'MISS'}  {t['target']:45} measured {t['measured']:.1f}{t['unit']}")
    study = data["seed_study"]
    if "wall_seconds" in study:
        part = study.get("seed_studies_seconds")
        print(f"seed study: {study['status']}, wall {study['wall_seconds']:.1f} s"
              + (f" (Tables 2-4 and study points {part:.1f} s; the rest alternative readings, figures, start-up)"
                 if part else "")
              + f", peak memory (Pss) of its processes {study['peak_pss_mib']:.0f} MiB ({study['command']})")
    else:
        print(f"seed study: {study['status']}")
    one, two = data["parallel_sweep"]["wall_1"], data["parallel_sweep"]["wall_2"]
    print(f"sweep: 1 process {one:.2f} s, 2 processes {two:.2f} s ({data['machine']['cpus']} CPUs, "
          f"load {data['machine']['load_average'][0]:.1f})")


def run(out: Path, repeats: int, reproduce: str, reproduce_timeout: float) -> dict:
    omegas = OMEGAS
    data: dict = {
        "machine": {"platform": platform.platform(), "python": platform.python_version(),
                    "cpus": os.cpu_count(), "load_average": os.getloadavg()},
        "workload": {"omegas": list(omegas), "start": [0.0, 0.0], "fast_periods": FAST_PERIODS,
                     "slow_periods": SLOW_PERIODS, "accuracy_periods": ACCURACY_PERIODS,
                     "repeats": repeats,
                     "oracle": "pysim.dynamics.reference.integrate_orbit rtol = atol = 1e-12"},
    }
    print(f"oracle: {ACCURACY_PERIODS} periods at Omega = {', '.join(map(str, omegas))}", flush=True)
    oracle = oracle_points(omegas, ACCURACY_PERIODS)
    methods = {}
    for name in METHODS:
        print(f"timing {name} ...", flush=True)
        methods[name] = time_method(name, oracle, repeats, omegas)
    data["methods"] = methods
    data["exact_c_only"] = exact_c_only(omegas)
    data["session_overhead_per_step"] = (methods["exact_cs"]["seconds_per_period"]
                                         - data["exact_c_only"]["seconds_per_period"])
    print("stiffness profile against the rectangle ...", flush=True)
    data["stiffness_profile"] = profile_cost(omegas)
    print("the exact solver on the issue-21 orbits ...", flush=True)
    data["orbit_cost"] = orbit_cost()
    print("instructions per period on those orbits (callgrind) ...", flush=True)
    data["instructions_per_period"] = instruction_counts()

    targets = []
    for name, cost in data["orbit_cost"].items():
        for key, label, target in (("fmu_seconds_per_period", "inside the FMU", FMU_PERIOD_TARGET),
                                   ("batch_seconds_per_period", "pysim batch entry point", BATCH_PERIOD_TARGET)):
            targets.append({"target": f"{name}, {label} <= {target * 1e6:g} us/period (CPU)",
                            "measured": cost[key] * 1e6, "unit": " us", "pass": cost[key] <= target})
    for label, slow, fast, least in RATIO_TARGETS:
        ratio = methods[slow]["seconds_per_period"] / methods[fast]["seconds_per_period"]
        targets.append({"target": f"{label} >= {least:g}x", "measured": ratio, "unit": "x",
                        "pass": ratio >= least})

    # the seed study
    study: dict = {}
    if reproduce == "skip":
        study["status"] = "skipped (--reproduce skip)"
    else:
        print(f"running the seed study ({reproduce}) ...", flush=True)
        study = _run_reproduce(None, reproduce == "quick", reproduce_timeout)
        study["mode"] = reproduce
    data["seed_study"] = study
    if study.get("status") == "ok" and reproduce == "full":
        # the target is the seed's studies (Tables 2-4 with LLEs, probes, bisection, study points); the
        # reproduce run also investigates alternative readings and draws figures, reported beside it
        part = study["seed_studies_seconds"]
        targets.append({"target": f"seed studies (Tables 2-4) wall <= {STUDY_WALL_TARGET:g} s", "measured": part,
                        "unit": " s", "pass": part <= STUDY_WALL_TARGET})
        targets.append({"target": f"whole `pysim reproduce` wall <= {STUDY_WALL_TARGET:g} s",
                        "measured": study["wall_seconds"], "unit": " s",
                        "pass": study["wall_seconds"] <= STUDY_WALL_TARGET})
        targets.append({"target": f"seed study peak memory < {STUDY_MEMORY_TARGET:g} MiB",
                        "measured": study["peak_pss_mib"], "unit": " MiB",
                        "pass": study["peak_pss_mib"] < STUDY_MEMORY_TARGET})

    print("parallel sweep on 1 and 2 processes ...", flush=True)
    one, two = parallel_sweep(1), parallel_sweep(2)
    speedup = {"workload": f"{len(SWEEP_OMEGAS)} frequencies x {SWEEP_PERIODS} periods, exact integrator",
               "wall_1": one, "wall_2": two, "speedup": one / two}
    data["parallel_sweep"] = speedup
    targets.append({"target": f"1 -> 2 cores speed-up >= {SPEEDUP_TARGET:g}x (sweep)",
                    "measured": one / two, "unit": "x", "pass": one / two >= SPEEDUP_TARGET})
    data["targets"] = targets

    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(data, indent=2) + "\n")

    _print_summary(data)
    print(f"wrote {out}")
    return data
