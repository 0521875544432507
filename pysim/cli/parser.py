"""The ``pysim`` argument parser: every subcommand's options, and the command module that runs it.

Building the parser imports no command and no plotting code: each subcommand names its module in
``command_module`` and :func:`pysim.cli.main.main` imports that one module once the options are read,
so ``pysim classify`` never loads matplotlib, Dask or the drivetrain engines.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pysim.cli.options import (
    ORBIT_DEFAULTS,
    SHOW_SAMPLE,
    Parser,
    engine_options,
    finite,
    int_at_least,
    jobs_option,
    many_points_options,
    model_options,
    non_negative_int,
    positive,
    positive_int,
    run_options,
)
from pysim.drivetrain.cases import CASES
from pysim.drivetrain.engines import ENGINES
from pysim.drivetrain.gearbox_study import GEARBOX_STEPS
from pysim.drivetrain.init import SYSTEMS as INIT_SYSTEMS
from pysim.drivetrain.runup_study import STUDY_STEPS as RUNUP_STEPS
from pysim.drivetrain.study import ENGINES_STUDIED, MASTERS
from pysim.dynamics.continuation.problem import ContinuationSettings
from pysim.dynamics.curves.follow import CurveSettings
from pysim.dynamics.curves.problem import CURVE_KINDS
from pysim.dynamics.shooting import JACOBIAN_METHODS, MAX_PERIOD
from pysim.mesh.geometry import DEFAULT_PRESSURE_ANGLE_DEG, Gear, GearPair
from pysim.params import MODEL_PARAMETERS
from pysim.plots.formats import FORMATS
from pysim.seed import IMPACT_WINDOW, OMEGA_RANGE, SEED_PINION_TEETH, SEED_WHEEL_TEETH, ZETA_RANGE
from pysim.studies.bench import REPEATS
from pysim.studies.impactmap import IMPACT_ORBIT
from pysim.studies.sweep import DEFAULT_DIRECTION, DEFAULT_START, DIRECTIONS, START_MODES
from pysim.system import SOLVERS, OrbitSettings

#: Continuation defaults of the command: the library's own.
CONTINUATION_DEFAULTS = ContinuationSettings()
#: Wall-clock safety stop of a ``pysim continue`` run by default, in seconds (no budget: reaching it marks
#: the run incomplete, exit status 3; the budgets are counted in steps, points and branches).
DEFAULT_TIME_LIMIT = 6 * 3600.0
#: Default output folder of ``pysim continue2``.
CURVES_OUT = "results/curves"
#: Default output folder of ``pysim chart``.
CHART_OUT = "results/chart"
#: The repository's golden files (``pysim regression``).
GOLDEN_DIR = Path(__file__).resolve().parents[2] / "tests" / "golden"
#: Default output folder of ``pysim stiffness``.
STIFFNESS_OUT = "results/stiffness"
#: Phase samples per mesh period of ``pysim stiffness``'s waveform (the CSV and the figure).
STIFFNESS_SAMPLES = 400


def period(text: str) -> int:
    """argparse type: a period from 1 to :data:`pysim.dynamics.shooting.MAX_PERIOD`."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if not 1 <= value <= MAX_PERIOD:
        raise argparse.ArgumentTypeError(f"{value} is not allowed: a period from 1 to {MAX_PERIOD}")
    return value


def _command(sub, name: str, module: str, help: str) -> argparse.ArgumentParser:
    p = sub.add_parser(name, help=help)
    p.set_defaults(command_module=f"pysim.cli.{module}")
    return p


def _analysis_commands(sub) -> None:
    """classify, orbit, sweep, impact-map, plot: one point, one orbit, one parameter, one grid of starts."""
    show_orbit = OrbitSettings(ORBIT_DEFAULTS.n_transient, SHOW_SAMPLE)
    p = _command(sub, "classify", "classify", "label the motion at one parameter point")
    model_options(p)
    run_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--probe", action="store_true", help="also flag sensitivity to the initial conditions")

    p = _command(sub, "orbit", "orbit", "Poincaré points and extremes of one orbit")
    model_options(p)
    run_options(p, show_orbit, classified=False)
    p.add_argument("--dense", type=non_negative_int, default=0, help="samples per period of a dense history")
    p.add_argument("--show", type=positive_int, default=8, help="Poincaré points printed")
    p.add_argument("--out", help="CSV file for the Poincaré points (or the dense history)")
    g = p.add_argument_group("periodic orbit (Newton shooting on P^n(x) = x)")
    g.add_argument("--refine", action="store_true",
                   help="refine the periodic orbit the run lands on; print points, multipliers, stability")
    g.add_argument("--period", type=period, default=None,
                   help="period n of the orbit to refine (default: the run's classified period)")
    g.add_argument("--json", action="store_true", help="with --refine: print one JSON object")

    p = _command(sub, "sweep", "sweep", "sweep one parameter (bifurcation diagram)")
    model_options(p)
    run_options(p)
    p.add_argument("--param", required=True, choices=MODEL_PARAMETERS, help="the swept model parameter")
    p.add_argument("--start", type=finite, required=True)
    p.add_argument("--stop", type=finite, required=True)
    p.add_argument("--points", type=positive_int, required=True)
    p.add_argument("--start-mode", choices=START_MODES, default=DEFAULT_START,
                   help="zero initial conditions per point (seed) or continuation")
    p.add_argument("--direction", choices=DIRECTIONS, default=DEFAULT_DIRECTION)
    p.add_argument("--probe", action="store_true", help="flag sensitivity to initial conditions per point")
    many_points_options(p, "results/sweep_<param>")

    p = _command(sub, "impact-map", "impact_map", "impact states over a grid of initial conditions")
    model_options(p)
    run_options(p, IMPACT_ORBIT)
    p.add_argument("--nx", type=positive_int, default=IMPACT_WINDOW.shape[0])
    p.add_argument("--nv", type=positive_int, default=IMPACT_WINDOW.shape[1])
    p.add_argument("--x-range", type=finite, nargs=2, default=IMPACT_WINDOW.x_range, metavar=("LO", "HI"))
    p.add_argument("--v-range", type=finite, nargs=2, default=IMPACT_WINDOW.v_range, metavar=("LO", "HI"))
    many_points_options(p, "results/impact_map")

    p = _command(sub, "plot", "plot", "figures: bifurcation (from a sweep file) or orbit (phase, Poincaré, FFT, time)")
    p.add_argument("kind", choices=("bifurcation", "orbit"))
    model_options(p)
    run_options(p, show_orbit, classified=False)
    p.add_argument("--dense", type=positive_int, default=128, help="samples per period (orbit figures)")
    p.add_argument("--input", help="poincare.npz from `pysim sweep` (bifurcation)")
    p.add_argument("--out", help="output folder (default results/plots)")
    p.add_argument("--format", choices=FORMATS, default=FORMATS[0])


def _study_commands(sub) -> None:
    """reproduce, regression, continue, chart: the studies."""
    p = _command(sub, "reproduce", "reproduce", "run the seed study and write results/REPORT.md")
    p.add_argument("--out", default="results")
    jobs_option(p)
    p.add_argument("--quick", action="store_true", help="coarse grids (a smoke run, not the study)")
    engine_options(p)
    p.add_argument("--resume", action="store_true",
                   help="keep every finished point in OUT/points.sqlite and take those of an interrupted run")

    p = _command(sub, "regression", "regression", "compare a fast subset with tests/golden/")
    p.add_argument("--update", action="store_true", help="rewrite the golden files and print what changed")
    p.add_argument("--golden", default=str(GOLDEN_DIR))
    jobs_option(p)

    p = _command(sub, "continue", "continuation", "follow branches of periodic orbits in one parameter (bifurcations)")
    model_options(p)
    run_options(p, classified=False)
    p.set_defaults(x0=None, v0=None)  # None: start from the stable orbits at both ends of the range
    p.add_argument("--param", required=True, choices=MODEL_PARAMETERS, help="the continuation parameter")
    p.add_argument("--from", type=finite, required=True, help="one end of the range (start of --x0/--v0 runs)")
    p.add_argument("--to", type=finite, required=True, help="the other end")
    p.add_argument("--period", type=period, default=None,
                   help="start from one period-n orbit (the run from --x0, --v0 at --from) instead of the "
                        "stable orbits at both ends")
    p.add_argument("--max-period", type=period, default=CONTINUATION_DEFAULTS.max_period,
                   help="branch switching stops at this period")
    p.add_argument("--max-branches", type=positive_int, default=CONTINUATION_DEFAULTS.max_branches,
                   help="branch slots per run (a branch stopped by a budget before its second point takes none)")
    p.add_argument("--max-points", type=positive_int, default=CONTINUATION_DEFAULTS.max_points,
                   help="branch points per run (all branches)")
    p.add_argument("--ds-max", type=positive, default=CONTINUATION_DEFAULTS.ds_max,
                   help="largest arclength step (parameter scaled by the range)")
    p.add_argument("--jacobian", choices=JACOBIAN_METHODS, default=CONTINUATION_DEFAULTS.jacobian,
                   help="monodromy from the FMU's Jacobian outputs or from central differences")
    p.add_argument("--time-limit", type=positive, default=DEFAULT_TIME_LIMIT, help="wall-clock safety stop in seconds: reaching it marks the run incomplete (exit status 3)")
    p.add_argument("--cloud-points", type=non_negative_int, default=201,
                   help="parameter values of the brute-force background cloud (0: none)")
    jobs_option(p)
    p.add_argument("--out", help="output folder (default results/continue_<param>)")

    p = _command(sub, "chart", "chart", "two-parameter chart (motion type, LLE, impact type per cell)")
    model_options(p)
    run_options(p)
    g = p.add_argument_group("grid")
    g.add_argument("--x", nargs=3, required=True, metavar=("PARAM", "LO", "HI"), help="horizontal axis")
    g.add_argument("--nx", type=positive_int, required=True, help="cells along x (>= 2)")
    g.add_argument("--y", nargs=3, required=True, metavar=("PARAM", "LO", "HI"), help="vertical axis")
    g.add_argument("--ny", type=positive_int, required=True, help="cells along y (>= 2)")
    g.add_argument("--start-mode", choices=START_MODES, default=START_MODES[0],
                   help="zero initial conditions per cell, or continuation along each row (increasing x)")
    g.add_argument("--probe", action="store_true", help="flag sensitivity to initial conditions per cell")
    many_points_options(p, CHART_OUT)


def _curve_command(sub) -> None:
    """continue2: bifurcation curves in two parameters from one-parameter continuation's events."""
    p = _command(sub, "continue2", "continuation2",
                 "continue period-doubling, fold and grazing points of `pysim continue` in two parameters")
    p.add_argument("--branches", type=Path, required=True,
                   help="branches.json of `pysim continue`: its events start the curves, its base parameters "
                        "are the other model parameters")
    p.add_argument("--params", nargs=2, metavar=("P1", "P2"), choices=MODEL_PARAMETERS, default=["Omega", "zeta"],
                   help="the two parameters (the branches' parameter must be one of them)")
    p.add_argument("--box", nargs=4, type=finite, metavar=("LO1", "HI1", "LO2", "HI2"),
                   default=[*OMEGA_RANGE, *ZETA_RANGE], help="parameter ranges (default the seed's)")
    p.add_argument("--periods", nargs="+", type=period, default=[1, 2, 3, 4],
                   help="continue the events of branches of these periods")
    p.add_argument("--kinds", nargs="+", choices=CURVE_KINDS, default=list(CURVE_KINDS), help="event kinds")
    p.add_argument("--max-steps", type=positive_int, default=CurveSettings.max_steps,
                   help="steps per direction of each curve (a count, not a time: the same curves on any machine)")
    p.add_argument("--ds-max", type=positive, default=CurveSettings.ds_max,
                   help="largest step in the scaled unknowns")
    p.add_argument("--jacobian", choices=JACOBIAN_METHODS, default="auto",
                   help="monodromy from the FMU's Jacobian outputs or from central differences")
    p.add_argument("--chart", type=Path, help="chart.nc of `pysim chart` on the two parameters: draw the curves "
                                              "over its motion map and compare them with its boundaries")
    jobs_option(p)
    engine_options(p)
    p.add_argument("--out", help=f"output folder (default {CURVES_OUT})")
    p.add_argument("--format", choices=FORMATS, default=FORMATS[0], help="figure format (with --chart)")


def _other_commands(sub) -> None:
    """drivetrain, drivetrain-study, drivetrain-init, drivetrain-gearbox, drivetrain-runup, bench, bench-scale."""
    p = _command(sub, "drivetrain", "drivetrain",
                 "motor, torsional gear pair and shaft-and-load FMUs on a third-party co-simulation engine")
    p.add_argument("--engine", choices=sorted(ENGINES), default="libcosim",
                   help="co-simulation engine")
    p.add_argument("--case", choices=sorted(CASES), default="startup", help="drivetrain case")
    p.add_argument("--solver", choices=sorted(SOLVERS), default="exact", help="SpurGearTorsional's integrator")
    p.add_argument("--step", type=positive, help="communication step in s (default: mesh period / 64)")
    p.add_argument("--stop", type=positive, help="stop time in s (default: the case's horizon)")
    p.add_argument("--out", type=Path, default=Path("results/drivetrain"), help="output folder")
    p.add_argument("--force", action="store_true", help="run a request estimated as absurd anyway")

    p = _command(sub, "drivetrain-study", "drivetrain_study",
                 "the drivetrain's convergence study against its monolithic reference, or its cost per step")
    p.add_argument("--out", type=Path, default=Path("results/drivetrain_study"))
    p.add_argument("--engines", nargs="+", choices=(*ENGINES, *MASTERS), default=list(ENGINES_STUDIED))
    p.add_argument("--solver", choices=sorted(SOLVERS), default="exact")
    p.add_argument("--periods", type=positive_int, default=8, help="horizon in mesh periods")
    p.add_argument("--case", choices=sorted(CASES), default="periodic",
                   help="drivetrain case (the table of docs/drivetrain.md: periodic)")
    p.add_argument("--fmi", choices=("2.0", "3.0"), default="2.0",
                   help="FMI version of the FMUs the engines load (build/ or build/fmi3/)")
    p.add_argument("--cost", action="store_true", help="only measure SpurGearTorsional's cost per step per engine")

    p = _command(sub, "drivetrain-init", "drivetrain_init",
                 "consistent static start values of the drivetrain or gearbox FMUs (SSV and CSV)")
    p.add_argument("--system", choices=INIT_SYSTEMS, default=INIT_SYSTEMS[0],
                   help="drivetrain (motor, gear pair, shaft and load) or gearbox (two stages)")
    p.add_argument("--set", action="append", default=[], metavar="ROLE.NAME=VALUE",
                   help="parameter change, e.g. load.TL=200 (repeatable)")
    p.add_argument("--out", type=Path, default=Path("results/drivetrain/init"), help="output folder")

    p = _command(sub, "drivetrain-gearbox", "drivetrain_gearbox",
                 "the two-stage gearbox co-simulation against its monolithic reference (agreement table)")
    p.add_argument("--engines", nargs="+", choices=sorted(ENGINES), default=["libcosim", "container"])
    p.add_argument("--periods", type=positive_int, default=8, help="horizon in mesh periods of gear pair 1")
    p.add_argument("--steps", nargs="+", type=positive_int, default=list(GEARBOX_STEPS),
                   help="communication steps Tm/n: the values of n")
    p.add_argument("--out", type=Path, default=Path("results/drivetrain_gearbox"), help="output folder")

    p = _command(sub, "drivetrain-runup", "drivetrain_runup",
                 "the run-up through the mesh resonance on the engines against its angle-based reference")
    p.add_argument("--out", type=Path, required=True, help="output folder")
    p.add_argument("--engines", nargs="+", choices=sorted(ENGINES), default=["libcosim", "container"])
    p.add_argument("--steps", nargs="*", type=positive, default=list(RUNUP_STEPS),
                   help="communication steps (s) of the convergence table (none: no table)")
    p.add_argument("--figure-step", type=positive, default=None, help="draw the figure from the runs at this step (s)")

    p = _command(sub, "bench", "bench", "cost per excitation period of each method, study wall time (results/bench.json)")
    p.add_argument("--out", type=Path, default=Path("results/bench.json"))
    p.add_argument("--repeats", type=positive_int, default=REPEATS)
    p.add_argument("--reproduce", choices=("full", "quick", "skip"), default="full",
                   help="run the seed study in full (default), as a smoke run, or not at all")
    p.add_argument("--reproduce-timeout", type=positive, default=3600.0, help="seconds")

    p = _command(sub, "bench-scale", "bench_scale",
                 "scale-out figures: plain FMI vs batch, pool vs Dask, chart throughput and memory, projection")
    p.add_argument("--out", type=Path, default=Path("results/bench_scale.json"))


def _stiffness_command(sub) -> None:
    """stiffness: the mesh stiffness from gear geometry (:mod:`pysim.cli.stiffness`)."""
    teeth = int_at_least(5)
    p = _command(sub, "stiffness", "stiffness", "mesh stiffness from gear geometry (potential energy method, ISO 6336)")
    g = p.add_argument_group("gear pair (one pinion, one or more wheels; ISO 53 profile A rack by default)")
    d = GearPair()
    g.add_argument("--z1", type=teeth, default=SEED_PINION_TEETH, help=f"pinion teeth (default {SEED_PINION_TEETH})")
    g.add_argument("--z2", type=teeth, nargs="+", default=list(SEED_WHEEL_TEETH),
                   help="wheel teeth, one pair per value (default: " + " ".join(map(str, SEED_WHEEL_TEETH)) + ")")
    g.add_argument("--module", type=finite, default=d.module * 1e3, help=f"module, mm (default {d.module * 1e3:g})")
    g.add_argument("--pressure-angle", type=finite, default=DEFAULT_PRESSURE_ANGLE_DEG,
                   help=f"pressure angle, degrees (default {DEFAULT_PRESSURE_ANGLE_DEG:g})")
    g.add_argument("--addendum", type=finite, default=d.addendum, help=f"ha* (default {d.addendum:g})")
    g.add_argument("--dedendum", type=finite, default=d.dedendum, help=f"hf* (default {d.dedendum:g})")
    g.add_argument("--tip-radius", type=finite, default=d.tip_radius,
                   help=f"rack tip radius rho* (default {d.tip_radius:g})")
    g.add_argument("--width", type=finite, default=d.width * 1e3, help=f"face width, mm (default {d.width * 1e3:g})")
    gear = Gear()
    for i, who in ((1, "pinion"), (2, "wheel")):
        g.add_argument(f"--x{i}", type=finite, default=gear.shift, help=f"{who} profile shift (default 0)")
        g.add_argument(f"--bore{i}", type=finite, default=gear.bore_radius * 1e3,
                       help=f"{who} bore radius, mm (default {gear.bore_radius * 1e3:g})")
        g.add_argument(f"--E{i}", type=finite, default=gear.youngs_modulus / 1e9,
                       help=f"{who} Young's modulus, GPa (default {gear.youngs_modulus / 1e9:g})")
        g.add_argument(f"--nu{i}", type=finite, default=gear.poisson,
                       help=f"{who} Poisson's ratio (default {gear.poisson:g})")
    p.add_argument("--samples", type=int_at_least(16), default=STIFFNESS_SAMPLES,
                   help=f"phase samples per mesh period (>= 16, default {STIFFNESS_SAMPLES})")
    p.add_argument("--out", help=f"output folder (default {STIFFNESS_OUT})")
    p.add_argument("--format", choices=FORMATS, default=FORMATS[0])
    p.add_argument("--json", action="store_true", help="print one JSON object per gear pair")

    p = _command(sub, "stiffness-study", "stiffness_study",
                 "dynamics with the mesh stiffness from geometry beside the rectangle (OUT/STIFFNESS.md)")
    p.add_argument("--out", type=Path, default=Path("results/stiffness_dynamics"))
    p.add_argument("--full", action="store_true", help="the seed study's Omega step 0.001 (make stiffness-study)")
    jobs_option(p)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="pysim", description="Spur-gear pair dynamics through the SpurGearPair FMU")
    sub = parser.add_subparsers(dest="command", parser_class=Parser, required=True)
    _analysis_commands(sub)
    _study_commands(sub)
    _curve_command(sub)
    _stiffness_command(sub)
    _other_commands(sub)
    return parser
