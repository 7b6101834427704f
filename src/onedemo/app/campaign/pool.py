"""The campaign's engines: where a stage's jobs run, results always in the order of the jobs.

Every unit of work is a frozen value that pickles, and the function run on it is defined at the top of a
module, so a worker needs nothing but its job. An :class:`Engine` maps such a function over a stage's jobs and
returns the results in the order of the jobs, whatever order the workers finish in, so a campaign's result
depends neither on the engine, nor on the number of workers, nor on the start method. Three engines exist:

- :class:`InProcess` (``jobs=1``): every job runs in this process, one after the other;
- :class:`ProcessPool`: a process pool under an explicit start method, ``fork`` (workers copy the parent) or
  ``spawn`` (fresh interpreters that import onedemo); one pool serves every stage of a campaign, so spawned
  workers import the pipeline once. Under ``spawn`` a worker imports the parent's main script, so a script that
  runs a campaign must keep its work under ``if __name__ == "__main__":`` (``onedemo`` and ``python -m
  onedemo`` do);
- the Dask engine of :mod:`onedemo.app.campaign.cluster` (``--scheduler``), with retries.

A :class:`WorkerPool` is an engine seen by one campaign: it carries the progress display and the campaign's
*scope* (``seed 3`` in a seed sweep), which prefixes every job's label, so an error names the seed and the job.
Nothing is shared through module globals.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Literal, Protocol, TypeVar

from onedemo.errors import OnedemoError

T = TypeVar("T")
R = TypeVar("R")

StartMethod = Literal["fork", "spawn"]
START_METHODS: tuple[StartMethod, ...] = ("fork", "spawn")
"""How worker processes start: ``fork`` copies this process, ``spawn`` starts a fresh interpreter."""

Progress = Callable[[str, int], Callable[[], None]]
"""``progress(stage, total)`` returns a callable ticked once per finished job of the stage."""

Status = Callable[[str, int, int], None]
"""``status(stage, workers connected, jobs of the stage retried so far)``, told by an engine that knows."""

CHUNK_SIZE = 2
"""Jobs handed to a process-pool worker at a time: small, since a job costs milliseconds to seconds."""


class JobError(OnedemoError):
    """A campaign job failed for good: its label, how often it was tried and the worker's error.

    Args:
        label: The job's label (the stage, the seed and what the job is).
        attempts: How many times it was tried.
        error: The worker's error, as one line.
    """

    def __init__(self, label: str, attempts: int, error: str) -> None:
        self.label = label
        self.attempts = attempts
        self.error = error
        times = "once" if attempts == 1 else f"{attempts} times"
        super().__init__(f"the job {label!r} failed {times}; the worker's error: {error}")

    def __reduce__(self) -> tuple[type[JobError], tuple[str, int, str]]:
        """Pickles with its three fields."""
        return (type(self), (self.label, self.attempts, self.error))


class Engine(Protocol):
    """Where jobs run: results in the order of the jobs."""

    @property
    def name(self) -> str:
        """What runs the jobs, for people (``4 processes (fork)``, ``local:3``, ``tcp://host:8786``)."""
        ...

    @property
    def workers(self) -> int:
        """The workers connected now."""
        ...

    @property
    def dashboard(self) -> str | None:
        """The address of a dashboard that shows the jobs, when there is one."""
        ...

    def map(
        self, stage: str, fn: Callable[[T], R], jobs: Sequence[T], labels: Sequence[str], tick: Callable[[], None]
    ) -> tuple[R, ...]:
        """``fn`` over ``jobs`` (labelled ``labels``), ``tick`` once per finished job, results in job order."""
        ...

    def retried(self) -> Mapping[str, int]:
        """Stage → jobs that were run again after a worker died or raised (so far)."""
        ...


class InProcess:
    """Every job in this process, one after the other."""

    name = "this process"
    workers = 1
    dashboard = None

    def map(
        self, stage: str, fn: Callable[[T], R], jobs: Sequence[T], labels: Sequence[str], tick: Callable[[], None]
    ) -> tuple[R, ...]:
        """``fn`` over ``jobs`` here."""
        out = []
        for job in jobs:
            out.append(fn(job))
            tick()
        return tuple(out)

    def retried(self) -> Mapping[str, int]:
        """Nothing is retried here."""
        return {}


class ProcessPool:
    """A process pool of this machine.

    Args:
        executor: The pool.
        workers: Its number of worker processes.
        start_method: How they started.
    """

    def __init__(self, executor: ProcessPoolExecutor, workers: int, start_method: StartMethod) -> None:
        self.executor = executor
        self.workers = workers
        self.name = f"{workers} processes ({start_method})"
        self.dashboard: str | None = None

    def map(
        self, stage: str, fn: Callable[[T], R], jobs: Sequence[T], labels: Sequence[str], tick: Callable[[], None]
    ) -> tuple[R, ...]:
        """``fn`` over ``jobs`` in the pool, a few at a time."""
        out = []
        for result in self.executor.map(fn, jobs, chunksize=CHUNK_SIZE):
            out.append(result)
            tick()
        return tuple(out)

    def retried(self) -> Mapping[str, int]:
        """The pool does not retry."""
        return {}


@dataclass(frozen=True)
class WorkerPool:
    """An engine as one campaign sees it.

    Attributes:
        engine: Where the jobs run.
        progress: Told of every stage and ticked per finished job.
        scope: Prefix of every job's label (``seed 3`` in a sweep; empty for one campaign).
    """

    engine: Engine
    progress: Progress
    scope: str = ""


@dataclass(frozen=True)
class EngineOptions:
    """What to run the jobs on.

    Attributes:
        jobs: Worker processes of the pool (one or fewer: this process); unused with ``scheduler``.
        start_method: How the pool's processes start, ``fork`` or ``spawn``; the result is the same.
        scheduler: ``tcp://HOST:PORT`` or ``local:N`` for a Dask cluster, ``None`` for the pool.
    """

    jobs: int = 1
    start_method: StartMethod = "fork"
    scheduler: str | None = None


def silent(stage: str, total: int) -> Callable[[], None]:
    """A progress display that shows nothing."""
    return lambda: None


@contextmanager
def process_engine(jobs: int, start_method: StartMethod = "fork") -> Iterator[Engine]:
    """This process (``jobs`` ≤ 1) or a pool of ``jobs`` worker processes started by ``start_method``.

    Raises:
        ValueError: ``start_method`` is not one of :data:`START_METHODS`.
    """
    if start_method not in START_METHODS:
        raise ValueError(f"expected a start method among {list(START_METHODS)}, got {start_method!r}")
    if jobs <= 1:
        yield InProcess()
        return
    context = multiprocessing.get_context(start_method)
    with ProcessPoolExecutor(max_workers=jobs, mp_context=context) as executor:
        yield ProcessPool(executor, jobs, start_method)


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
    with process_engine(jobs, start_method) as engine:
        yield WorkerPool(engine, progress or silent)


def run_jobs(
    pool: WorkerPool,
    stage: str,
    fn: Callable[[T], R],
    jobs: Sequence[T],
    labels: Sequence[str] | None = None,
) -> tuple[R, ...]:
    """``fn`` over every job of a stage, results in the order of ``jobs``.

    Args:
        pool: Where the jobs run.
        stage: The stage's name, for the progress display.
        fn: A top-level function (workers receive it by reference).
        jobs: Values that pickle.
        labels: What each job is, for errors (``job 3 of 12`` by default).

    Raises:
        JobError: A job failed for good on a cluster (the process pool and this process raise the job's error).
    """
    tick = pool.progress(stage, len(jobs))
    names = list(labels) if labels is not None else [f"job {i + 1} of {len(jobs)}" for i in range(len(jobs))]
    prefix = f"{stage}, {pool.scope}, " if pool.scope else f"{stage}, "
    return pool.engine.map(stage, fn, jobs, [prefix + name for name in names], tick)
