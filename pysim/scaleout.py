"""Command-line side of scale-out: engine options and resumable output folders.

Every multi-point command (``sweep``, ``impact-map``, ``chart``,
``reproduce``) takes ``--scheduler ADDRESS`` (an existing Dask cluster) or
``--cluster local:N`` (a local one); without either it runs on the local
process pool. Its output folder holds a point store
(:data:`pysim.store.STORE_NAME`): rerunning the same command into the same
folder computes only the points still missing, and a rerun with other
settings (other options, another FMU build or other pysim code) is refused
unless ``--restart`` discards the stored points.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
from collections.abc import Iterator
from pathlib import Path

from .engines import EngineError, make_engine, parse_cluster, use_engine
from .session import fmu_file
from .store import STORE_NAME, PointStore, SettingsMismatch, use_store

#: Options that change where or how fast a run goes, not what it computes.
NOT_SETTINGS = frozenset({"func", "command", "jobs", "scheduler", "cluster", "out", "format", "restart", "resume"})


def add_engine_options(p: argparse.ArgumentParser) -> None:
    """``--scheduler`` and ``--cluster`` (see the module docstring)."""
    g = p.add_argument_group("where to run (default: local worker processes)")
    g.add_argument("--scheduler", metavar="ADDRESS", help="address of a running Dask scheduler, e.g. tcp://host:8786")
    g.add_argument("--cluster", metavar="local:N", help="start a local Dask cluster of N worker processes")
    g.add_argument("--restart", action="store_true",
                   help=f"discard the points an earlier run kept in the output folder ({STORE_NAME}) and start over")


def check_engine_options(args: argparse.Namespace) -> None:
    """Refuse malformed or conflicting engine options before any work.

    Raises
    ------
    EngineError
        Naming the option and what is allowed.
    """
    if args.scheduler and args.cluster:
        raise EngineError("--scheduler and --cluster exclude each other: give one")
    if args.cluster:
        parse_cluster(args.cluster)
    if args.scheduler is not None and not args.scheduler.strip():
        raise EngineError("--scheduler '' is not allowed: give the scheduler's address, e.g. tcp://host:8786")


def fmu_digest(fmu_path: Path | None = None) -> str:
    """SHA-256 of the FMU's bytes: a rebuilt FMU is another setting."""
    return hashlib.sha256(fmu_file(fmu_path).read_bytes()).hexdigest()[:16]


def code_digest() -> str:
    """SHA-256 of pysim's sources: results of other code are other results."""
    digest = hashlib.sha256()
    for source in sorted(Path(__file__).resolve().parent.glob("*.py")):
        digest.update(source.name.encode() + b"\0" + source.read_bytes())
    return digest.hexdigest()[:16]


def run_settings(args: argparse.Namespace) -> dict:
    """The settings of a command: its options except those in :data:`NOT_SETTINGS`, and the FMU."""
    settings = {k: v for k, v in sorted(vars(args).items()) if k not in NOT_SETTINGS}
    settings["command"] = args.command
    settings["fmu_sha256"] = fmu_digest()
    settings["pysim_sha256"] = code_digest()
    return settings


@contextlib.contextmanager
def resumable_run(args: argparse.Namespace, out: Path, keep: bool = True) -> Iterator[PointStore | None]:
    """Run the block on the engine the options name, keeping every point in ``out``'s store.

    Parameters
    ----------
    args : argparse.Namespace
        The command's options (with those of :func:`add_engine_options`).
    out : Path
        The command's output folder (it exists).
    keep : bool
        Keep the points in a store (False: the engine options only).

    Raises
    ------
    pysim.cli.UsageError
        On bad engine options, an unreachable scheduler, or an output folder
        holding a run of other settings (named with ``--out``).
    """
    from .cli import UsageError

    try:
        check_engine_options(args)
        path = Path(out) / STORE_NAME
        if keep and getattr(args, "restart", False):
            for leftover in path.parent.glob(STORE_NAME + "*"):  # the file and its WAL journal
                leftover.unlink()
        store = PointStore(path, run_settings(args)) if keep else None
        engine = make_engine(args.jobs, args.scheduler, args.cluster) if args.scheduler or args.cluster else None
    except SettingsMismatch as exc:
        raise UsageError(f"--out {out}: holds the points of a run with other settings ({exc.differences}); "
                         "choose another --out, or add --restart to discard them") from None
    except EngineError as exc:
        raise UsageError(str(exc)) from None
    with use_store(store):
        if engine is not None:
            with use_engine(engine):
                yield store
        else:  # the local pool, sized per job by pysim.parallel.worker_count
            yield store
