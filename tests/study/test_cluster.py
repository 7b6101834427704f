"""The campaign on a Dask cluster: the pool's report byte for byte, a killed worker costs a retry, bad setups fail."""

import math
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from distributed import LocalCluster, default_client

import onedemo
from onedemo.app.campaign.cluster import DaskEngine, dask_engine
from onedemo.app.campaign.pool import Engine, JobError, WorkerPool, run_jobs, silent
from onedemo.cli import main


@pytest.mark.slow
def test_a_campaign_on_a_two_worker_local_cluster_gives_the_pools_report(
    tmp_path: Path, study: Callable[..., str], pool_report: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert study(tmp_path, "--scheduler", "local:2") == pool_report
    err = capsys.readouterr().err
    assert "jobs on local:2: 2 workers connected" in err
    assert "jobs retried after a worker died or failed: 0" in err
    assert '"engine": "local:2"' in (tmp_path / "run.json").read_text(encoding="utf-8")


def _kill_a_worker_running(prefix: str, held: list[int], stop: threading.Event) -> None:
    """Waits for a worker to run a job whose key starts with ``prefix``, then kills it (once).

    ``held`` gets the number of the stage's jobs the worker held.
    """
    while not stop.is_set():
        try:
            client = default_client()  # type: ignore[no-untyped-call]
            busy = {w: keys for w, keys in client.processing().items() if any(k.startswith(prefix) for k in keys)}
        except (ValueError, OSError):  # no client yet, or it is closing
            busy = {}
        if busy:
            worker = sorted(busy)[0]
            pid = client.run(os.getpid, workers=[worker])[worker]
            os.kill(pid, signal.SIGKILL)
            held.append(sum(k.startswith(prefix) for k in busy[worker]))
            return
        time.sleep(0.05)


@pytest.mark.slow
def test_a_worker_killed_in_the_middle_of_a_job_costs_a_retry_and_the_same_report(
    tmp_path: Path, study: Callable[..., str], pool_report: str, capsys: pytest.CaptureFixture[str]
) -> None:
    held: list[int] = []
    stop = threading.Event()
    killer = threading.Thread(target=_kill_a_worker_running, args=("executing-in-physics-", held, stop))
    killer.start()
    try:
        report = study(tmp_path, "--scheduler", "local:2")
    finally:
        stop.set()
        killer.join()
    assert len(held) == 1
    assert report == pool_report
    err = capsys.readouterr().err
    retried = re.search(r"jobs retried after a worker died or failed: (\d+) \(executing in physics (\d+)\)", err)
    assert retried is not None, err
    # every job the killed worker held is run again (one it may have been sent as it died, too); nothing else is
    assert retried.group(1) == retried.group(2)
    assert 1 <= int(retried.group(1)) <= held[0] + 1


@pytest.fixture(scope="module")
def engine() -> Iterator[Engine]:
    with dask_engine("local:2") as cluster:
        yield cluster


def test_a_local_clusters_workers_import_the_jobs_modules_before_their_first_job() -> None:
    def physics_imported() -> bool:  # a local function travels by value: the workers need no tests package
        import sys

        return "onedemo.sim.cell" in sys.modules and "mujoco" in sys.modules

    with dask_engine("local:1") as cluster:
        assert isinstance(cluster, DaskEngine)
        assert set(cluster.client.run(physics_imported).values()) == {True}


def test_a_job_that_raises_three_times_fails_with_its_label_and_the_workers_error(engine: Engine) -> None:
    pool = WorkerPool(engine, silent, "seed 7")
    with pytest.raises(JobError, match=r"'square roots, seed 7, job 2 of 3' failed 3 times; the worker's error: "):
        run_jobs(pool, "square roots", math.sqrt, [4.0, -1.0, 9.0])
    assert engine.retried()["square roots"] >= 1


def test_a_job_that_kills_its_worker_three_times_fails_the_stage_instead_of_hanging(engine: Engine) -> None:
    pool = WorkerPool(engine, silent)
    with pytest.raises(JobError, match=r"'exiting, the exit' failed 3 times; the worker's error: KilledWorker: "):
        run_jobs(pool, "exiting", os._exit, [3], ["the exit"])
    assert run_jobs(pool, "square roots", math.sqrt, [16.0]) == (4.0,)


def test_jobs_come_back_in_input_order_from_the_cluster(engine: Engine) -> None:
    ticks: list[int] = []
    pool = WorkerPool(engine, lambda stage, total: lambda: ticks.append(total))
    assert run_jobs(pool, "negating", abs, [-3, 1, -4, 1, -5, 9, -2]) == (3, 1, 4, 1, 5, 9, 2)
    assert ticks == [7] * 7


def test_an_address_where_nothing_listens_is_refused_at_once_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["study", "--out", str(tmp_path), "--scheduler", "tcp://nowhere:1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --scheduler: expected a Dask scheduler at tcp://nowhere:1, found none (")
    assert err.count("\n") == 1


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--scheduler", "nowhere"], "error: --scheduler: expected tcp://HOST:PORT (a running Dask scheduler) or "),
        (["--scheduler", "local:0"], "found 'local:0'"),
        (["--scheduler", "local:2", "--jobs", "2"], "error: --jobs: expected --jobs only without --scheduler"),
        (["--seeds", "5-2"], "error: --seeds: expected FIRST-LAST with 0 ≤ FIRST < LAST"),
        (["--seeds", "0-19", "--seed", "3"], "error: --seeds: expected --seed S or --seeds A-B, found both"),
    ],
)
def test_bad_cluster_and_seed_options_are_refused_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    assert main(["study", "--out", str(tmp_path), *argv]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert err.count("\n") == 1


def _other_version(tmp_path: Path) -> Path:
    """A copy of onedemo that says it is another version."""
    copy = tmp_path / "other" / "onedemo"
    shutil.copytree(Path(onedemo.__file__).parent, copy, ignore=shutil.ignore_patterns("__pycache__"))
    init = copy / "__init__.py"
    init.write_text(init.read_text(encoding="utf-8").replace(onedemo.__version__, "0.0.1-other"), encoding="utf-8")
    return copy.parent


def test_a_worker_running_another_onedemo_version_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with LocalCluster(n_workers=0, processes=True, dashboard_address=None) as cluster:  # type: ignore[no-untyped-call]
        env = {**os.environ, "PYTHONPATH": str(_other_version(tmp_path))}
        worker = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", cluster.scheduler_address, "--nthreads", "1"],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            cluster.wait_for_workers(1, timeout=60)
            assert main(["study", "--out", str(tmp_path / "out"), "--scheduler", cluster.scheduler_address]) == 2
        finally:
            worker.terminate()
            worker.wait(timeout=30)
    err = capsys.readouterr().err
    assert f"expected every worker to run onedemo {onedemo.__version__}, found tcp://" in err
    assert "running 0.0.1-other" in err
    assert err.count("\n") == 1
