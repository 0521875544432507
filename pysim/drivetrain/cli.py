"""Command line: ``pysim drivetrain --engine NAME --step H --stop T`` (or ``python -m pysim.drivetrain``).

Runs a drivetrain case on a third-party engine, writes the time series
(CSV) and the figure (PNG), with a progress bar over simulated time.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tqdm import tqdm

from pysim.cli import UsageError, output_folder
from pysim.drivetrain.cases import CASES
from pysim.drivetrain.drivetrain import SOLVERS
from pysim.drivetrain.engines import ENGINES, EngineError
from pysim.drivetrain.figure import drivetrain_figure
from pysim.drivetrain.runner import run_case, write_csv


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{text} must be a positive finite number")
    return value


def add_arguments(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The drivetrain command's options (shared by ``pysim drivetrain`` and ``python -m pysim.drivetrain``)."""
    p.add_argument("--engine", choices=sorted(ENGINES), default="libcosim", help="co-simulation engine")
    p.add_argument("--case", choices=sorted(CASES), default="startup", help="drivetrain case")
    p.add_argument("--solver", choices=sorted(SOLVERS), default="exact", help="SpurGearTorsional's integrator")
    p.add_argument("--step", type=_positive, help="communication step in s (default: mesh period / 64)")
    p.add_argument("--stop", type=_positive, help="stop time in s (default: the case's horizon)")
    p.add_argument("--out", type=Path, default=Path("results/drivetrain"), help="output folder")
    return p


def parser() -> argparse.ArgumentParser:
    return add_arguments(argparse.ArgumentParser(prog="python -m pysim.drivetrain",
                                                 description=__doc__.split("\n\n")[0]))


def main(argv: list[str] | None = None) -> int:
    try:
        return run(parser().parse_args(argv))
    except UsageError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


def run(args: argparse.Namespace) -> int:
    """Run the case the options name; the exit status."""
    case = CASES[args.case]()
    step = args.step or case.params.gear.mesh_period / 64
    stop = args.stop or case.stop
    n = round(stop / step)
    if n < 1 or abs(n * step - stop) > 1e-9 * stop:
        raise UsageError(f"--stop {stop} must be a whole number of steps of --step {step}")
    output_folder(args.out, "--out")
    stem = f"{args.case}_{args.engine}_{args.solver}"
    with tqdm(total=stop, unit="s", desc=f"{args.engine} {args.case}", bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} s") as bar:
        def progress(t: float) -> None:
            bar.n = min(t, stop)
            bar.refresh()
        try:
            result = run_case(case, args.engine, step, stop, args.out / f"{stem}_ssp", args.solver, progress)
        except EngineError as e:
            print(f"error: {e}", file=sys.stderr)
            return 1
    csv_path, png_path = args.out / f"{stem}.csv", args.out / f"{stem}.png"
    write_csv(result, csv_path)
    drivetrain_figure(result, case.params, png_path,
                      f"Drivetrain, {args.case} case, {args.engine}, step {step:.4g} s, {args.solver} gear solver")
    print(f"wrote {csv_path} and {png_path} ({len(result.time)} steps, {result.wall:.2f} s of stepping)")
    return 0

