"""Map independent point computations over the active engine.

:func:`imap_points` is the one entry point of every multi-point job (sweeps,
impact maps, charts, the study). It runs on the engine set by
:func:`pysim.runs.engines.use_engine` (a Dask cluster, say), else on a local pool of
forked processes; each worker process loads the FMU once and handles many
points. Results stream back as they complete, so a caller can write them out
immediately. With a store active (:func:`pysim.runs.store.use_store`) points
already finished by an earlier run are taken from it and every new one is
written to it as it arrives, so an interrupted run resumes where it stopped.
"""

from __future__ import annotations

from array import array
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any

from tqdm import tqdm

from pysim.runs.engines import ProcessEngine, SerialEngine, active_engine, default_jobs
from pysim.runs.store import active_store, point_key

__all__ = ["default_jobs", "imap_points", "worker_count"]


def worker_count(jobs: int | None, n_tasks: int) -> int:
    """Worker processes for ``n_tasks`` points: ``jobs`` (default all cores), at most the cores and the points.

    More processes than cores only add memory (each loads the FMU), and more
    than points start idle workers.
    """
    wanted = default_jobs() if jobs is None else jobs
    return max(1, min(wanted, default_jobs(), n_tasks))


def imap_points(
    func: Callable[..., Any],
    arguments: Iterable[tuple],
    *,
    jobs: int | None = None,
    desc: str = "points",
    total: int | None = None,
    progress: bool = True,
    chunk: int | None = None,
) -> Iterator[tuple[int, Any]]:
    """Yield ``(index, func(*args))`` for each argument tuple, in completion order.

    Points found in the active store come first; the others run on the active
    engine (or a local pool) and are stored as they arrive.

    Parameters
    ----------
    func : callable
        A module-level function (it is pickled to the workers).
    arguments : sequence of tuple
        Positional arguments per point. A sequence (``len`` and indexing; it
        may compute its items on demand) is read point by point, so a large
        grid need not be built in memory; any other iterable is listed first.
    jobs : int, optional
        Worker processes of the local pool; default all local cores, capped by
        :func:`worker_count`. ``1`` runs in this process. Ignored when an
        engine is active.
    desc : str
        Progress-bar label.
    total : int, optional
        Number of points, for the progress bar (default ``len(arguments)``).
    progress : bool
        Show a tqdm progress bar on stderr.
    chunk : int, optional
        Points per scheduled task; default :func:`pysim.runs.engines.chunk_size` (about eight tasks per
        worker). ``1`` for a few long points of unequal cost, so that no two of them queue on one worker.
    """
    if not isinstance(arguments, Sequence):
        arguments = list(arguments)
    store = active_store()
    bar = tqdm(total=total or len(arguments), desc=desc, disable=not progress, unit="pt", dynamic_ncols=True)
    try:
        missing = array("q")
        for index in range(len(arguments)):
            found, value = store.lookup(point_key(func, tuple(arguments[index]))) if store is not None else (False, None)
            if found:
                yield index, value
                bar.update()
            else:
                missing.append(index)
        if not missing:
            return
        engine, owned = active_engine(), False
        if engine is None:
            jobs = worker_count(jobs, len(missing))
            engine, owned = (SerialEngine() if jobs <= 1 else ProcessEngine(jobs)), True
        try:
            points = ((index, tuple(arguments[index])) for index in missing)
            for index, value in engine.imap(func, points, total=len(missing), chunk=chunk):
                if store is not None:
                    store.put(point_key(func, tuple(arguments[index])), value)
                yield index, value
                bar.update()
        finally:
            if owned:
                engine.close()
    finally:
        bar.close()
