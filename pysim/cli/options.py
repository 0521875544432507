"""What every ``pysim`` command shares: the usage error, the value parsers, the option groups, the system
the options describe, and the output and input checks.

Errors tell the truth: a user mistake (a bad value, an input that is not there, an output that cannot be
written, a missing FMU) is found before any computation starts and answered with one line naming the
option and what is allowed (:class:`UsageError`, exit status 2). Resumable runs are in
:mod:`pysim.cli.resumable` (they load the run engines, Dask included).

The commands that take the model options also take a piecewise-constant mesh stiffness that replaces
the seed's rectangle ``a, b, eps`` (issue 16):

* ``--stiffness-profile FILE``: a CSV with the columns ``phase,k_over_km``
  (:func:`pysim.mesh.levels.read_profile_csv`; ``pysim stiffness`` writes one);
* ``--stiffness-geometry Z1,Z2``: the waveform of a standard pair with these tooth numbers and every
  other input at :mod:`pysim.mesh`'s defaults (:mod:`pysim.mesh.standard`);
* ``--stiffness-levels N`` (1 to 64, default 64): the number of levels the profile is sampled into
  (:func:`pysim.mesh.levels.sample_levels`: each level holds the mean of ``k/km`` over it, jumps kept
  as level edges).

Combinations that would be ignored are refused: ``--a``, ``--b`` or ``--eps`` away from their defaults
with a profile, ``--stiffness-levels`` without a profile, both routes at once.
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from pathlib import Path

import fmpy

from pysim.dynamics.classify import MIN_01_POINTS
from pysim.fmu.contract import STATE_LIMIT
from pysim.fmu.session import fmu_file
from pysim.fmu.versions import FMI_VERSIONS, fmi_version
from pysim.mesh.geometry import MeshInputError
from pysim.mesh.levels import MAX_LEVELS, ProfileError, StiffnessLevels, read_profile_csv, sample_levels
from pysim.mesh.standard import DEFAULT_LEVELS, geometric_profile
from pysim.params import MODEL_PARAMETERS, GearParams, ParameterError
from pysim.plots.formats import FORMATS
from pysim.runs.store import STORE_NAME
from pysim.system import RECTANGLE_PARAMETERS, SOLVER_CHOICES, GearSystem, OrbitSettings, SolverSettings

DEFAULTS = GearParams()
SOLVER_DEFAULTS = SolverSettings()
ORBIT_DEFAULTS = OrbitSettings()
#: Periods sampled by the commands that only show an orbit (no classification).
SHOW_SAMPLE = 64
#: The command-line option of each settings field, for error messages.
OPTION_OF_FIELD = {"n_transient": "--transient", "n_sample": "--sample", "dense_per_period": "--dense",
                   "solver": "--solver", "rtol": "--rtol", "atol": "--atol"}


class UsageError(Exception):
    """A user mistake: reported in one line, exit status 2."""


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are :class:`UsageError` (one line, status 2, no usage dump)."""

    def error(self, message: str) -> None:
        raise UsageError(message)


# ---------------------------------------------------------------- value parsers
def int_at_least(least: int, why: str = ""):
    """argparse type: a whole number >= least."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < least:
            raise argparse.ArgumentTypeError(f"{value} is not allowed: must be >= {least}{why}")
        return value

    return parse


positive_int = int_at_least(1)
non_negative_int = int_at_least(0)
classified_sample = int_at_least(MIN_01_POINTS, " (the 0-1 test for chaos needs that many sampled periods)")


def finite(text: str) -> float:
    """argparse type: a finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


_STATE_LIMIT_TEXT = f"{STATE_LIMIT:.0e}".replace("e+0", "e")


def initial_state(text: str) -> float:
    """argparse type: a start value of X or dX/dtau inside the FMU's state range."""
    value = finite(text)
    if not abs(value) <= STATE_LIMIT:
        raise argparse.ArgumentTypeError(f"{text} is not allowed: must be within [-{_STATE_LIMIT_TEXT}, "
                                         f"{_STATE_LIMIT_TEXT}] (the FMU's state range |X|, |V| <= {_STATE_LIMIT_TEXT})")
    return value


def positive(text: str) -> float:
    """argparse type: a finite number > 0."""
    value = finite(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: must be > 0")
    return value


# ---------------------------------------------------------------- option groups
def model_options(p: argparse.ArgumentParser) -> None:
    """Every model parameter as ``--NAME`` with the seed's default."""
    g = p.add_argument_group("model parameters (seed Table 1 defaults)")
    for name in MODEL_PARAMETERS:
        g.add_argument(f"--{name}", type=finite, default=getattr(DEFAULTS, name),
                       help=f"default {getattr(DEFAULTS, name)}")
    p.add_argument("--fmu", metavar="FILE", default=None,
                   help="the SpurGearPair FMU, FMI 2.0 or 3.0 (default $SPURGEAR_FMU or build/SpurGearPair.fmu; "
                        "build/fmi3/SpurGearPair.fmu gives the same results)")
    stiffness_options(p)


def stiffness_options(p: argparse.ArgumentParser) -> None:
    """``--stiffness-profile``, ``--stiffness-geometry``, ``--stiffness-levels`` (the module docstring)."""
    g = p.add_argument_group("mesh stiffness profile (default: the rectangle a, b, eps)")
    route = g.add_mutually_exclusive_group()
    route.add_argument("--stiffness-profile", metavar="FILE",
                       help="CSV with columns phase,k_over_km over one mesh period (phase 0: a pair enters contact)")
    route.add_argument("--stiffness-geometry", metavar="Z1,Z2",
                       help="the waveform of a standard gear pair with these tooth numbers (pysim.mesh defaults)")
    g.add_argument("--stiffness-levels", metavar="N", type=int, default=None,
                   help=f"levels the profile is sampled into, 1 to {MAX_LEVELS} (default {DEFAULT_LEVELS})")


def run_options(p: argparse.ArgumentParser, orbit: OrbitSettings = ORBIT_DEFAULTS, classified: bool = True) -> None:
    """Integrator, tolerances, run lengths and initial conditions."""
    g = p.add_argument_group("integration")
    g.add_argument("--solver", choices=SOLVER_CHOICES, default=SOLVER_DEFAULTS.solver,
                   help="FMU Co-Simulation integrator, or fmpy's Model Exchange driver as a (slow) cross-check")
    g.add_argument("--rtol", type=finite, default=SOLVER_DEFAULTS.rtol, help="CVODE relative tolerance")
    g.add_argument("--atol", type=finite, default=SOLVER_DEFAULTS.atol, help="CVODE absolute tolerance")
    g.add_argument("--transient", type=non_negative_int, default=orbit.n_transient, help="periods discarded")
    g.add_argument("--sample", type=classified_sample if classified else positive_int, default=orbit.n_sample,
                   help="periods sampled" + (f" (>= {MIN_01_POINTS})" if classified else ""))
    g.add_argument("--x0", type=initial_state, default=0.0, help=f"initial X (|X| <= {_STATE_LIMIT_TEXT})")
    g.add_argument("--v0", type=initial_state, default=0.0, help=f"initial dX/dtau (|V| <= {_STATE_LIMIT_TEXT})")


def jobs_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--jobs", type=positive_int, default=None,
                   help="worker processes (default and upper limit: the local cores, and the number of points)")


def engine_options(p: argparse.ArgumentParser) -> None:
    """``--scheduler``, ``--cluster`` and ``--restart`` (see :mod:`pysim.runs.resumable`)."""
    g = p.add_argument_group("where to run (default: local worker processes)")
    g.add_argument("--scheduler", metavar="ADDRESS", help="address of a running Dask scheduler, e.g. tcp://host:8786")
    g.add_argument("--cluster", metavar="local:N", help="start a local Dask cluster of N worker processes")
    g.add_argument("--dashboard", action="store_true",
                   help="with --cluster: serve the Dask dashboard on 127.0.0.1 (off by default; it has no login)")
    g.add_argument("--tls-ca-file", metavar="FILE", help="with --scheduler tls://...: the CA certificate (PEM)")
    g.add_argument("--tls-cert", metavar="FILE", help="with --scheduler tls://...: this client's certificate (PEM)")
    g.add_argument("--tls-key", metavar="FILE", help="with --scheduler tls://...: this client's private key (PEM)")
    g.add_argument("--restart", action="store_true",
                   help=f"discard the points an earlier run kept in the output folder ({STORE_NAME}) and start over")


def many_points_options(p: argparse.ArgumentParser, default_out: str) -> None:
    """Where a multi-point job runs and where its files go."""
    jobs_option(p)
    engine_options(p)
    p.add_argument("--out", help=f"output folder (default {default_out})")
    p.add_argument("--format", choices=FORMATS, default=FORMATS[0])
    p.add_argument("--force", action="store_true",
                   help="run a request whose estimated memory or time is refused otherwise")


# ---------------------------------------------------------------- args -> system (before any computation)
def option_error(exc: ParameterError) -> UsageError:
    """A settings error as a usage error naming the option (the error carries the field's name)."""
    return UsageError(f"{OPTION_OF_FIELD.get(exc.name, '--' + exc.name)}: {exc}")


def params_from(args) -> GearParams:
    """The model parameters the options give, validated."""
    try:
        return GearParams(**{n: getattr(args, n) for n in MODEL_PARAMETERS})
    except ParameterError as exc:
        raise option_error(exc) from None


def system_from(args) -> GearSystem:
    """The gear system the options describe, validated; the FMU must exist."""
    params = params_from(args)
    try:
        solver = SolverSettings(args.solver, args.rtol, args.atol)
    except ParameterError as exc:
        raise option_error(exc) from None
    stiffness = stiffness_from(args)
    if getattr(args, "fmu", None) is not None:
        use_fmu(args.fmu)
    fmu = fmu_file()
    if not fmu.is_file():
        raise UsageError(f"the FMU {fmu} does not exist: build it with `make fmu` (or set SPURGEAR_FMU)")
    return GearSystem(params, solver, stiffness=stiffness)


def use_fmu(path: str) -> None:
    """``--fmu``: check the file is an FMU of a version pysim drives, and make it the process's FMU.

    It becomes ``$SPURGEAR_FMU``, which every session, worker process and run record reads
    (:func:`pysim.fmu.session.fmu_file`), so a sweep's workers and its resumable store see the same FMU.
    """
    fmu = Path(path).resolve()
    if not fmu.is_file():
        raise UsageError(f"--fmu {path}: no such file; give an FMU file (`make fmu` builds build/SpurGearPair.fmu "
                         "and build/fmi3/SpurGearPair.fmu)")
    try:
        fmi_version(fmpy.read_model_description(str(fmu)))
    except Exception as exc:  # not a zip, no modelDescription.xml, another FMI version: all the user's file
        raise UsageError(f"--fmu {path}: not an FMU pysim can drive ({exc}); allowed: FMI "
                         f"{' or '.join(FMI_VERSIONS)} SpurGearPair FMUs") from None
    os.environ["SPURGEAR_FMU"] = str(fmu)


def lengths_from(args, dense: int = 0) -> OrbitSettings:
    """The run lengths the options give (``--transient``, ``--sample``; ``dense`` samples per period), validated."""
    try:
        return OrbitSettings(args.transient, args.sample, dense)
    except ParameterError as exc:
        raise option_error(exc) from None


def refuse_rectangle_parameter(system: GearSystem, option: str, name: str) -> None:
    """A :class:`UsageError` when ``name`` (given by ``option``) is a rectangle parameter and ``system`` has a
    stiffness profile: varying it would be ignored."""
    if system.stiffness is not None and name in RECTANGLE_PARAMETERS:
        raise UsageError(f"{option} {name}: would be ignored with a stiffness profile (the profile replaces "
                         "the rectangle a, b, eps); choose another parameter")


def _teeth(text: str) -> tuple[int, int]:
    try:
        z1, z2 = (int(part) for part in text.split(","))
    except ValueError:
        raise UsageError(f"--stiffness-geometry {text!r}: give two whole tooth numbers Z1,Z2, e.g. 34,34") from None
    return z1, z2


def stiffness_from(args) -> StiffnessLevels | None:
    """The stiffness levels the options ask for, or None for the rectangle.

    Raises
    ------
    UsageError
        Naming the option: a file that is not a profile, an impossible gear pair, a level count outside
        1..64, or a setting the profile would make ignored.
    """
    csv_path = getattr(args, "stiffness_profile", None)
    geometry = getattr(args, "stiffness_geometry", None)
    n_levels = getattr(args, "stiffness_levels", None)
    if csv_path is None and geometry is None:
        if n_levels is not None:
            raise UsageError(f"--stiffness-levels {n_levels}: would be ignored without --stiffness-profile "
                             "or --stiffness-geometry (the rectangle a, b, eps has no levels)")
        return None
    for name in RECTANGLE_PARAMETERS:
        value = getattr(args, name, getattr(DEFAULTS, name))
        if value != getattr(DEFAULTS, name):
            raise UsageError(f"--{name} {value:g}: would be ignored with a stiffness profile (the profile "
                             f"replaces the rectangle a, b, eps); leave --{name} at its default "
                             f"{getattr(DEFAULTS, name):g}")
    if n_levels is None:
        n_levels = DEFAULT_LEVELS
    if not 1 <= n_levels <= MAX_LEVELS:
        raise UsageError(f"--stiffness-levels {n_levels}: allowed 1 to {MAX_LEVELS} (the FMUs' level arrays)")
    if csv_path is not None:
        option = "--stiffness-profile"
        path = input_file(Path(csv_path), option)
        try:
            profile = read_profile_csv(path)
        except (OSError, UnicodeDecodeError) as exc:
            raise UsageError(f"{option} {path}: cannot be read ({exc})") from None
        except ProfileError as exc:
            raise UsageError(f"{option} {path}: {exc}") from None
    else:
        option = "--stiffness-geometry"
        try:
            profile = geometric_profile(*_teeth(geometry))
        except MeshInputError as exc:
            raise UsageError(f"{option} {geometry}: {exc}") from None
    try:
        return sample_levels(profile, n_levels)
    except ProfileError as exc:
        raise UsageError(f"{option}: {exc}") from None


# ---------------------------------------------------------------- files
def output_folder(path: Path, option: str) -> Path:
    """``path`` as a folder that exists (created if needed) and can be written, else a :class:`UsageError`."""
    if path.exists() and not path.is_dir():
        raise UsageError(f"{option} {path}: is a file, not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as exc:
        raise UsageError(f"{option} {path}: cannot write there ({exc.strerror or exc})") from None
    return path


def output_file(path: Path, option: str) -> Path:
    """``path`` as a file that can be written (its folder created if needed), else a :class:`UsageError`."""
    if path.is_dir():
        raise UsageError(f"{option} {path}: is a folder; give a file name")
    output_folder(path.parent, f"{option} {path}: its folder")
    if path.exists() and not os.access(path, os.W_OK):
        raise UsageError(f"{option} {path}: the file is not writable")
    return path


def input_file(path: Path, option: str) -> Path:
    """``path`` as a readable file, else a :class:`UsageError`."""
    if not path.exists():
        raise UsageError(f"{option} {path}: does not exist")
    if path.is_dir():
        raise UsageError(f"{option} {path}: is a folder, not a file")
    if not path.is_file():
        raise UsageError(f"{option} {path}: is not a regular file (a device, a pipe or a socket)")
    if not os.access(path, os.R_OK):
        raise UsageError(f"{option} {path}: cannot be read")
    return path


def fmt(value) -> str:
    """A value as printed in one-line summaries."""
    return "null" if value is None else (f"{value:.6g}" if isinstance(value, float) else str(value))
