"""``pysim drivetrain-study``: the drivetrain's convergence study (errors and orders against the monolithic
reference, per engine and step), or with ``--cost`` SpurGearTorsional's cost per communication step."""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict

from pysim.cli.options import output_folder
from pysim.drivetrain import cases
from pysim.drivetrain.study import MASTERS, STEPS_PER_PERIOD, convergence, markdown_table, step_cost


def run(args: argparse.Namespace) -> int:
    output_folder(args.out, "--out")
    case = cases.CASES[args.case]()
    if args.cost:
        engines = [e for e in args.engines if e not in MASTERS]
        lines = ["| engine | gear solver | wall per communication step (us) |", "|---|---|---|"]
        lines += [f"| {e} | {s} | {c * 1e6:.1f} |" for e, s, c in step_cost(case, engines, args.out / "work")]
        (args.out / "step_cost.md").write_text("\n".join(lines) + "\n")
        print("\n".join(lines))
        return 0
    t0 = time.perf_counter()
    rows = convergence(case, args.engines, STEPS_PER_PERIOD, args.out / "work", args.solver, args.periods,
                       args.fmi)
    table = markdown_table(rows)
    stem = "_".join(["convergence"] + ([args.case] if args.case != "periodic" else [])
                    + (["fmi3"] if args.fmi == "3.0" else []) + [args.solver])
    (args.out / f"{stem}.md").write_text(table + "\n")
    (args.out / f"{stem}.json").write_text(json.dumps([asdict(r) for r in rows], indent=1))
    print(table)
    print(f"study wall time {time.perf_counter() - t0:.1f} s")
    return 0
