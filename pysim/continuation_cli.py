"""Command line of the periodic-orbit tools: ``pysim orbit --refine`` and ``pysim continue``.

:func:`add_parsers` adds ``continue`` to the ``pysim`` subcommands and the
``--refine`` option (with ``--period`` and ``--json``) to ``orbit``; the
options and error conventions are those of :mod:`pysim.cli` (a user mistake
is one line naming the option, exit status 2).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

from .continuation import ContinuationSettings
from .params import MODEL_PARAMETERS, ParameterError
from .shooting import JACOBIAN_METHODS, MAX_PERIOD, ShootingError, orbit_from_run

DEFAULT_SETTINGS = ContinuationSettings()
#: Seconds a ``pysim continue`` run may spend on its branches by default.
DEFAULT_TIME_LIMIT = 900.0


def _period(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if not 1 <= value <= MAX_PERIOD:
        raise argparse.ArgumentTypeError(f"{value} is not allowed: a period from 1 to {MAX_PERIOD}")
    return value


def _positive(text: str) -> float:
    from .cli import _finite

    value = _finite(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: must be > 0")
    return value


# ---------------------------------------------------------------- orbit --refine
def _refined(system, args):
    """The refined orbit the options ask for (see :func:`pysim.shooting.orbit_from_run`)."""
    from .cli import UsageError

    try:
        return orbit_from_run(system, args.x0, args.v0, args.period)
    except ShootingError as exc:
        raise UsageError(f"--x0/--v0/--period: {exc}") from None


def cmd_orbit_refine(args) -> int:
    """``pysim orbit --refine``: Newton shooting from the run's last Poincaré point, then print the orbit."""
    from .cli import _system

    system = _system(args)
    orbit = _refined(system, args)
    record = orbit.to_dict()
    if args.json:
        print(json.dumps(record))
        return 0
    print(f"period-{orbit.period} orbit (minimal period {orbit.minimal_period}), {orbit.stability}, impact type "
          f"{orbit.impact}; Jacobian from {'the FMU outputs' if orbit.jacobian == 'fmu' else 'finite differences'}")
    print("Poincaré points (X, V) at tau = 0, T, ...:")
    for x, v in orbit.points:
        print(f"  {x: .15f} {v: .15f}")
    print("Floquet multipliers: " + ", ".join(f"{m.real:.12g}{m.imag:+.12g}i (|mu| {abs(m):.12g})"
                                              for m in orbit.multipliers))
    print(f"Floquet exponent log max|mu| / (nT) = {orbit.floquet_exponent:.12g}; X in [{orbit.x_min:.12f}, "
          f"{orbit.x_max:.12f}]; contact crossings per orbit {orbit.contact_changes}")
    print("Newton residuals |P^n(x) - x|: " + ", ".join(f"{r:.3e}" for r in orbit.residuals))
    return 0


# ---------------------------------------------------------------- continue
def cmd_continue(args) -> int:
    """``pysim continue``: branches from the stable orbits at both ends (or from one start), files and figure."""
    from .branchstudy import run_continuation
    from .cli import UsageError, _system, output_folder

    if args.x0 is None and args.v0 is None and args.period is None:
        single = False
        args.x0 = args.v0 = 0.0
    else:
        single = True
        args.x0 = 0.0 if args.x0 is None else args.x0
        args.v0 = 0.0 if args.v0 is None else args.v0
    system = _system(args)
    lo, hi = getattr(args, "from"), args.to
    if lo == hi:
        raise UsageError(f"--from {lo:g} --to {hi:g}: the range is empty; give two different values")
    for option, value in (("--from", lo), ("--to", hi)):
        try:
            system.with_value(args.param, value)
        except ParameterError as exc:
            raise UsageError(f"{option}: {exc}") from None
    try:
        settings = replace(DEFAULT_SETTINGS, ds_max=args.ds_max, ds=min(DEFAULT_SETTINGS.ds, args.ds_max),
                           max_period=args.max_period, max_branches=args.max_branches, jacobian=args.jacobian)
    except ValueError as exc:
        raise UsageError(f"--ds-max/--max-period: {exc}") from None
    out = output_folder(Path(args.out or f"results/continue_{args.param}"), "--out")
    starts = None
    if single:
        start_system = system.with_value(args.param, lo)
        starts = [_refined(start_system, args)]
    run = run_continuation(system, args.param, (lo, hi), out, starts=starts, settings=settings,
                           time_limit=args.time_limit, cloud_points=args.cloud_points, jobs=args.jobs)
    counts: dict[str, int] = {}
    for branch in run.branches:
        for e in branch.events:
            counts[e.kind] = counts.get(e.kind, 0) + 1
    print(f"{len(run.branches)} branches, {sum(len(b.points) for b in run.branches)} points, "
          f"{run.wall_time:.1f} s; events: " + (", ".join(f"{k} {v}" for k, v in sorted(counts.items())) or "none"))
    print("wrote " + ", ".join(run.files.values()))
    return 0


def add_parsers(sub) -> None:
    """Add ``continue`` to the subcommands and ``--refine`` to ``orbit`` (``sub``: pysim's subparsers)."""
    from .cli import _finite, _jobs_option, _model_options, _non_negative_int, _positive_int, _run_options

    orbit = sub.choices["orbit"]
    g = orbit.add_argument_group("periodic orbit (Newton shooting on P^n(x) = x)")
    g.add_argument("--refine", action="store_true",
                   help="refine the periodic orbit the run lands on; print points, multipliers, stability")
    g.add_argument("--period", type=_period, default=None,
                   help="period n of the orbit to refine (default: the run's classified period)")
    g.add_argument("--json", action="store_true", help="with --refine: print one JSON object")
    show = orbit.get_default("func")
    orbit.set_defaults(func=lambda args: cmd_orbit_refine(args) if args.refine else show(args))

    p = sub.add_parser("continue", help="follow branches of periodic orbits in one parameter (bifurcations)")
    _model_options(p)
    _run_options(p, classified=False)
    p.set_defaults(x0=None, v0=None)  # None: start from the stable orbits at both ends of the range
    p.add_argument("--param", required=True, choices=MODEL_PARAMETERS, help="the continuation parameter")
    p.add_argument("--from", type=_finite, required=True, help="one end of the range (start of --x0/--v0 runs)")
    p.add_argument("--to", type=_finite, required=True, help="the other end")
    p.add_argument("--period", type=_period, default=None,
                   help="start from one period-n orbit (the run from --x0, --v0 at --from) instead of the "
                        "stable orbits at both ends")
    p.add_argument("--max-period", type=_period, default=16, help="branch switching stops at this period")
    p.add_argument("--max-branches", type=_positive_int, default=40, help="branches per run")
    p.add_argument("--ds-max", type=_positive, default=DEFAULT_SETTINGS.ds_max,
                   help="largest arclength step (parameter scaled by the range)")
    p.add_argument("--jacobian", choices=JACOBIAN_METHODS, default="auto",
                   help="monodromy from the FMU's Jacobian outputs or from central differences")
    p.add_argument("--time-limit", type=_positive, default=DEFAULT_TIME_LIMIT, help="seconds for the branches")
    p.add_argument("--cloud-points", type=_non_negative_int, default=201,
                   help="parameter values of the brute-force background cloud (0: none)")
    _jobs_option(p)
    p.add_argument("--out", help="output folder (default results/continue_<param>)")
    p.set_defaults(func=cmd_continue)
