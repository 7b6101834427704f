"""The study's scaling: the same ``--quick`` campaign on 1, 2 and 4 workers, process pool and Dask ``local:N``.

Each run is ``run_campaign`` on 3 volunteers and the quick variants (seed 0) in a fresh interpreter, as a person
runs ``onedemo study --jobs N`` or ``--scheduler local:N`` from a shell: the process pool of ``--jobs N``
(``jobs=1`` runs in that process) or a Dask ``LocalCluster`` of N single-threaded workers. A fresh interpreter
per run matters: a pool forked from a process that has already run a campaign inherits its warm caches (parsed
problems, imported modules), and a cluster whose scheduler shares a process with an earlier campaign's heap
waits on that heap's garbage collections, so runs in one process would favour whichever engine runs later.

The machine's speed varies from run to run (on this project's two-core virtual machine one campaign on one
worker takes 24 to 50 s with the same work), by more than the 10 % to be measured. So every configuration is run
``--repeat`` times, interleaved (pool and Dask alternate at each worker count, and the order flips every other
round), and the table gives the median wall time, the range, and:

- the speed-up of the median against the pool's one worker (the reference, measured in the same run);
- Dask against the pool at the same number of workers: the median over the rounds of the ratio of the two runs
  of a round, which ran one after the other and so met nearly the same machine;
- the engine's own cost, measured directly and so much less at the mercy of the machine: every job is timed on
  its worker, and the cost is the workers' time outside jobs (``workers × wall − Σ job time``) over the time in
  jobs, the median over the rounds. It is what the engine adds (handing jobs out, moving them and their
  results, waiting for the last worker at the end of a stage); the jobs' own time is the campaign's;
- the time in jobs against one worker's (the same jobs, so 1.00× when the cores are free): how much the jobs
  themselves slowed down with more workers running at once. Above 1.00× at no more workers than cores, the
  machine did not give every worker a core of its own (another tenant of the host, shared caches), which takes
  from the speed-up whatever the engine.

Every run's report must be the same bytes as the first: a run that differs is marked in the table, the reports
are kept in a folder that is printed (for a diff), and the benchmark exits non-zero at the end.

Run: ``.venv/bin/python bench/bench_study_scaling.py [--workers 1,2,4] [--repeat 3] [--volunteers 3]`` (about
two minutes a round for each worker count on two cores; needs ``onedemo[cluster]``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from onedemo.app.campaign import CampaignOptions, EngineOptions, open_engine, run_campaign
from onedemo.jsonfile import dumps
from onedemo.study.report_data import build_report
from onedemo.study.results import QUICK_VARIANTS


@dataclass(frozen=True)
class Timed:
    """A job's function that also returns how long the job took on its worker (pickles by reference)."""

    fn: Callable[[Any], Any]

    def __call__(self, job: Any) -> tuple[Any, float]:
        start = time.perf_counter()
        result = self.fn(job)
        return result, time.perf_counter() - start


def one_run(scheduler: str | None, workers: int, volunteers: int, out: Path) -> None:
    """Runs one campaign here and writes its timings and report to ``out`` (a JSON file)."""
    in_jobs = 0.0
    started = time.perf_counter()
    with open_engine(EngineOptions(workers, "fork", scheduler)) as engine:
        opened = time.perf_counter()
        inner = engine.map

        def timed(
            stage: str, fn: Callable[[Any], Any], jobs: Sequence[Any], labels: Sequence[str], tick: Callable[[], None]
        ) -> tuple[Any, ...]:
            nonlocal in_jobs
            ran = inner(stage, Timed(fn), jobs, labels, tick)
            in_jobs += sum(seconds for _, seconds in ran)
            return tuple(result for result, _ in ran)

        engine.map = timed  # type: ignore[method-assign]
        with tempfile.TemporaryDirectory(prefix="bench-scaling-") as tmp:
            result = run_campaign(0, Path(tmp), CampaignOptions(volunteers, QUICK_VARIANTS), engine)
        done = time.perf_counter()
    figures = {"start": opened - started, "wall": done - opened, "in_jobs": in_jobs}
    out.write_text(json.dumps({**figures, "report": dumps(build_report(result))}), encoding="utf-8")


@dataclass(frozen=True)
class Run:
    """One campaign's figures."""

    engine: str
    workers: int
    round: int
    wall: float
    in_jobs: float
    same: bool

    @property
    def cost(self) -> float:
        """The workers' time outside jobs over their time in jobs."""
        return (self.workers * self.wall - self.in_jobs) / self.in_jobs


def launch(engine: str, workers: int, volunteers: int, folder: Path, round_: int) -> tuple[Run, str]:
    """Runs one campaign in a fresh interpreter; its figures and its report."""
    out = folder / f"{engine}{workers}-{round_}.json"
    command = [sys.executable, __file__, "--one", engine, str(workers), "--volunteers", str(volunteers)]
    subprocess.run([*command, "--out", str(out)], check=True)
    found = json.loads(out.read_text(encoding="utf-8"))
    out.unlink()
    return Run(engine, workers, round_, found["wall"], found["in_jobs"], True), found["report"]


def rounds(counts: Sequence[int], repeat: int, volunteers: int, kept: Path) -> list[Run]:
    """Every configuration ``repeat`` times, interleaved; each report compared with the first."""
    runs: list[Run] = []
    reference: str | None = None
    with tempfile.TemporaryDirectory(prefix="bench-scaling-") as tmp:
        for round_ in range(repeat):
            for workers in counts:
                order = ("pool", "dask") if round_ % 2 == 0 else ("dask", "pool")
                for engine in order:
                    run, report = launch(engine, workers, volunteers, Path(tmp), round_)
                    (kept / f"{engine}{workers}-{round_}.json").write_text(report, encoding="utf-8")
                    reference = reference or report
                    if report != reference:
                        run = replace(run, same=False)
                        print(f"{engine} on {workers} workers gave another report than the first run", flush=True)
                    runs.append(run)
                    print(
                        f"round {round_ + 1}/{repeat}: {engine} {workers} workers: {run.wall:.1f} s, "
                        f"engine's cost {100 * run.cost:.1f} %",
                        file=sys.stderr,
                        flush=True,
                    )
    return runs


def paired(runs: Sequence[Run], workers: int) -> float:
    """The median over the rounds of Dask's wall time over the pool's, at ``workers`` workers."""
    wall = {(r.engine, r.round): r.wall for r in runs if r.workers == workers}
    rounds_ = sorted({r.round for r in runs})
    return statistics.median(wall[("dask", k)] / wall[("pool", k)] for k in rounds_)


def slowed(runs: Sequence[Run], engine: str, workers: int, base: int) -> float:
    """The median over the rounds of the time in jobs at ``workers`` workers over that at ``base`` workers."""
    in_jobs = {(r.workers, r.round): r.in_jobs for r in runs if r.engine == engine}
    rounds_ = sorted({r.round for r in runs})
    return statistics.median(in_jobs[(workers, k)] / in_jobs[(base, k)] for k in rounds_)


def table(runs: Sequence[Run], counts: Sequence[int], repeat: int, volunteers: int) -> None:
    """Prints the Markdown table of the medians."""
    wall = {
        (e, w): statistics.median(r.wall for r in runs if (r.engine, r.workers) == (e, w))
        for e in ("pool", "dask")
        for w in counts
    }
    base = wall[("pool", counts[0])]
    cores = len(os.sched_getaffinity(0))
    print(
        f"\n--quick campaign ({volunteers} volunteers, {len(QUICK_VARIANTS)} variants), {cores} cores, "
        f"median of {repeat} runs each, every run in a fresh interpreter"
    )
    print(
        "| engine | workers | wall time (s), median (range) | speed-up vs 1 worker (pool) "
        "| Dask vs pool, same workers | engine's cost | time in jobs vs 1 worker |"
    )
    print("|---|---|---|---|---|---|---|")
    for workers in counts:
        for engine in ("pool", "dask"):
            mine = [r for r in runs if (r.engine, r.workers) == (engine, workers)]
            walls = [r.wall for r in mine]
            name = f"--jobs {workers}" if engine == "pool" else f"--scheduler local:{workers}"
            versus = "—" if engine == "pool" else f"{100 * (paired(runs, workers) - 1):+.0f} %"
            same = "" if all(r.same for r in mine) else " (another report!)"
            cost = 100 * statistics.median(r.cost for r in mine)
            print(
                f"| {name} | {workers} | {wall[(engine, workers)]:.1f} ({min(walls):.1f}–{max(walls):.1f}){same} "
                f"| {base / wall[(engine, workers)]:.2f}× | {versus} | {cost:.1f} % "
                f"| {slowed(runs, engine, workers, counts[0]):.2f}× |"
            )


def main() -> None:
    """Prints the table (or, with ``--one``, runs one campaign for it)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", default="1,2,4", help="worker counts, comma-separated")
    parser.add_argument("--repeat", type=int, default=3, help="runs of every configuration")
    parser.add_argument("--volunteers", type=int, default=3)
    parser.add_argument("--one", nargs=2, metavar=("ENGINE", "WORKERS"), help=argparse.SUPPRESS)
    parser.add_argument("--out", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.volunteers < 2:
        parser.error(f"--volunteers: expected at least 2 volunteers (as onedemo study), found {args.volunteers}")
    if args.one:
        engine, workers = args.one[0], int(args.one[1])
        one_run(f"local:{workers}" if engine == "dask" else None, workers, args.volunteers, args.out)
        return
    counts = [int(w) for w in args.workers.split(",")]
    kept = Path(tempfile.mkdtemp(prefix="bench-scaling-reports-"))
    runs = rounds(counts, args.repeat, args.volunteers, kept)
    table(runs, counts, args.repeat, args.volunteers)
    print(f"every run's report.json is in {kept}")
    differing = [r for r in runs if not r.same]
    if differing:
        raise SystemExit(f"{len(differing)} runs gave another report than the first")


if __name__ == "__main__":
    main()
