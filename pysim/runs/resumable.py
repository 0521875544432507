"""Resumable runs: the identity of a run's settings and the engine and point store it runs on.

Every multi-point command (``sweep``, ``impact-map``, ``chart``, ``reproduce``) runs on the local process
pool, on ``--cluster local:N`` or on ``--scheduler ADDRESS``. Its output folder holds a point store
(:data:`pysim.runs.store.STORE_NAME`): rerunning the same command into the same folder computes only the
points still missing, and a rerun with other settings (other options, another FMU build or other pysim
code) is refused unless ``restart`` discards the stored points.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

from pysim.runs.engine_choice import make_engine
from pysim.runs.engines import Engine, EngineError, TlsFiles, parse_cluster, use_engine
from pysim.runs.provenance import code_digest, fmu_digest
from pysim.runs.store import STORE_NAME, PointStore, SettingsMismatch, use_store

#: Options that change where or how fast a run goes, not what it computes.
NOT_SETTINGS = frozenset({"func", "command", "command_module", "jobs", "scheduler", "cluster", "out", "format",
                          "restart", "resume", "force", "dashboard", "tls_ca_file", "tls_cert", "tls_key"})


class RunRefused(ValueError):
    """A run that cannot start as asked; the message names the option and what is allowed."""


@dataclass(frozen=True)
class EngineChoice:
    """Where a run goes: ``scheduler`` (a running Dask scheduler), ``cluster`` (``local:N``), else the local pool."""

    jobs: int | None = None
    scheduler: str | None = None
    cluster: str | None = None
    dashboard: bool = False
    tls: TlsFiles | None = None

    def check(self) -> None:
        """Refuse malformed or conflicting choices before any work.

        Raises
        ------
        EngineError
            Naming the option and what is allowed.
        """
        if self.scheduler and self.cluster:
            raise EngineError("--scheduler and --cluster exclude each other: give one")
        if self.cluster:
            parse_cluster(self.cluster)
        if self.scheduler is not None and not self.scheduler.strip():
            raise EngineError("--scheduler '' is not allowed: give the scheduler's address, e.g. tcp://host:8786")
        if self.dashboard and not self.cluster:
            raise EngineError("--dashboard needs --cluster local:N (a running scheduler serves its own dashboard)")
        tls_address = bool(self.scheduler) and self.scheduler.strip().startswith("tls://")
        if self.tls is not None:
            if not tls_address:
                raise EngineError("--tls-ca-file, --tls-cert and --tls-key need --scheduler tls://HOST:PORT")
            self.tls.check()
        elif tls_address:
            raise EngineError("--scheduler tls://... needs --tls-ca-file, --tls-cert and --tls-key "
                              "(the CA certificate, this client's certificate and key, PEM files)")


def run_identity(command: str, options: Mapping[str, object]) -> dict:
    """A run's identity, what its point store and its output files record: the settings that determine its
    values (``options`` except those in :data:`NOT_SETTINGS`), the command, the FMU's and the code's digests."""
    settings = {k: v for k, v in sorted(options.items()) if k not in NOT_SETTINGS}
    settings["command"] = command
    settings["fmu_sha256"] = fmu_digest()
    settings["pysim_sha256"] = code_digest()
    return settings


def open_run(out: Path, settings: dict | None, choice: EngineChoice, restart: bool = False
             ) -> tuple[PointStore | None, Engine | None]:
    """The point store of ``out`` (None when ``settings`` is None: nothing kept) and the engine asked for.

    Raises
    ------
    RunRefused
        On bad engine options, an unreachable scheduler, or an output folder holding a run of other
        settings (named with ``--out``).
    """
    try:
        choice.check()
        path = Path(out) / STORE_NAME
        if settings is not None and restart:
            for leftover in path.parent.glob(STORE_NAME + "*"):  # the file and its WAL journal
                leftover.unlink()
        store = PointStore(path, settings) if settings is not None else None
        engine = (make_engine(choice.jobs, choice.scheduler, choice.cluster, dashboard=choice.dashboard, tls=choice.tls)
                  if choice.scheduler or choice.cluster else None)
    except SettingsMismatch as exc:
        raise RunRefused(f"--out {out}: holds the points of a run with other settings ({exc.differences}); "
                         "choose another --out, or add --restart to discard them") from None
    except EngineError as exc:
        raise RunRefused(str(exc)) from None
    return store, engine


@contextlib.contextmanager
def running(store: PointStore | None, engine: Engine | None) -> Iterator[PointStore | None]:
    """Run the block with ``store`` keeping its points and on ``engine`` (None: the local pool)."""
    with use_store(store):
        if engine is not None:
            with use_engine(engine):
                yield store
        else:  # the local pool, sized per job by pysim.runs.parallel.worker_count
            yield store
