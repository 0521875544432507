"""Map independent point computations over local cores.

Each worker process loads the FMU once (the per-process session cache) and
handles many points. Results stream back as they complete, so a caller can
write them out immediately and an interrupted run keeps what it finished.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from tqdm import tqdm


def default_jobs() -> int:
    """Number of local cores available to this process."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _ignore_interrupts() -> None:
    # Ctrl-C reaches the whole process group; only the parent reacts (it stops
    # the pool and keeps the finished points), so workers exit without tracebacks.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _call(task: tuple[Callable[..., Any], int, tuple]) -> tuple[int, Any]:
    func, index, args = task
    return index, func(*args)


def imap_points(
    func: Callable[..., Any],
    arguments: Iterable[tuple],
    *,
    jobs: int | None = None,
    desc: str = "points",
    total: int | None = None,
    progress: bool = True,
) -> Iterator[tuple[int, Any]]:
    """Yield ``(index, func(*args))`` for each argument tuple, in completion order.

    Parameters
    ----------
    func : callable
        A module-level function (it is pickled to the workers).
    arguments : iterable of tuple
        Positional arguments per point.
    jobs : int, optional
        Worker processes; default all local cores. ``1`` runs in this process.
    desc : str
        Progress-bar label.
    total : int, optional
        Number of points, for the progress bar.
    progress : bool
        Show a tqdm progress bar on stderr.
    """
    tasks = [(func, i, tuple(args)) for i, args in enumerate(arguments)]
    jobs = default_jobs() if jobs is None else jobs
    bar = tqdm(total=total or len(tasks), desc=desc, disable=not progress, unit="pt", dynamic_ncols=True)
    try:
        if jobs <= 1 or len(tasks) <= 1:
            for task in tasks:
                yield _call(task)
                bar.update()
            return
        chunk = max(1, min(16, len(tasks) // (8 * jobs)))
        with mp.get_context("fork").Pool(jobs, initializer=_ignore_interrupts) as pool:
            for index, value in pool.imap_unordered(_call, tasks, chunksize=chunk):
                yield index, value
                bar.update()
    finally:
        bar.close()
