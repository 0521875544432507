"""Command-line side of scale-out: engine options and resumable output folders.

Every multi-point command (``sweep``, ``impact-map``, ``chart``,
``reproduce``) takes ``--scheduler ADDRESS`` (an existing Dask cluster) or
``--cluster local:N`` (a local one); without either it runs on the local
process pool. Its output folder holds a point store
(:data:`pysim.store.STORE_NAME`): rerunning the same command into the same
folder computes only the points still missing, and a rerun with other
settings is refused.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
from collections.abc import Iterator
from pathlib import Path

from .engines import EngineError, make_engine, parse_cluster, use_engine
from .session import DEFAULT_FMU
from .store import STORE_NAME, PointStore, use_store

#: Options that change where or how fast a run goes, not what it computes.
NOT_SETTINGS = frozenset({"func", "command", "jobs", "scheduler", "cluster", "out", "format"})


def add_engine_options(p: argparse.ArgumentParser) -> None:
    """``--scheduler`` and ``--cluster`` (see the module docstring)."""
    g = p.add_argument_group("where to run (default: local worker processes)")
    g.add_argument("--scheduler", metavar="ADDRESS", help="address of a running Dask scheduler, e.g. tcp://host:8786")
    g.add_argument("--cluster", metavar="local:N", help="start a local Dask cluster of N worker processes")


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
    import os

    path = Path(fmu_path or os.environ.get("SPURGEAR_FMU") or DEFAULT_FMU)
    return hashlib.sha256(path.read_bytes()).hexdigest()


def run_settings(args: argparse.Namespace) -> dict:
    """The settings of a command: its options except those in :data:`NOT_SETTINGS`, and the FMU."""
    settings = {k: v for k, v in sorted(vars(args).items()) if k not in NOT_SETTINGS}
    settings["command"] = args.command
    settings["fmu_sha256"] = fmu_digest()
    return settings


@contextlib.contextmanager
def resumable_run(args: argparse.Namespace, out: Path) -> Iterator[PointStore]:
    """Run the block on the engine the options name, keeping every point in ``out``'s store.

    Raises
    ------
    pysim.store.SettingsMismatch
        When ``out`` holds a run of other settings.
    EngineError
        When no scheduler answers at ``--scheduler``.
    """
    store = PointStore(Path(out) / STORE_NAME, run_settings(args))
    with use_store(store):
        if args.scheduler or args.cluster:
            with use_engine(make_engine(args.jobs, args.scheduler, args.cluster)):
                yield store
        else:  # the local pool, sized per job by pysim.parallel.worker_count
            yield store
