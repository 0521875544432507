"""The Dask distributed engine: chunks of points as tasks on a cluster.

:class:`DaskEngine` connects to an existing scheduler (``--scheduler
ADDRESS``) or starts a local cluster (``--cluster local:N``). The FMU goes to
every worker as bytes inside a worker plugin, so no shared filesystem is
assumed; each worker process loads it once and reuses the instance for all
its points (the per-process session cache of :mod:`pysim.fmu.session`). When a
worker dies mid-run the scheduler reruns its chunks on the others.

Secure by default: a local cluster binds its scheduler and workers to 127.0.0.1 and has no dashboard
unless ``--dashboard`` asks for one (then on 127.0.0.1 too; it has no authentication). A scheduler at
``tls://`` is reached with the ``--tls-*`` PEM files and encryption required. Connecting and the
handshake together are bounded (:data:`HANDSHAKE_SECONDS`), and a run whose cluster lost every worker
stops after :data:`NO_WORKERS_SECONDS` with a message.

Imported only when a cluster is asked for, so that commands on the local pool
do not pay for importing ``distributed``.
"""

from __future__ import annotations

import hashlib
import itertools
import logging
import os
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

from distributed import Client, LocalCluster, WorkerPlugin, wait
from distributed.security import Security

from pysim.fmu.session import fmu_file
from pysim.runs.engines import (CHUNKS_IN_FLIGHT_PER_WORKER, EngineError, IndexedArgs, TlsFiles, chunk_size, chunked,
                                run_chunk)

#: How long to wait for an existing scheduler to answer.
CONNECT_TIMEOUT = "20s"
#: Hard limit on connecting and the handshake together: a peer that accepts the connection and never
#: answers (or speaks another protocol) is given up after this, whatever Dask's own timeouts do.
HANDSHAKE_SECONDS = 30.0
#: A run whose cluster has had no worker for this long stops with a message instead of waiting forever.
NO_WORKERS_SECONDS = 60.0
#: How often a waiting client looks at the cluster's workers.
POLL_SECONDS = 1.0


def _connect(scheduler: str, connect_timeout: str, security, deadline: float) -> Client:
    """A client of ``scheduler``, made in a helper thread that is abandoned after ``deadline`` seconds."""
    made: list = []

    def attempt() -> None:
        try:
            made.append(Client(scheduler, timeout=connect_timeout, security=security))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller
            made.append(exc)

    thread = threading.Thread(target=attempt, name="pysim-dask-connect", daemon=True)
    thread.start()
    thread.join(deadline)
    if not made:
        raise EngineError(f"--scheduler {scheduler!r}: no Dask scheduler answered within {deadline:g} s "
                          "(the address accepts connections but does not speak Dask's protocol)")
    if isinstance(made[0], BaseException):
        exc = made[0]
        raise EngineError(f"--scheduler {scheduler!r}: no Dask scheduler answered ({type(exc).__name__}: {exc})")
    return made[0]


class FmuShipment(WorkerPlugin):
    """Worker plugin carrying the client's FMU as bytes.

    On each worker (also those that join later) it writes the bytes to a file
    named by their hash in the worker's own directory and points
    ``$SPURGEAR_FMU`` at it; every system without an explicit ``fmu_path``
    (all those the command line builds) then loads that copy.
    """

    name = "pysim-fmu"

    def __init__(self, fmu_path: Path) -> None:
        self.data = fmu_path.read_bytes()
        self.digest = hashlib.sha256(self.data).hexdigest()[:16]

    def setup(self, worker=None) -> None:
        folder = Path(getattr(worker, "local_directory", None) or tempfile.gettempdir())
        local = folder / f"SpurGearPair-{self.digest}.fmu"
        if not local.exists():
            partial = local.with_name(f"{local.name}.{os.getpid()}.part")
            partial.write_bytes(self.data)
            partial.replace(local)
        os.environ["SPURGEAR_FMU"] = str(local)


class DaskEngine:
    """Chunks of points as Dask tasks, at most a few per worker in flight.

    Parameters
    ----------
    scheduler : str, optional
        Address of an existing scheduler, e.g. ``tcp://10.0.0.5:8786``.
    local_workers : int, optional
        Start a local cluster of this many single-threaded worker processes instead.
    fmu_path : Path, optional
        FMU sent to the workers; default ``$SPURGEAR_FMU`` or ``build/SpurGearPair.fmu``.
    connect_timeout : str
        How long to wait for ``scheduler`` to answer (a Dask duration, e.g. ``"20s"``).

    Raises
    ------
    EngineError
        When no scheduler answers at ``scheduler``.
    """

    def __init__(self, scheduler: str | None = None, local_workers: int | None = None,
                 fmu_path: Path | None = None, connect_timeout: str = CONNECT_TIMEOUT, *,
                 dashboard: bool = False, tls: TlsFiles | None = None,
                 no_workers_seconds: float = NO_WORKERS_SECONDS) -> None:
        if (scheduler is None) == (local_workers is None):
            raise EngineError("a Dask engine needs exactly one of a scheduler address or a local worker count")
        fmu_path = fmu_file(fmu_path)
        if not fmu_path.is_file():
            raise FileNotFoundError(f"FMU not found at {fmu_path}; build it with `make fmu`")
        self._cluster = None
        self._no_workers_seconds = no_workers_seconds
        if scheduler is not None:
            security = None
            if tls is not None:
                security = Security(tls_ca_file=tls.ca_file, tls_client_cert=tls.cert, tls_client_key=tls.key,
                                    require_encryption=True)
            self.client = _connect(scheduler, connect_timeout, security, HANDSHAKE_SECONDS)
        else:
            # one thread per worker process: a process holds one FMU instance. Everything on the loopback
            # interface, the scheduler's HTTP pages too (on a free port); the dashboard (no
            # authentication) only when asked for
            self._cluster = LocalCluster(n_workers=local_workers, threads_per_worker=1, processes=True,
                                         host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                         scheduler_kwargs={"dashboard": dashboard}, silence_logs=logging.ERROR)
            self.client = Client(self._cluster)
            if dashboard:
                print(f"pysim: Dask dashboard at {self.client.dashboard_link}", file=sys.stderr)
        self.client.register_plugin(FmuShipment(fmu_path))

    @property
    def workers(self) -> int:
        """Worker threads of the cluster now (at least 1)."""
        return max(1, sum(self.client.nthreads().values()))

    def imap(self, func: Callable[..., Any], points: Iterable[IndexedArgs],
             total: int | None = None, chunk: int | None = None) -> Iterator[tuple[int, Any]]:
        """Yield ``(index, func(*args))`` per point as chunks finish; see :mod:`pysim.runs.engines`."""
        workers = self.workers
        chunks = chunked(points, chunk or chunk_size(total, workers))

        def submit(chunk: list[IndexedArgs]):
            return self.client.submit(run_chunk, func, chunk, pure=False)

        pending = {submit(c) for c in itertools.islice(chunks, CHUNKS_IN_FLIGHT_PER_WORKER * workers)}
        workerless_since: float | None = None
        try:
            while pending:
                try:
                    done, _ = wait(pending, timeout=POLL_SECONDS, return_when="FIRST_COMPLETED")
                except TimeoutError:  # distributed's wait raises where concurrent.futures' returns
                    done = set()
                if not done:
                    # nothing finished: is anyone still working on it?
                    if self.client.nthreads():
                        workerless_since = None
                    elif workerless_since is None:
                        workerless_since = time.monotonic()
                    elif time.monotonic() - workerless_since >= self._no_workers_seconds:
                        raise EngineError(f"the Dask cluster has had no workers for {self._no_workers_seconds:g} s "
                                          f"with {len(pending)} chunks of points waiting; start workers or rerun "
                                          "the command (finished points are kept)")
                    continue
                for future in done:
                    pending.discard(future)
                    results = future.result()
                    future.release()
                    yield from results
                    chunk = next(chunks, None)
                    if chunk is not None:
                        pending.add(submit(chunk))
        except BaseException:
            for future in list(pending):
                future.cancel()
            raise

    def close(self) -> None:
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()
