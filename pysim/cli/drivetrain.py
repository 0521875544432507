"""``pysim drivetrain --engine NAME --step H --stop T``: a drivetrain case on a third-party engine.

Writes the time series (CSV) and the figure (PNG), with a progress bar over simulated time.
"""

from __future__ import annotations

import argparse
import sys

from tqdm import tqdm

from pysim.cli.options import UsageError, output_folder
from pysim.cli.request_size import MEMORY_SHARE, available_memory
from pysim.drivetrain.cases import CASES
from pysim.drivetrain.engines import MIN_STEP, EngineError
from pysim.drivetrain.figure import drivetrain_figure
from pysim.drivetrain.runner import run_case, write_csv


def run(args: argparse.Namespace) -> int:
    """Run the case the options name; the exit status."""
    case = CASES[args.case]()
    step = args.step or case.params.gear.mesh_period / 64
    stop = args.stop or case.stop
    smallest = MIN_STEP.get(args.engine, 0.0)
    if step < smallest:
        shown = f"{smallest:g}".replace("e-0", "e-")
        raise UsageError(f"--step {step:g} is not allowed with --engine {args.engine}, whose smallest step is "
                         f"{shown} s: use --step >= {shown}")
    n = round(stop / step)
    if n < 1 or abs(n * step - stop) > 1e-9 * stop:
        raise UsageError(f"--stop {stop} must be a whole number of steps of --step {step}")
    # a lower bound of what the run keeps: the time and one signal per communication point, 8 bytes each
    kept, memory = 16.0 * n, available_memory()
    if kept > MEMORY_SHARE * memory and not args.force:
        raise UsageError(f"--step {step:g}: --stop {stop:g} s is {n:.3g} communication steps, whose samples need "
                         f"at least {kept / 2**30:,.3g} GiB of memory ({memory / 2**30:,.1f} GiB available); "
                         "use a larger --step, or add --force to run it anyway")
    output_folder(args.out, "--out")
    stem = f"{args.case}_{args.engine}_{args.solver}"
    with tqdm(total=stop, unit="s", desc=f"{args.engine} {args.case}", bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} s") as bar:
        def progress(t: float) -> None:
            bar.n = min(t, stop)
            bar.refresh()
        try:
            result = run_case(case, args.engine, step, stop, args.out / f"{stem}_ssp", args.solver, progress)
        except EngineError as e:
            failure = e
        else:
            failure = None
    if failure is not None:  # after the bar is closed, so the error starts its own line
        print(f"pysim: error: {failure}", file=sys.stderr)
        return 1
    csv_path, png_path = args.out / f"{stem}.csv", args.out / f"{stem}.png"
    write_csv(result, csv_path)
    drivetrain_figure(result, case.params, png_path,
                      f"Drivetrain, {args.case} case, {args.engine}, step {step:.4g} s, {args.solver} gear solver")
    print(f"wrote {csv_path} and {png_path} ({len(result.time)} steps, {result.wall:.2f} s of stepping)")
    return 0
