"""Command line of two-parameter charts: ``pysim chart``.

``pysim chart --x Omega 0.7 1.7 --nx 400 --y zeta 0 0.025 --ny 250`` writes
``chart.nc`` (NetCDF, read by ``xarray.open_dataset``) and the motion, LLE
and impact maps into ``--out``. It runs on the local pool, ``--cluster
local:N`` or ``--scheduler ADDRESS`` and resumes an interrupted run of the
same command (:mod:`pysim.scaleout`). Options and error conventions are those
of :mod:`pysim.cli`.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from .chart import Axis, ChartSpec, run_chart
from .params import MODEL_PARAMETERS, ParameterError
from .scaleout import resumable_run
from .sweep import START_MODES

#: Default output folder.
DEFAULT_OUT = "results/chart"


def _axis(option: str, spec: list[str], count: int) -> Axis:
    from .cli import UsageError, _finite

    name, lo, hi = spec
    if name not in MODEL_PARAMETERS:
        raise UsageError(f"{option} {name}: not a model parameter; allowed: {', '.join(MODEL_PARAMETERS)}")
    try:
        return Axis(name, _finite(lo), _finite(hi), count)
    except (argparse.ArgumentTypeError, ParameterError) as exc:
        raise UsageError(f"{option} {' '.join(spec)} (n = {count}): {exc}") from None


def cmd_chart(args) -> int:
    from .chartplot import chart_figures
    from .cli import UsageError, _system, output_folder

    system = _system(args)
    try:
        spec = ChartSpec(_axis("--x", args.x, args.nx), _axis("--y", args.y, args.ny), args.start_mode, args.probe)
        spec.check(system)
    except ParameterError as exc:
        raise UsageError(f"--x/--y: {exc}") from None
    out = output_folder(Path(args.out or DEFAULT_OUT), "--out")
    t0 = time.perf_counter()
    with resumable_run(args, out):
        result = run_chart(system, spec, out / "chart.nc")
    figures = chart_figures(result.path, out, args.format)
    state = "complete" if result.complete else "INTERRUPTED (rerun the same command to resume)"
    print(f"{spec.x.n}x{spec.y.n} chart ({spec.x.name} x {spec.y.name}), {state}, {time.perf_counter() - t0:.1f} s; "
          + ", ".join(f"{k} {v}" for k, v in result.counts.items()))
    print(f"wrote {result.path}, " + ", ".join(str(p) for p in figures))
    return 0 if result.complete else 130


def add_parsers(sub) -> None:
    """Add ``chart`` to the ``pysim`` subcommands."""
    from .cli import _many_points_options, _model_options, _positive_int, _run_options

    p = sub.add_parser("chart", help="two-parameter chart (motion type, LLE, impact type per cell)")
    _model_options(p)
    _run_options(p)
    g = p.add_argument_group("grid")
    g.add_argument("--x", nargs=3, required=True, metavar=("PARAM", "LO", "HI"), help="horizontal axis")
    g.add_argument("--nx", type=_positive_int, required=True, help="cells along x (>= 2)")
    g.add_argument("--y", nargs=3, required=True, metavar=("PARAM", "LO", "HI"), help="vertical axis")
    g.add_argument("--ny", type=_positive_int, required=True, help="cells along y (>= 2)")
    g.add_argument("--start-mode", choices=START_MODES, default=START_MODES[0],
                   help="zero initial conditions per cell, or continuation along each row (increasing x)")
    g.add_argument("--probe", action="store_true", help="flag sensitivity to initial conditions per cell")
    _many_points_options(p, DEFAULT_OUT)
    p.set_defaults(func=cmd_chart)
