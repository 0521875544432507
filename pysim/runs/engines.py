"""Where multi-point jobs run: a local process pool (default) or a Dask cluster.

Both engines take the same stream of ``(index, args)`` points, group them in
chunks, keep at most a fixed number of chunks in flight (back-pressure: the
argument stream is read only as fast as results come back, so memory does not
grow with the number of points) and yield ``(index, func(*args))`` as chunks
finish.

:class:`SerialEngine` runs in this process, :class:`ProcessEngine` on forked
local processes, and :class:`pysim.runs.dask_engine.DaskEngine` on an existing or a
local Dask cluster (``--scheduler ADDRESS``, ``--cluster local:N``).

The active engine is set for a block of code with :func:`use_engine`;
:func:`pysim.runs.parallel.imap_points` (every sweep, impact map, chart and the
study) runs on it.

Local pool workers die with their client: each asks the kernel for SIGKILL when its parent dies
(``prctl(PR_SET_PDEATHSIG)``), so a client killed with SIGKILL leaves no orphaned workers behind.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import ctypes
import itertools
import multiprocessing as mp
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any, Protocol

#: Chunks in flight per worker: enough to keep every worker busy while the
#: client handles results, few enough that memory stays flat.
CHUNKS_IN_FLIGHT_PER_WORKER = 3
#: Largest number of points per chunk (a chunk is one scheduled task).
MAX_CHUNK = 16
#: A chunk whose worker died this many times is not tried again (Dask's default allowed-failures + 1).
MAX_WORKER_DEATHS = 4

IndexedArgs = tuple[int, tuple]


class EngineError(ValueError):
    """A bad engine specification (the message names the option and what is allowed)."""


@dataclass(frozen=True)
class TlsFiles:
    """The PEM files of a TLS connection to a Dask scheduler (``--tls-ca-file``, ``--tls-cert``, ``--tls-key``)."""

    ca_file: str | None
    cert: str | None
    key: str | None

    @classmethod
    def from_options(cls, ca_file: str | None, cert: str | None, key: str | None) -> TlsFiles | None:
        """None when no TLS option is given."""
        return None if ca_file is None and cert is None and key is None else cls(ca_file, cert, key)

    def check(self) -> None:
        """Refuse a missing option or file.

        Raises
        ------
        EngineError
            Naming the option.
        """
        for option, value in (("--tls-ca-file", self.ca_file), ("--tls-cert", self.cert), ("--tls-key", self.key)):
            if value is None:
                raise EngineError(f"{option} is missing: TLS needs --tls-ca-file, --tls-cert and --tls-key together")
            if not os.path.isfile(value):
                raise EngineError(f"{option} {value}: no such file (a PEM file is needed)")


def default_jobs() -> int:
    """Number of local cores available to this process."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def chunk_size(total: int | None, workers: int) -> int:
    """Points per chunk: about eight chunks per worker, at most :data:`MAX_CHUNK`."""
    if not total:
        return MAX_CHUNK
    return max(1, min(MAX_CHUNK, total // (8 * workers)))


def chunked(points: Iterable[IndexedArgs], size: int) -> Iterator[list[IndexedArgs]]:
    """Consecutive lists of ``size`` points (the last may be shorter), read lazily."""
    iterator = iter(points)
    while chunk := list(itertools.islice(iterator, size)):
        yield chunk


# One lock per worker process: a session (one FMU instance) must not be used by
# two threads at once, so a multi-threaded Dask worker runs its chunks one at a time.
_SESSION_LOCK = threading.Lock()


def run_chunk(func: Callable[..., Any], chunk: list[IndexedArgs]) -> list[tuple[int, Any]]:
    """Evaluate one chunk in a worker: ``[(index, func(*args)), ...]``."""
    with _SESSION_LOCK:
        return [(index, func(*args)) for index, args in chunk]


#: Linux prctl option: the signal a process gets when its parent dies.
_PR_SET_PDEATHSIG = 1


def _die_with_parent(parent_pid: int) -> None:
    """Tie this worker's life to its client's: the kernel kills it when the client dies (even by
    SIGKILL, which runs no cleanup), and a client that died before this ran is seen at once."""
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # no prctl here: the getppid check below still holds at start
            pass
    if os.getppid() != parent_pid:
        os._exit(1)


def _worker_start(parent_pid: int) -> None:
    # Ctrl-C reaches the whole process group; only the parent reacts (it stops
    # the pool and keeps the finished points), so workers exit without tracebacks.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(parent_pid)


class Engine(Protocol):
    """What :func:`pysim.runs.parallel.imap_points` needs of an engine."""

    workers: int

    def imap(self, func: Callable[..., Any], points: Iterable[IndexedArgs],
             total: int | None = None, chunk: int | None = None) -> Iterator[tuple[int, Any]]:
        """Yield ``(index, func(*args))`` per point, in completion order; ``chunk`` points per scheduled
        task (default :func:`chunk_size`)."""

    def close(self) -> None:
        """Release the workers."""


class SerialEngine:
    """Every point in this process (``--jobs 1``)."""

    workers = 1

    def imap(self, func: Callable[..., Any], points: Iterable[IndexedArgs],
             total: int | None = None, chunk: int | None = None) -> Iterator[tuple[int, Any]]:
        for index, args in points:
            yield index, func(*args)

    def close(self) -> None:
        pass


class ProcessEngine:
    """A pool of forked local worker processes.

    A worker that dies (killed, out of memory) breaks the pool; the engine
    starts a new pool and resubmits the chunks that were in flight, up to
    :data:`MAX_WORKER_DEATHS` times per chunk.

    Parameters
    ----------
    jobs : int, optional
        Worker processes; default all local cores.
    """

    def __init__(self, jobs: int | None = None) -> None:
        self.workers = jobs or default_jobs()
        self._pool: cf.ProcessPoolExecutor | None = None

    def _executor(self) -> cf.ProcessPoolExecutor:
        if self._pool is None:
            # workers are forked by this (the client's main) thread, so the parent-death signal
            # fires when the client process ends, not when some helper thread does
            self._pool = cf.ProcessPoolExecutor(self.workers, mp_context=mp.get_context("fork"),
                                                initializer=_worker_start, initargs=(os.getpid(),))
        return self._pool

    def imap(self, func: Callable[..., Any], points: Iterable[IndexedArgs],
             total: int | None = None, chunk: int | None = None) -> Iterator[tuple[int, Any]]:
        chunks = chunked(points, chunk or chunk_size(total, self.workers))
        window = CHUNKS_IN_FLIGHT_PER_WORKER * self.workers
        in_flight: dict[cf.Future, tuple[list[IndexedArgs], cf.ProcessPoolExecutor, int]] = {}

        def submit(chunk: list[IndexedArgs], failures: int = 0) -> None:
            pool = self._executor()
            try:
                future = pool.submit(run_chunk, func, chunk)
            except cf.process.BrokenProcessPool:  # a worker died since the last result
                self._discard(pool)
                pool = self._executor()
                future = pool.submit(run_chunk, func, chunk)
            in_flight[future] = (chunk, pool, failures)

        try:
            for chunk in itertools.islice(chunks, window):
                submit(chunk)
            while in_flight:
                done, _ = cf.wait(in_flight, return_when=cf.FIRST_COMPLETED)
                for future in done:
                    chunk, pool, failures = in_flight.pop(future)
                    try:
                        results = future.result()
                    except (cf.process.BrokenProcessPool, cf.CancelledError):
                        # the pool lost a worker: this chunk goes to a new pool
                        self._discard(pool)
                        if failures + 1 >= MAX_WORKER_DEATHS:
                            raise RuntimeError(f"worker processes died {failures + 1} times on the points "
                                               f"{[i for i, _ in chunk]}; giving up") from None
                        submit(chunk, failures + 1)
                        continue
                    yield from results
                    next_chunk = next(chunks, None)
                    if next_chunk is not None:
                        submit(next_chunk)
        except BaseException:
            # stopped (Ctrl-C, the caller closed the stream): no chunk may still run after this returns
            for future in in_flight:
                future.cancel()
            self.close()
            raise

    def _discard(self, pool: cf.ProcessPoolExecutor | None) -> None:
        if pool is not None and pool is self._pool:
            self._pool = None
            pool.shutdown(wait=False, cancel_futures=True)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
        self._pool = None


def parse_cluster(text: str) -> int:
    """Workers of a ``--cluster local:N`` specification.

    Raises
    ------
    EngineError
        Unless ``text`` is ``local:N`` with a whole number ``N >= 1``.
    """
    kind, _, count = text.partition(":")
    if kind != "local" or not count.isdigit() or int(count) < 1:
        raise EngineError(f"--cluster {text!r} is not allowed: write local:N with a whole number N >= 1")
    return int(count)


_ACTIVE: list[Engine] = []


def active_engine() -> Engine | None:
    """The engine set by the innermost :func:`use_engine`, or None."""
    return _ACTIVE[-1] if _ACTIVE else None


@contextlib.contextmanager
def use_engine(engine: Engine, close: bool = True) -> Iterator[Engine]:
    """Run every :func:`pysim.runs.parallel.imap_points` inside the block on ``engine``; close it after unless not ``close``."""
    _ACTIVE.append(engine)
    try:
        yield engine
    finally:
        _ACTIVE.pop()
        if close:
            engine.close()
