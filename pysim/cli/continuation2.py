"""``pysim continue2 --branches results/continuation_omega/branches.json``: period-doubling, fold and grazing
curves in two parameters, started from the events of one-parameter continuation; ``curves.csv``,
``curves.json``, and with ``--chart`` the curves over the chart's motion map and ``CURVES.md`` (which
chart boundaries each curve explains). Each curve is one point of a resumable run: an interrupted run
rerun into the same ``--out`` computes only the missing curves and writes the same files."""

from __future__ import annotations

import hashlib
import time
from dataclasses import replace
from pathlib import Path

import xarray as xr

from pysim.cli.options import UsageError, output_folder
from pysim.cli.parser import CURVES_OUT
from pysim.cli.resumable import resumable_run
from pysim.dynamics.curves.follow import CurveSettings
from pysim.fmu.session import fmu_file
from pysim.params import ParameterError
from pysim.plots.curves import curves_over_chart
from pysim.runs.atomic import atomic_path
from pysim.runs.resumable import code_digest, fmu_digest
from pysim.studies.curves import StartsError, compute_curves, starts_from_branches, write_curves
from pysim.studies.curves_report import curves_section
from pysim.system import GearSystem


def _box(args, base) -> tuple[tuple[float, float], tuple[float, float]]:
    lo1, hi1, lo2, hi2 = args.box
    box = ((min(lo1, hi1), max(lo1, hi1)), (min(lo2, hi2), max(lo2, hi2)))
    for name, (lo, hi) in zip(args.params, box):
        if not hi > lo:
            raise UsageError(f"--box: the range of {name} ({lo:g} to {hi:g}) is empty; give two different values")
        for value in (lo, hi):
            try:
                base.with_value(name, value)
            except ParameterError as exc:
                raise UsageError(f"--box: {exc}") from None
    return box


def _chart(path: Path | None, params) -> xr.Dataset | None:
    if path is None:
        return None
    try:
        with xr.open_dataset(path) as ds:
            ds = ds.load()
    except (OSError, ValueError) as exc:
        raise UsageError(f"--chart {path}: not a chart file of `pysim chart` ({exc})") from None
    if "motion" not in ds or tuple(reversed(ds["motion"].dims)) != tuple(params):
        raise UsageError(f"--chart {path}: not a chart over ({', '.join(params)}) (x, y) of `pysim chart`")
    return ds


def run(args) -> int:
    if args.params[0] == args.params[1]:
        raise UsageError(f"--params {' '.join(args.params)}: give two different parameters")
    if not fmu_file().is_file():
        raise UsageError(f"the FMU {fmu_file()} does not exist: build it with `make fmu` (or set SPURGEAR_FMU)")
    try:
        settings = replace(CurveSettings(), max_steps=args.max_steps, ds_max=args.ds_max,
                           ds=min(CurveSettings.ds, args.ds_max), ds_min=min(CurveSettings.ds_min, args.ds_max))
    except ValueError as exc:
        raise UsageError(f"--max-steps/--ds-max: {exc}") from None
    chart = _chart(args.chart, args.params)
    out = output_folder(Path(args.out or CURVES_OUT), "--out")
    params = tuple(args.params)
    try:
        base_params, _, _ = starts_from_branches(args.branches, params, (1.0, 1.0), tuple(args.periods))
        box = _box(args, base_params)
        scales = (box[0][1] - box[0][0], box[1][1] - box[1][0])
        base_params, tasks, skipped = starts_from_branches(args.branches, params, scales, tuple(args.periods),
                                                           tuple(args.kinds))
    except StartsError as exc:
        raise UsageError(f"--branches: {exc}") from None
    system = GearSystem(base_params)
    t0 = time.perf_counter()
    identity = {"command": "continue2", "branches": hashlib.sha256(args.branches.read_bytes()).hexdigest(), "params": list(params),
                "box": [list(b) for b in box], "periods": list(args.periods), "kinds": list(args.kinds),
                "settings": repr(settings), "jacobian": args.jacobian, "fmu": fmu_digest(), "code": code_digest()}
    with resumable_run(args, out, identity=identity):
        curves, failures = compute_curves(system, tasks, box, settings, args.jacobian, jobs=args.jobs)
    meta = {"branches": str(args.branches), "base": base_params.as_dict(), "params": list(params),
            "box": [list(b) for b in box], "periods": list(args.periods), "kinds": list(args.kinds),
            "settings": repr(settings), "starts": len(tasks), "local_extreme_grazings_not_continued": skipped,
            "failures": failures, "fmu_sha256_16": fmu_digest(), "code_sha256_16": code_digest()}
    files = [str(p) for p in write_curves(curves, out, meta)]
    if chart is not None:
        files.append(str(curves_over_chart(chart, curves, out / f"curves.{args.format}",
                                           f"bifurcation curves of periods {', '.join(map(str, args.periods))} "
                                           f"over {args.chart}")))
        with atomic_path(out / "CURVES.md") as partial:
            partial.write_text(curves_section(chart, curves, str(args.chart)))
        files.append(str(out / "CURVES.md"))
    counts: dict[str, int] = {}
    for c in curves:
        counts[c.spec.kind] = counts.get(c.spec.kind, 0) + 1
    n_codim2 = sum(len(c.codim2) for c in curves)
    print(f"{len(tasks)} starts, {len(curves)} distinct curves ("
          + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())) + f"), {n_codim2} codimension-two points, "
          f"{len(failures)} starts failed, {skipped} local-extreme grazings not continued; "
          f"{time.perf_counter() - t0:.1f} s")
    print("wrote " + ", ".join(files))
    return 0
