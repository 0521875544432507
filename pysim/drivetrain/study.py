"""Convergence of the drivetrain co-simulation against the monolithic reference.

Engines: libcosim, Ecos and the container (all hold inputs over a step) and,
for first-order hold through the FMUs' input derivatives, the extrapolating
Jacobi master of :mod:`pysim.drivetrain.extrapolating`; on the FMI 3.0 FMUs
(``build/fmi3/``) the event master of :mod:`pysim.drivetrain.events`, whose steps
end at every event the gear pair reports (``fmi3-events``), and the same master
with event mode off (``fmi3-hold``).

For each engine and communication step ``Tm / n`` the study runs the case,
integrates the reference at the engine's own communication points and
measures the largest error of the speeds ``w1``, ``w2`` and of the mesh force
over the horizon; the observed order is ``log2`` of the error ratio between
successive halvings.  The mesh force jumps at the stiffness switches, and a
communication point that lands on a switch is "on" it within different
rounding slacks in the FMU and in the reference, so samples within
``1e-6 Tm`` of a switch are left out of the mesh force's error.

The energy balance of a co-simulation run is evaluated from its samples:
``E(t) - E(0)`` (kinetic, mesh spring, shaft spring) against the work of the
motor and of the transmission error, the energy the stiffness switches put
into the mesh spring, the work against the load torque and the dissipation
(mesh damper, load friction), the integrals by the trapezoidal rule.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pysim.drivetrain.cases import Case
from pysim.drivetrain.drivetrain import BUILD, SIGNALS, drivetrain_system, fmu_path
from pysim.drivetrain.engines import RunResult, run
from pysim.drivetrain.events import run_events
from pysim.drivetrain.extrapolating import run_extrapolating
from pysim.drivetrain.reference import SWITCH_SLACK, TWIST, I, simulate, stiffness_vec
from pysim.drivetrain.runner import run_case
from pysim.drivetrain.ssp import write_ssp
from pysim.drivetrain.system import Component, System
from pysim.system import SOLVERS

#: Communication steps per mesh period of the full study (Tm/8 ... Tm/512).
STEPS_PER_PERIOD = (8, 16, 32, 64, 128, 256, 512)
#: The Jacobi master of :mod:`pysim.drivetrain.extrapolating`, with and without input derivatives.
JACOBI_MASTERS = ("jacobi-extrapolating", "jacobi-hold")
#: The FMI 3.0 master of :mod:`pysim.drivetrain.events`, with event mode and early return and without.
EVENT_MASTERS = ("fmi3-events", "fmi3-hold")
#: The masters written here (no engine).
MASTERS = JACOBI_MASTERS + EVENT_MASTERS
#: Where ``make fmu`` puts the FMI 3.0 FMUs.
FMI3_BUILD = BUILD / "fmi3"
#: The engines and masters of the convergence study by default.
ENGINES_STUDIED = ("libcosim", "ecos", "container", "jacobi-extrapolating")
#: Distance (fraction of Tm) from a stiffness switch under which a sample is left out of the mesh force error.
SWITCH_EXCLUSION = 1e-6


@dataclass(frozen=True)
class ErrorRow:
    """Errors of one run against the reference.

    Attributes
    ----------
    engine, solver : str
    steps_per_period : int
    step : float
        Communication step (s).
    w1, w2 : float
        Largest speed errors (rad/s).
    Fmesh : float
        Largest mesh force error (N), samples on switches left out.
    energy_residual : float
        Largest energy balance residual over the run relative to the motor work.
    energy_floor : float
        The same residual evaluated from the reference's samples at the same
        times: the trapezoidal rule's own error, below which a run's residual
        says nothing about the co-simulation.
    wall_per_step : float
        Wall-clock seconds of stepping per communication step (whole system).
    """

    engine: str
    solver: str
    steps_per_period: int
    step: float
    w1: float
    w2: float
    Fmesh: float
    energy_residual: float
    energy_floor: float
    wall_per_step: float


def _off_switch(case: Case, t: np.ndarray) -> np.ndarray:
    g = case.params.gear
    s = t / g.mesh_period
    frac = s - np.floor(s)
    near = np.minimum(np.minimum(frac, 1.0 - frac), np.abs(frac - (g.eps - 1.0)))
    return near > SWITCH_EXCLUSION


def _trapezoid(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = np.zeros_like(y)
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))
    return out


def energy_residual(case: Case, result: RunResult, initial: dict[str, float]) -> float:
    """Largest energy balance residual of a co-simulation run, relative to the motor work."""
    p = case.params
    g, s = p.gear, p.shaft
    t = np.concatenate([[0.0], result.time])

    def col(key: str) -> np.ndarray:
        return np.concatenate([[initial[key]], result[key]])

    w1, w2, wl, x, v = (col(k) for k in ("gear.w1", "gear.w2", "shaft.wL", "gear.x", "gear.v"))
    kh = stiffness_vec(p, t)  # the same switch convention as the switch energy below
    twist, fmesh, tau_m = col("shaft.twist"), col("gear.Fmesh"), col("motor.tau")
    f = np.where(x > g.bh, x - g.bh, np.where(x < -g.bh, x + g.bh, 0.0))
    energy = 0.5 * (g.I1 * w1 ** 2 + g.I2 * w2 ** 2 + s.J * wl ** 2) + 0.5 * kh * f ** 2 + 0.5 * s.c * twist ** 2
    de = g.ea * g.omega_h * np.cos(g.omega_h * t + g.phi)
    supplied = _trapezoid(tau_m * w1, t) + _trapezoid(-fmesh * de, t)
    lost = _trapezoid(s.TL * wl + s.d * wl ** 2 + g.ch * v ** 2, t)
    # energy the stiffness switches put into the mesh spring, f at each switch interpolated from the samples
    switches = []
    n = 0
    t_end = t[-1] + SWITCH_SLACK * g.mesh_period
    while n * g.mesh_period <= t_end:
        for offset, jump in ((0.0, g.a + g.b), ((g.eps - 1.0), -(g.a + g.b))):
            ts = (n + offset) * g.mesh_period
            if 0.0 < ts <= t_end:
                switches.append((ts, g.km * jump))
        n += 1
    w_k = np.zeros_like(t)
    for ts, dk in switches:
        fs = float(np.interp(ts, t, f))
        w_k[t >= ts - SWITCH_SLACK * g.mesh_period] += 0.5 * dk * fs * fs
    residual = (energy - energy[0]) - (supplied + w_k - lost)
    return float(np.abs(residual).max() / max(abs(supplied[-1]), 1e-300))


def initial_signals(case: Case) -> dict[str, float]:
    """The sampled signals at t = 0 (engines report only after the first step)."""
    ref = simulate(case.params, case.initial_state, 0.0, [0.0]).signals()
    return {"gear.w1": ref["w1"][0], "gear.w2": ref["w2"][0], "shaft.wL": ref["wL"][0], "gear.x": ref["x"][0],
            "gear.v": ref["v"][0], "shaft.twist": ref["twist"][0],
            "gear.Fmesh": ref["Fmesh"][0], "motor.tau": ref["tau1"][0]}


def compare(case: Case, result: RunResult, solver: str, steps_per_period: int) -> ErrorRow:
    """Errors of ``result`` against the reference sampled at the run's communication points."""
    t = result.time
    ref = simulate(case.params, case.initial_state, float(t[-1]), t).signals()
    keep = _off_switch(case, t)
    sampled_reference = RunResult("reference", t, {
        "gear.w1": ref["w1"], "gear.w2": ref["w2"], "shaft.wL": ref["wL"], "gear.x": ref["x"], "gear.v": ref["v"],
        "shaft.twist": ref["twist"], "gear.Fmesh": ref["Fmesh"], "motor.tau": ref["tau1"]}, 0.0)
    initial = initial_signals(case)
    return ErrorRow(
        engine=result.engine, solver=solver, steps_per_period=steps_per_period,
        step=case.params.gear.mesh_period / steps_per_period,
        w1=float(np.abs(result["gear.w1"] - ref["w1"]).max()),
        w2=float(np.abs(result["gear.w2"] - ref["w2"]).max()),
        Fmesh=float(np.abs(result["gear.Fmesh"] - ref["Fmesh"])[keep].max()),
        energy_residual=energy_residual(case, result, initial),
        energy_floor=energy_residual(case, sampled_reference, initial),
        wall_per_step=result.wall / len(t),
    )


def convergence(case: Case, engines: Sequence[str], steps_per_period: Sequence[int], workdir: Path,
                solver: str = "exact", mesh_periods: int | None = None, fmi: str = "2.0") -> list[ErrorRow]:
    """Error rows for every engine and step count; the engines load the FMI ``fmi`` FMUs ("2.0" or "3.0";
    the masters use their own: the Jacobi masters FMI 2.0, the event masters FMI 3.0)."""
    if fmi not in ("2.0", "3.0"):
        raise ValueError(f"fmi = {fmi!r} is not allowed: 2.0 or 3.0")
    build = FMI3_BUILD if fmi == "3.0" else BUILD
    rows = []
    periods = mesh_periods or case.mesh_periods
    stop = periods * case.params.gear.mesh_period
    for engine in engines:
        for n in steps_per_period:
            h = case.params.gear.mesh_period / n
            if engine in EVENT_MASTERS:
                result, _ = run_events(drivetrain_system(case, solver, FMI3_BUILD), SIGNALS, h, stop,
                                       events=engine == "fmi3-events")
            elif engine in JACOBI_MASTERS:
                result = run_extrapolating(drivetrain_system(case, solver), SIGNALS, h, stop,
                                           hold=engine == "jacobi-hold")
            else:
                result = run_case(case, engine, h, stop, workdir / f"{engine}_{n}", solver, build=build)
            rows.append(compare(case, result, solver, n))
    return rows


def orders(rows: Sequence[ErrorRow], field: str) -> dict[tuple[str, int], float]:
    """Observed order log2(e(n) / e(2 n)) per (engine, n) for the error ``field``."""
    out = {}
    by = {(r.engine, r.steps_per_period): getattr(r, field) for r in rows}
    for (engine, n), e in by.items():
        finer = by.get((engine, 2 * n))
        if finer is not None and finer > 0 and e > 0:
            out[(engine, 2 * n)] = math.log2(e / finer)
    return out


def markdown_table(rows: Sequence[ErrorRow]) -> str:
    """The convergence table (one line per run) in Markdown."""
    o_w1, o_f = orders(rows, "w1"), orders(rows, "Fmesh")
    lines = ["| engine | step | w1 error (rad/s) | order | w2 error (rad/s) | Fmesh error (N) | order | "
             "energy residual / motor work | same from reference samples | wall per step (us) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        k = (r.engine, r.steps_per_period)
        fmt = lambda d: f"{d[k]:.2f}" if k in d else ""  # noqa: E731
        lines.append(f"| {r.engine} | Tm/{r.steps_per_period} | {r.w1:.3e} | {fmt(o_w1)} | {r.w2:.3e} | "
                     f"{r.Fmesh:.3e} | {fmt(o_f)} | {r.energy_residual:.2e} | {r.energy_floor:.2e} | "
                     f"{r.wall_per_step * 1e6:.0f} |")
    return "\n".join(lines)


def step_cost(case: Case, engines: Sequence[str], workdir: Path, steps_per_period: int = 64,
              periods: int = 64) -> list[tuple[str, str, float]]:
    """Wall seconds per communication step of SpurGearTorsional alone, per engine and gear solver.

    The gear runs with the constant torques of the case's initial state
    (motor torque kt i, shaft torque -c twist), sampling one output (w1) per
    step, for ``periods`` mesh periods at ``Tm / steps_per_period``.
    """
    gear = drivetrain_system(case).component("gear")
    torques = {"tau1": case.params.motor.kt * float(case.initial_state[I]),
               "tau2": -case.params.shaft.c * float(case.initial_state[TWIST])}
    h = case.params.gear.mesh_period / steps_per_period
    out = []
    for solver, code in SOLVERS.items():
        system = System("Gear", (Component("gear", fmu_path("gear"), dict(gear.parameters, solver=code, **torques)),))
        package = write_ssp(system, workdir / f"cost_{solver}")
        for engine in engines:
            result = run(engine, package, [("gear", "w1")], h, periods * case.params.gear.mesh_period)
            out.append((engine, solver, result.wall / len(result.time)))
    return out
