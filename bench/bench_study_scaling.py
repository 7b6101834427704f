"""The study's scaling: the same ``--quick`` campaign on 1, 2 and 4 workers, process pool and Dask ``local:N``.

Each run is ``run_campaign`` on 3 volunteers and the quick variants (seed 0) on an engine opened beforehand, so
the wall time is the campaign's and the engine's start is reported apart: the process pool of ``--jobs N``
(``jobs=1`` runs in this process) and a Dask ``LocalCluster`` of N single-threaded workers (``--scheduler
local:N``). The runs alternate pool and Dask at each worker count, so a change in the machine's load falls on
both. The table gives each run's wall time, its speed-up against the pool's one worker (the reference, in the
same run), and Dask's overhead against the pool at the same number of workers. Every run's report must be the
same bytes as the reference's: a run that differs is marked in the table, both reports are kept in a folder that
is printed (for a diff), and the benchmark exits non-zero at the end.

Run: ``.venv/bin/python bench/bench_study_scaling.py [--workers 1,2,4] [--volunteers 3]`` (a few minutes per
worker count on two cores; needs ``onedemo[cluster]``).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from onedemo.app.campaign import CampaignOptions, EngineOptions, open_engine, run_campaign
from onedemo.jsonfile import dumps
from onedemo.study.report_data import build_report
from onedemo.study.results import QUICK_VARIANTS


def timed(scheduler: str | None, workers: int, volunteers: int, folder: Path) -> tuple[float, float, str]:
    """Engine start (s), the campaign's wall time (s) and its report's JSON."""
    start = time.perf_counter()
    with open_engine(EngineOptions(workers, "fork", scheduler)) as engine:
        opened = time.perf_counter()
        result = run_campaign(0, folder, CampaignOptions(volunteers, QUICK_VARIANTS), engine)
        done = time.perf_counter()
    return opened - start, done - opened, dumps(build_report(result))


def main() -> None:
    """Prints the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", default="1,2,4", help="worker counts, comma-separated")
    parser.add_argument("--volunteers", type=int, default=3)
    args = parser.parse_args()
    counts = [int(w) for w in args.workers.split(",")]
    rows: list[tuple[str, int, float, float]] = []
    reference: str | None = None
    differing: set[tuple[str, int]] = set()
    kept = Path(tempfile.mkdtemp(prefix="bench-scaling-reports-"))
    with tempfile.TemporaryDirectory(prefix="bench-scaling-") as tmp:
        for workers in counts:
            for name, scheduler in (("pool", None), ("dask", f"local:{workers}")):
                started, wall, report = timed(scheduler, workers, args.volunteers, Path(tmp) / f"{name}{workers}")
                (kept / f"{name}{workers}.json").write_text(report, encoding="utf-8")
                reference = reference or report
                if report != reference:
                    differing.add((name, workers))
                    print(f"{name} on {workers} workers gave another report than the first run", flush=True)
                rows.append((name, workers, started, wall))
                print(f"{name} {workers} workers: {wall:.1f} s (engine started in {started:.1f} s)", flush=True)
    base = next(wall for name, workers, _, wall in rows if name == "pool" and workers == counts[0])
    pool = {workers: wall for name, workers, _, wall in rows if name == "pool"}
    cores = len(os.sched_getaffinity(0))
    print(f"\n--quick campaign ({args.volunteers} volunteers, {len(QUICK_VARIANTS)} variants), {cores} cores")
    print("| engine | workers | wall time (s) | speed-up vs 1 worker (pool) | Dask vs pool, same workers |")
    print("|---|---|---|---|---|")
    for name, workers, _, wall in rows:
        engine = f"--jobs {workers}" if name == "pool" else f"--scheduler local:{workers}"
        overhead = "—" if name == "pool" else f"{100 * (wall / pool[workers] - 1):+.0f} %"
        same = "" if (name, workers) not in differing else " (another report!)"
        print(f"| {engine} | {workers} | {wall:.1f}{same} | {base / wall:.2f}× | {overhead} |")
    print(f"every run's report.json is in {kept}")
    if differing:
        raise SystemExit(f"{len(differing)} runs gave another report than the first")


if __name__ == "__main__":
    main()
