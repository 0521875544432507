"""Command line: ``python -m pysim`` / ``pysim``.

Subcommands: ``orbit``, ``classify``, ``sweep``, ``impact-map``, ``plot``,
``reproduce`` and ``regression``. A user mistake exits with status 2 and one
line naming what was wrong and what is allowed.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from .params import MODEL_PARAMETERS, GearParams, ParameterError
from .session import FmuError, SolverSettings

DEFAULTS = GearParams()


class UsageError(Exception):
    """A bad argument: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, status 2, no usage dump
        raise UsageError(message)


def _int_at_least(least: int):
    """argparse type: a whole number >= least."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < least:
            raise argparse.ArgumentTypeError(f"{value} is not allowed: must be >= {least}")
        return value

    return parse


_positive_int = _int_at_least(1)
_non_negative_int = _int_at_least(0)


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def _model_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("model parameters (seed Table 1 defaults)")
    for name in MODEL_PARAMETERS:
        g.add_argument(f"--{name}", type=_finite, default=getattr(DEFAULTS, name),
                       help=f"default {getattr(DEFAULTS, name)}")


def _run_options(p: argparse.ArgumentParser, transient: int = 1000, sample: int = 512) -> None:
    g = p.add_argument_group("integration")
    g.add_argument("--solver", choices=("exact", "cvode", "fmpy-me"), default="exact",
                   help="FMU Co-Simulation integrator, or fmpy's Model Exchange driver as a (slow) cross-check")
    g.add_argument("--rtol", type=_finite, default=1e-10, help="CVODE relative tolerance")
    g.add_argument("--atol", type=_finite, default=1e-12, help="CVODE absolute tolerance")
    g.add_argument("--transient", type=_non_negative_int, default=transient, help="periods discarded")
    g.add_argument("--sample", type=_positive_int, default=sample, help="periods sampled")
    g.add_argument("--x0", type=_finite, default=0.0, help="initial X")
    g.add_argument("--v0", type=_finite, default=0.0, help="initial dX/dtau")


def _params(args) -> GearParams:
    return GearParams(**{n: getattr(args, n) for n in MODEL_PARAMETERS})


def _system(args, dense: int = 0):
    from .orbit import OrbitSettings
    from .system import GearSystem

    return GearSystem(_params(args), SolverSettings(args.solver, args.rtol, args.atol),
                      OrbitSettings(args.transient, args.sample, dense))


def _fmt(value) -> str:
    return "null" if value is None else (f"{value:.6g}" if isinstance(value, float) else str(value))


# ---------------------------------------------------------------- commands
def cmd_classify(args) -> int:
    from .analysis import analyse_point

    point = analyse_point(_system(args), args.x0, args.v0, probe=args.probe)
    record = {
        "motion": point.label,
        "period": point.motion.period,
        "lle": point.orbit.lle,
        "impact": point.impact,
        "k01": point.motion.k01,
        "x_min": point.orbit.x_min,
        "x_max": point.orbit.x_max,
        "sensitive": point.sensitive,
        "reason": point.motion.reason,
        "params": _params(args).as_dict(),
    }
    if args.json:
        print(json.dumps(record))
    else:
        print(f"motion {record['motion']}  period {_fmt(record['period'])}  lle {_fmt(record['lle'])}  "
              f"impact {record['impact']}  (X in [{record['x_min']:.4f}, {record['x_max']:.4f}])")
        print(f"evidence: {record['reason']}")
        if point.sensitive is not None:
            print(f"sensitive to initial conditions: {point.sensitive} (perturbed run: {point.probe_label})")
    return 0


def cmd_orbit(args) -> int:
    from .orbit import integrate_orbit

    orbit = integrate_orbit(_system(args, args.dense), args.x0, args.v0)
    print(f"Poincaré points (X, V) at tau = nT, n = {args.transient + 1}..{args.transient + args.sample}:")
    for x, v in orbit.poincare[-min(len(orbit.poincare), args.show):]:
        print(f"  {x: .12f} {v: .12f}")
    print(f"X range over the window: [{orbit.x_min:.12f}, {orbit.x_max:.12f}]; LLE {_fmt(orbit.lle)}; "
          f"contact changes {_fmt(orbit.contact_changes)}; grazings {_fmt(orbit.grazings)}")
    if args.out:
        path = Path(args.out)
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            if orbit.t is not None:
                w.writerow(["tau", "X", "V"])
                w.writerows(zip(orbit.t, orbit.x, orbit.v))
            else:
                w.writerow(["n", "X", "V"])
                for n, (x, v) in enumerate(orbit.poincare, start=args.transient + 1):
                    w.writerow([n, x, v])
        print(f"wrote {path}")
    return 0


def cmd_sweep(args) -> int:
    from . import plots
    from .sweep import run_sweep, save_clouds, sweep_values

    if args.param not in MODEL_PARAMETERS:
        raise UsageError(f"--param {args.param!r} is not a model parameter; allowed: {', '.join(MODEL_PARAMETERS)}")
    values = sweep_values(args.start, args.stop, args.points)
    system = _system(args)
    out = Path(args.out or f"results/sweep_{args.param}")
    t0 = time.perf_counter()
    result = run_sweep(system, args.param, values, start=args.start_mode, direction=args.direction,
                       probe=args.probe, jobs=args.jobs, csv_path=out / "sweep.csv")
    save_clouds(result, out / "poincare.npz", system)
    rows = result.sorted_rows()
    if rows:
        clouds = [result.clouds[(r["direction"], r["value"])] for r in rows]
        plots.bifurcation(np.array([r["value"] for r in rows]), clouds, [r["label"] for r in rows],
                          np.array([np.nan if r["lle"] is None else r["lle"] for r in rows]), args.param,
                          out / f"bifurcation.{args.format}",
                          title=f"{args.param} sweep ({args.start_mode} start)")
    counts: dict[str, int] = {}
    for r in rows:
        counts[r["label"]] = counts.get(r["label"], 0) + 1
    state = "complete" if result.complete else "INTERRUPTED (partial results kept)"
    print(f"{len(rows)} points, {state}, {time.perf_counter() - t0:.1f} s; labels: "
          + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    print(f"wrote {out / 'sweep.csv'}, {out / 'poincare.npz'}, {out / f'bifurcation.{args.format}'}")
    return 0 if result.complete else 130


def cmd_impact_map(args) -> int:
    from . import plots
    from .impactmap import impact_map
    system = _system(args)
    params = system.params
    out = Path(args.out or "results/impact_map")
    t0 = time.perf_counter()
    m = impact_map(system, tuple(args.x_range), tuple(args.v_range), (args.nx, args.nv), jobs=args.jobs)
    out.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out / "impact_map.npz", x0=m.x0, v0=m.v0, impact=m.impact, attractor=m.attractor,
                        labels=m.labels, meta=json.dumps({"params": params.as_dict(), "attractors": m.attractors,
                                                          "complete": m.complete}))
    plots.impact_state_map(m.x0, m.v0, m.impact, out / f"impact_map.{args.format}",
                           title=f"impact states, Omega = {params.Omega}, zeta = {params.zeta}")
    names = [f"#{a['index']} {a['label']} {a['impact']} ({a['count']})" for a in m.attractors]
    plots.attractor_map(m.x0, m.v0, m.attractor, names, out / f"attractors.{args.format}", title="attractors (basins)")
    pct = m.percentages()
    state = "complete" if m.complete else "INTERRUPTED (partial results kept)"
    print(f"{args.nx}x{args.nv} grid, {state}, {time.perf_counter() - t0:.1f} s")
    print("impact types: " + ", ".join(f"{t} {p:.1f}%" for t, p in pct.items()))
    print("attractors: " + "; ".join(names))
    print(f"wrote {out}/impact_map.npz, impact_map.{args.format}, attractors.{args.format}")
    return 0 if m.complete else 130


def cmd_plot(args) -> int:
    from . import plots

    out = Path(args.out or "results/plots")
    if args.kind == "bifurcation":
        from .sweep import load_clouds

        if not args.input:
            raise UsageError("plot bifurcation needs --input FILE (a poincare.npz written by `pysim sweep`)")
        data = load_clouds(Path(args.input))
        off = data["offsets"]
        clouds = [data["points"][off[i]:off[i + 1]] for i in range(len(off) - 1)]
        lle = np.zeros(len(clouds))
        csv_path = Path(args.input).with_name("sweep.csv")
        if csv_path.exists():
            with open(csv_path) as f:
                by_key = {(r["direction"], float(r["value"])): float(r["lle"]) for r in csv.DictReader(f)}
            lle = np.array([by_key.get((d, float(v)), np.nan) for d, v in zip(data["directions"], data["values"])])
        path = plots.bifurcation(data["values"], clouds, list(data["labels"]), lle, data["meta"]["param"],
                                 out / f"bifurcation.{args.format}")
        print(f"wrote {path}")
        return 0
    from .orbit import integrate_orbit

    system = _system(args, args.dense)
    params = system.params
    orbit = integrate_orbit(system, args.x0, args.v0)
    tag = f"Omega={params.Omega:g}, zeta={params.zeta:g}"
    written = [
        plots.phase_portrait(orbit.x, orbit.v, orbit.poincare, out / f"phase.{args.format}", f"phase portrait, {tag}"),
        plots.poincare_map(orbit.poincare, out / f"poincare.{args.format}", f"Poincaré map, {tag}"),
        plots.spectrum(orbit.t, orbit.x, params.Omega, out / f"spectrum.{args.format}", f"spectrum, {tag}"),
        plots.time_history(orbit.t, orbit.x, out / f"time.{args.format}", f"time history, {tag}"),
    ]
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


def cmd_reproduce(args) -> int:
    from .study import reproduce

    return reproduce(Path(args.out), jobs=args.jobs, quick=args.quick)


def cmd_regression(args) -> int:
    from .regression import run_regression

    return run_regression(update=args.update, golden_dir=Path(args.golden), jobs=args.jobs)


# ---------------------------------------------------------------- parser
def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="pysim", description="Spur-gear pair dynamics through the SpurGearPair FMU")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, required=True)

    p = sub.add_parser("classify", help="label the motion at one parameter point")
    _model_options(p)
    _run_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--probe", action="store_true", help="also flag sensitivity to the initial conditions")
    p.set_defaults(func=cmd_classify)

    p = sub.add_parser("orbit", help="Poincaré points and extremes of one orbit")
    _model_options(p)
    _run_options(p, sample=64)
    p.add_argument("--dense", type=_non_negative_int, default=0, help="samples per period of a dense history")
    p.add_argument("--show", type=_positive_int, default=8, help="Poincaré points printed")
    p.add_argument("--out", help="CSV file for the Poincaré points (or the dense history)")
    p.set_defaults(func=cmd_orbit)

    p = sub.add_parser("sweep", help="sweep one parameter (bifurcation diagram)")
    _model_options(p)
    _run_options(p)
    p.add_argument("--param", required=True, help=f"one of {', '.join(MODEL_PARAMETERS)}")
    p.add_argument("--start", type=_finite, required=True)
    p.add_argument("--stop", type=_finite, required=True)
    p.add_argument("--points", type=_positive_int, required=True)
    p.add_argument("--start-mode", choices=("zero", "continuation"), default="zero",
                   help="zero initial conditions per point (seed) or continuation")
    p.add_argument("--direction", choices=("forward", "backward", "both"), default="forward")
    p.add_argument("--probe", action="store_true", help="flag sensitivity to initial conditions per point")
    p.add_argument("--jobs", type=_positive_int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--out", help="output folder (default results/sweep_<param>)")
    p.add_argument("--format", choices=("png", "pdf"), default="png")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("impact-map", help="impact states over a grid of initial conditions")
    _model_options(p)
    _run_options(p, transient=500, sample=128)
    p.add_argument("--nx", type=_positive_int, default=100)
    p.add_argument("--nv", type=_positive_int, default=100)
    p.add_argument("--x-range", type=_finite, nargs=2, default=(-2.0, 2.0), metavar=("LO", "HI"))
    p.add_argument("--v-range", type=_finite, nargs=2, default=(-2.0, 1.0), metavar=("LO", "HI"))
    p.add_argument("--jobs", type=_positive_int, default=None)
    p.add_argument("--out", help="output folder (default results/impact_map)")
    p.add_argument("--format", choices=("png", "pdf"), default="png")
    p.set_defaults(func=cmd_impact_map)

    p = sub.add_parser("plot", help="figures: bifurcation (from a sweep file) or orbit (phase, Poincaré, FFT, time)")
    p.add_argument("kind", choices=("bifurcation", "orbit"))
    _model_options(p)
    _run_options(p, sample=64)
    p.add_argument("--dense", type=_positive_int, default=128, help="samples per period (orbit figures)")
    p.add_argument("--input", help="poincare.npz from `pysim sweep` (bifurcation)")
    p.add_argument("--out", help="output folder (default results/plots)")
    p.add_argument("--format", choices=("png", "pdf"), default="png")
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser("reproduce", help="run the seed study and write results/REPORT.md")
    p.add_argument("--out", default="results")
    p.add_argument("--jobs", type=_positive_int, default=None)
    p.add_argument("--quick", action="store_true", help="coarse grids (a smoke run, not the study)")
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser("regression", help="compare a fast subset with tests/golden/")
    p.add_argument("--update", action="store_true", help="rewrite the golden files and print what changed")
    p.add_argument("--golden", default=str(Path(__file__).resolve().parent.parent / "tests" / "golden"))
    p.add_argument("--jobs", type=_positive_int, default=None)
    p.set_defaults(func=cmd_regression)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    try:
        args = build_parser().parse_args(argv)
        if hasattr(args, "solver"):
            SolverSettings(args.solver, args.rtol, args.atol)
        if hasattr(args, "zeta"):
            _params(args)
        return args.func(args)
    except (UsageError, ParameterError, FmuError, FileNotFoundError, ValueError) as exc:
        print(f"pysim: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("pysim: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
