"""The campaign on a Dask cluster (``onedemo study --scheduler``): the same jobs, retried when a worker dies.

``--scheduler tcp://HOST:PORT`` connects to a running Dask scheduler (:class:`distributed.Client`);
``--scheduler local:N`` starts a :class:`distributed.LocalCluster` of N single-threaded worker processes here.
Dask is the optional extra ``onedemo[cluster]``: this module imports it only when a cluster is asked for.

A stage's jobs are submitted together (one ``Client.map``), each as one task with a key of its own (the stage, a
token of the submission and the job's place), ``retries`` :data:`RETRIES` and ``pure=False``; the results are
gathered in the order of the jobs, and each job is a frozen value seeded from the campaign's seed and its key,
never from where or when it runs, so the report is the pool's, byte for byte. A worker that dies in the middle of
a job costs a retry: the scheduler resubmits the job elsewhere (the scheduler's ``allowed-failures``), as it does
a job that raised (``retries``); a job tried :data:`RETRIES` + 1 times fails the campaign with its label and the
worker's error (:class:`onedemo.app.campaign.pool.JobError`). A worker that dies costs a retry to every job it
held: the one it was running and those the scheduler had already sent it to run next. A local cluster's scheduler
(:data:`LOCAL_SCHEDULER`) allows :data:`RETRIES` lost workers a job and sends a worker two jobs a thread, the one
it runs and the next, when a stage is large enough for Dask to queue it; a remote scheduler keeps its own
configuration (docs/cluster.md). A finished job's result is taken at once and its task released, so a worker that
dies holds no result that would have to be computed again.

How many jobs were run again is read from the scheduler's task states (``suspicious``: runs lost with a worker;
``retries``: runs left after an error) while the stage's futures are held, by a function that travels by value,
so the scheduler needs no onedemo. Workers must run the same onedemo version as this process: the versions are
compared on connecting (a mismatch is refused with the worker's address and version) and every job checks again
on its worker before it runs. An address where nothing listens (an unknown host, a closed port) is refused at
once, before Dask is even imported, and one where no scheduler answers within :data:`CONNECT_TIMEOUT_S` too;
a cluster with no worker for :data:`NO_WORKERS_S` fails the stage instead of waiting for ever.
"""

from __future__ import annotations

import logging
import queue
import re
import socket
import time
import uuid
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from typing import Any, TypeVar

import onedemo
from onedemo.app.campaign.pool import JobError, Status
from onedemo.errors import InputError, OnedemoError

T = TypeVar("T")
R = TypeVar("R")

RETRIES = 2
"""Runs of a job after its first: three tries in all, whether a worker died or the job raised."""
CONNECT_TIMEOUT_S = 5.0
"""How long to wait for a scheduler to answer."""
NO_WORKERS_S = 60.0
"""How long a stage waits with no worker connected before it fails."""
LOCAL_SCHEDULER = {
    "distributed.scheduler.allowed-failures": RETRIES,
    "distributed.scheduler.worker-saturation": 2.0,
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.preload": ["onedemo.app.campaign.worker"],
}
"""A local cluster: three tries a job, and two jobs a thread sent to a worker, the one it runs and the next, when the
stage is large enough for Dask to queue its jobs on the scheduler (more than twice the threads): with one, a worker
that finished a job waited a round trip through the scheduler for the next, 8 ms a job where the next one ready
takes 1.5 ms (``bench/bench_study_scaling.py``'s engine's cost, 3 % of one worker's time then). Its workers run
without Dask's statistical profiler (a thread that samples every task's stack every 10 ms), and their event loops
check their own health once a second and the machine's load every 5 s instead of every 20 ms and 0.5 s: on two cores
those wake-ups took a quarter of a worker's processor time from the jobs (``bench/bench_study_scaling.py``). The
workers import the jobs' modules while they start (:mod:`onedemo.app.campaign.worker`), not inside the first job."""
POLL_S = 1.0
"""How often the workers and the retries are read while a stage runs."""

_ADDRESS = re.compile(r"^(tcp|tls|ws|wss)://[^\s/:]+:\d{1,5}$")
_LOCAL = re.compile(r"^local:(\d+)$")


class ClusterError(OnedemoError):
    """The cluster cannot run the campaign (no worker for too long, the scheduler lost)."""


def check_scheduler(text: str) -> str | int:
    """The scheduler's address, or the number of local workers of ``local:N``.

    Raises:
        InputError: ``text`` is neither ``SCHEME://HOST:PORT`` nor ``local:N`` with N ≥ 1.
    """
    local = _LOCAL.match(text)
    if local is not None and int(local.group(1)) >= 1:
        return int(local.group(1))
    if _ADDRESS.match(text):
        return text
    raise InputError(
        "--scheduler",
        0,
        f"expected tcp://HOST:PORT (a running Dask scheduler) or local:N (N ≥ 1 worker processes here), found {text!r}",
    )


def _reach(address: str) -> None:
    """Opens a TCP connection to the scheduler's host and port, so an address where nothing listens fails at once.

    Raises:
        InputError: The host is unknown or nothing answers on the port within :data:`CONNECT_TIMEOUT_S`.
    """
    host, port = address.split("://", 1)[1].rsplit(":", 1)
    try:
        socket.create_connection((host, int(port)), timeout=CONNECT_TIMEOUT_S).close()
    except OSError as err:
        reason = err.strerror or " ".join(str(err).split()) or type(err).__name__
        raise InputError("--scheduler", 0, f"expected a Dask scheduler at {address}, found none ({reason})") from None


def _silent_status(stage: str, workers: int, retried: int) -> None:
    return None


@contextmanager
def dask_engine(scheduler: str, status: Status | None = None) -> Iterator[DaskEngine]:
    """Connects to the scheduler of ``scheduler`` (or starts ``local:N``), checks the workers, yields the engine.

    Raises:
        InputError: Dask is not installed, the address is malformed, no scheduler answers there, or a worker
            runs another onedemo version.
    """
    where = check_scheduler(scheduler)
    if isinstance(where, str):
        _reach(where)
    try:
        import dask
        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError(
            "--scheduler", 0, "expected Dask for --scheduler, found it not installed: pip install 'onedemo[cluster]'"
        ) from None
    if isinstance(where, int):
        with (
            dask.config.set(LOCAL_SCHEDULER),
            LocalCluster(  # type: ignore[no-untyped-call]
                n_workers=where,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",
                silence_logs=logging.ERROR,
            ) as cluster,
            Client(cluster) as client,  # type: ignore[no-untyped-call]
        ):
            yield _checked(DaskEngine(client, scheduler, status or _silent_status))
        return
    try:
        client = Client(where, timeout=CONNECT_TIMEOUT_S)  # type: ignore[no-untyped-call]
    except (OSError, TimeoutError) as err:
        message = " ".join(str(err).split()) or type(err).__name__
        raise InputError(
            "--scheduler",
            0,
            f"expected a Dask scheduler at {where}, found none within {CONNECT_TIMEOUT_S:.0f} s ({message})",
        ) from None
    with client:
        yield _checked(DaskEngine(client, scheduler, status or _silent_status))


def _checked(engine: DaskEngine) -> DaskEngine:
    """The engine, once every connected worker runs this process's onedemo version."""
    found = engine.client.run(_version_probe(), on_error="return")
    for address, version in sorted(found.items()):
        if isinstance(version, BaseException):
            version = f"no onedemo ({type(version).__name__}: {version})"
        if version != onedemo.__version__:
            raise InputError(
                "--scheduler",
                0,
                f"expected every worker to run onedemo {onedemo.__version__}, found {address} running {version}: "
                f"install onedemo {onedemo.__version__} on the workers (pip install 'onedemo[cluster]')",
            )
    return engine


class DaskEngine:
    """A Dask cluster as a campaign engine.

    Args:
        client: The connected client.
        name: The ``--scheduler`` value.
        status: Told of the workers and the retries while a stage runs.
    """

    def __init__(self, client: Any, name: str, status: Status) -> None:
        self.client = client
        self.name = name
        self._status = status
        self._retried: dict[str, set[str]] = {}

    @property
    def workers(self) -> int:
        """The workers connected to the scheduler now."""
        return len(self.client.scheduler_info(n_workers=-1)["workers"])

    @property
    def dashboard(self) -> str | None:
        """The dashboard's address, when the scheduler serves one."""
        services = self.client.scheduler_info(n_workers=0).get("services", {})
        return str(self.client.dashboard_link) if "dashboard" in services else None

    def retried(self) -> Mapping[str, int]:
        """Stage → jobs run again after a worker died or the job raised."""
        return {stage: len(keys) for stage, keys in self._retried.items() if keys}

    def map(
        self, stage: str, fn: Callable[[T], R], jobs: Sequence[T], labels: Sequence[str], tick: Callable[[], None]
    ) -> tuple[R, ...]:
        """``fn`` over ``jobs`` on the cluster, results in the order of the jobs.

        Raises:
            JobError: A job was tried :data:`RETRIES` + 1 times and failed each time.
            ClusterError: No worker was connected for :data:`NO_WORKERS_S`, or the scheduler lost the jobs.
        """
        token = uuid.uuid4().hex[:10]
        slug = re.sub(r"[^a-z]+", "-", stage.lower()).strip("-")
        keys = [f"{slug}-{token}-{i}" for i in range(len(jobs))]
        place = {key: i for i, key in enumerate(keys)}
        finished: queue.SimpleQueue[Any] = queue.SimpleQueue()
        futures = self.client.map(
            run_guarded,
            [onedemo.__version__] * len(jobs),
            [fn] * len(jobs),
            list(jobs),
            key=keys,
            retries=RETRIES,
            pure=False,
        )
        for future in futures:
            future.add_done_callback(finished.put)
        self._retried.setdefault(stage, set())
        watch = _Watch(self, stage, keys)
        results: list[Any] = [None] * len(keys)
        done = 0
        while done < len(keys):
            try:
                future = finished.get(timeout=POLL_S)
            except queue.Empty:
                watch.look()
                continue
            if future.status != "finished":
                raise self._failure(stage, future, labels[place[future.key]])
            results[place[future.key]] = future.result()
            watch.received(future)
            done += 1
            tick()
            watch.look_now_and_then()
        watch.look()
        return tuple(results)

    def attempts(self, keys: Sequence[str]) -> dict[str, int]:
        """Key → runs of the job after its first, from the scheduler's task states."""
        found: dict[str, int] = self.client.run_on_scheduler(_attempts_probe(), list(keys), RETRIES)
        return found

    def note_retries(self, stage: str, keys: Sequence[str]) -> int:
        """Reads the stage's retries from the scheduler; the stage's jobs retried so far."""
        self._retried[stage].update(key for key, extra in self.attempts(keys).items() if extra > 0)
        return len(self._retried[stage])

    def _failure(self, stage: str, future: Any, label: str) -> OnedemoError:
        """The error of a job that ended without a result."""
        if future.status == "cancelled":
            return ClusterError(f"the scheduler {self.name} lost the job {label!r}: was it stopped?")
        error = future.exception()
        extra = self.attempts([future.key]).get(future.key, RETRIES)
        if extra:
            self._retried[stage].add(future.key)
        killed = type(error).__name__ == "KilledWorker"
        return JobError(label, extra + (0 if killed else 1), " ".join(f"{type(error).__name__}: {error}".split()))


class _Watch:
    """The workers and the retries of a running stage, read every :data:`POLL_S` and told to the status.

    A finished job's result is taken at once, and its task released once its retries have been read, so the
    scheduler forgets it and a worker that dies later holds nothing to recompute.
    """

    def __init__(self, engine: DaskEngine, stage: str, keys: Sequence[str]) -> None:
        self.engine = engine
        self.stage = stage
        self.pending = set(keys)
        self.received_futures: list[Any] = []
        self.last = 0.0
        self.no_workers_since: float | None = None

    def received(self, future: Any) -> None:
        self.pending.discard(future.key)
        self.received_futures.append(future)

    def look_now_and_then(self) -> None:
        if time.monotonic() - self.last >= POLL_S:
            self.look()

    def look(self) -> None:
        now = time.monotonic()
        self.last = now
        workers = self.engine.workers
        if workers:
            self.no_workers_since = None
        elif self.no_workers_since is None:
            self.no_workers_since = now
        elif now - self.no_workers_since > NO_WORKERS_S:
            raise ClusterError(
                f"no worker connected to {self.engine.name} for {NO_WORKERS_S:.0f} s during {self.stage}: "
                f"start workers with `dask worker {self.engine.name}`"
            )
        held = [f.key for f in self.received_futures]
        retried = self.engine.note_retries(self.stage, [*sorted(self.pending), *held])
        for future in self.received_futures:
            future.release()
        self.received_futures = []
        self.engine._status(self.stage, workers, retried)


class WorkerVersionError(OnedemoError):
    """A worker runs another onedemo version than the campaign's."""


def run_guarded(version: str, fn: Callable[[T], R], job: T) -> R:
    """``fn(job)`` on a worker, once the worker's onedemo is ``version``.

    Raises:
        WorkerVersionError: The worker runs another version.
    """
    if onedemo.__version__ != version:
        raise WorkerVersionError(f"this worker runs onedemo {onedemo.__version__}, the campaign {version}")
    return fn(job)


def _version_probe() -> Callable[[], str]:
    """A function returning the worker's onedemo version; made here so it travels by value."""

    def version() -> str:
        import onedemo as worker_onedemo

        return str(worker_onedemo.__version__)

    return version


def _attempts_probe() -> Callable[..., dict[str, int]]:
    """A function run on the scheduler: key → runs after the first; made here so it travels by value."""

    def attempts(keys: list[str], retries: int, dask_scheduler: Any = None) -> dict[str, int]:
        out = {}
        for key in keys:
            task = dask_scheduler.tasks.get(key)
            if task is not None:
                out[key] = int(task.suspicious) + retries - int(task.retries)
        return out

    return attempts
