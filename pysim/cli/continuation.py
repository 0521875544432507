"""``pysim continue``: branches of periodic orbits in one parameter, from the stable orbits at both ends of
the range or from one orbit (``--period``, ``--x0``, ``--v0`` at ``--from``); branch files and figure."""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

from pysim.cli.options import UsageError, lengths_from, output_folder, refuse_rectangle_parameter, system_from
from pysim.cli.orbit import refined
from pysim.cli.parser import CONTINUATION_DEFAULTS
from pysim.params import ParameterError
from pysim.studies.branchstudy import run_continuation

#: Exit status of a run that the wall-clock safety stop ended (files written and flagged incomplete).
INCOMPLETE_EXIT = 3


def run(args) -> int:
    if args.x0 is None and args.v0 is None and args.period is None:
        single = False
        args.x0 = args.v0 = 0.0
    else:
        single = True
        args.x0 = 0.0 if args.x0 is None else args.x0
        args.v0 = 0.0 if args.v0 is None else args.v0
    system = system_from(args)
    lengths = lengths_from(args)
    refuse_rectangle_parameter(system, "--param", args.param)
    lo, hi = getattr(args, "from"), args.to
    if lo == hi:
        raise UsageError(f"--from {lo:g} --to {hi:g}: the range is empty; give two different values")
    for option, value in (("--from", lo), ("--to", hi)):
        try:
            system.with_value(args.param, value)
        except ParameterError as exc:
            raise UsageError(f"{option}: {exc}") from None
    try:
        settings = replace(CONTINUATION_DEFAULTS, ds_max=args.ds_max, ds=min(CONTINUATION_DEFAULTS.ds, args.ds_max),
                           max_period=args.max_period, max_branches=args.max_branches, max_points=args.max_points,
                           jacobian=args.jacobian)
    except ValueError as exc:
        raise UsageError(f"--ds-max/--max-period: {exc}") from None
    out = output_folder(Path(args.out or f"results/continue_{args.param}"), "--out")
    starts = None
    if single:
        start_system = system.with_value(args.param, lo)
        starts = [refined(start_system, args)]
    run = run_continuation(system, args.param, (lo, hi), out, starts=starts, search=lengths, settings=settings,
                           time_limit=args.time_limit, cloud_points=args.cloud_points, jobs=args.jobs)
    counts: dict[str, int] = {}
    for branch in run.branches:
        for e in branch.events:
            counts[e.kind] = counts.get(e.kind, 0) + 1
    print(f"{len(run.branches)} branches, {sum(len(b.points) for b in run.branches)} points, "
          f"{run.wall_time:.1f} s; events: " + (", ".join(f"{k} {v}" for k, v in sorted(counts.items())) or "none"))
    print("wrote " + ", ".join(run.files.values()))
    if run.incomplete:
        print(f"incomplete: the --time-limit {args.time_limit:g} s safety stop ended the run (flag 'incomplete' "
              "in branches.json); rerun with a longer limit for the full result", file=sys.stderr)
        return INCOMPLETE_EXIT
    return 0
