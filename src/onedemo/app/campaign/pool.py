"""The campaign's worker pool: a process pool under an explicit start method, results in input order.

Every unit of work is a frozen value that pickles, and the function run on it is defined at the top of a
module, so a worker needs nothing but its job: the pool behaves the same under ``fork`` (workers copy the
parent) and ``spawn`` (fresh interpreters that import onedemo). Nothing is shared through module globals.
:func:`run_jobs` maps a function over a stage's jobs and returns the results in the order of the jobs, whatever
order the workers finish in, so a campaign's result depends neither on the number of workers nor on the start
method. One pool serves every stage of a campaign, so spawned workers import the pipeline once. With one job
(``jobs=1``) the work runs in this process. Under ``spawn`` a worker imports the parent's main script, so a
script that runs a campaign must keep its work under ``if __name__ == "__main__":`` (``onedemo`` and
``python -m onedemo`` do).
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Literal, TypeVar

T = TypeVar("T")
R = TypeVar("R")

StartMethod = Literal["fork", "spawn"]
START_METHODS: tuple[StartMethod, ...] = ("fork", "spawn")
"""How worker processes start: ``fork`` copies this process, ``spawn`` starts a fresh interpreter."""

Progress = Callable[[str, int], Callable[[], None]]
"""``progress(stage, total)`` returns a callable ticked once per finished job of the stage."""

CHUNK_SIZE = 2
"""Jobs handed to a worker at a time: small, since a job costs milliseconds to seconds."""


@dataclass(frozen=True)
class WorkerPool:
    """Where a stage's jobs run.

    Attributes:
        executor: The process pool, ``None`` to run in this process.
        progress: Told of every stage and ticked per finished job.
    """

    executor: Executor | None
    progress: Progress


def _silent(stage: str, total: int) -> Callable[[], None]:
    return lambda: None


@contextmanager
def worker_pool(
    jobs: int, start_method: StartMethod = "fork", progress: Progress | None = None
) -> Iterator[WorkerPool]:
    """A pool of ``jobs`` worker processes started by ``start_method``, shut down on exit.

    Args:
        jobs: Worker processes; one or fewer runs every job in this process.
        start_method: ``fork`` or ``spawn``.
        progress: ``progress(stage, total)`` returns a callable ticked once per finished job.

    Raises:
        ValueError: ``start_method`` is not one of :data:`START_METHODS`.
    """
    if start_method not in START_METHODS:
        raise ValueError(f"expected a start method among {list(START_METHODS)}, got {start_method!r}")
    tick_factory = progress or _silent
    if jobs <= 1:
        yield WorkerPool(None, tick_factory)
        return
    context = multiprocessing.get_context(start_method)
    with ProcessPoolExecutor(max_workers=jobs, mp_context=context) as executor:
        yield WorkerPool(executor, tick_factory)


def run_jobs(pool: WorkerPool, stage: str, fn: Callable[[T], R], jobs: Sequence[T]) -> tuple[R, ...]:
    """``fn`` over every job of a stage, results in the order of ``jobs``.

    Args:
        pool: Where the jobs run.
        stage: The stage's name, for the progress display.
        fn: A top-level function (workers receive it by reference).
        jobs: Values that pickle.
    """
    tick = pool.progress(stage, len(jobs))
    results = map(fn, jobs) if pool.executor is None else pool.executor.map(fn, jobs, chunksize=CHUNK_SIZE)
    out = []
    for result in results:
        out.append(result)
        tick()
    return tuple(out)
