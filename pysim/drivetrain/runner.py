"""Run a drivetrain case on an engine and write its time series.

:func:`run_case` writes the SSP package of the case (the three FMUs and
``SystemStructure.ssd``), runs it on one engine with a fixed communication
step and returns the sampled signals; :func:`write_csv` stores them.
"""

from __future__ import annotations

import csv
from collections.abc import Callable
from pathlib import Path

from pysim.drivetrain.cases import Case
from pysim.drivetrain.drivetrain import BUILD, SIGNALS, drivetrain_system
from pysim.drivetrain.engines import RunResult, run, signal_key
from pysim.drivetrain.ssp import SspPackage, write_ssp


def write_package(case: Case, directory: Path, solver: str = "exact", build: Path = BUILD) -> SspPackage:
    """The case's SSP package in ``directory``, with the FMUs of ``build`` (``build/fmi3``: the FMI 3.0 ones)."""
    return write_ssp(drivetrain_system(case, solver, build), directory)


def run_case(case: Case, engine: str, step: float, stop: float, directory: Path, solver: str = "exact",
             progress: Callable[[float], None] | None = None, build: Path = BUILD) -> RunResult:
    """Run ``case`` on ``engine`` with communication step ``step`` up to ``stop`` (s), FMUs from ``build``."""
    package = write_package(case, directory, solver, build)
    return run(engine, package, SIGNALS, step, stop, progress)


def write_csv(result: RunResult, path: Path) -> None:
    """Time and every sampled signal, one row per communication point."""
    keys = [signal_key(s) for s in SIGNALS]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time"] + keys)
        for k, t in enumerate(result.time):
            w.writerow([repr(float(t))] + [repr(float(result[key][k])) for key in keys])
