"""A seed sweep (``onedemo study --seeds A-B``): one campaign per seed, all of them on one engine at once.

Every seed's campaign (:func:`onedemo.app.campaign.campaign_on`) runs in a thread of its own over the same engine,
so the jobs of every seed are in the engine's queue together and a cluster stays busy while one seed poses its
problems or assembles its outcomes; in this process (``jobs=1``) the seeds run one after the other. A seed's
jobs carry ``seed S`` in their labels, and its campaign is exactly the one ``--seed S`` runs: the same volunteers,
jobs and results, so its report is the same bytes. The seeds' logs go under ``folder_of(seed)``.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_EXCEPTION, ThreadPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path

from onedemo.app.campaign import CampaignOptions, campaign_on, open_engine
from onedemo.app.campaign.pool import Engine, EngineOptions, InProcess, Progress, Status, WorkerPool, silent
from onedemo.errors import InputError
from onedemo.frozen import FrozenMap
from onedemo.study.results import CampaignResult

MAX_SEEDS = 1000
_RANGE = re.compile(r"^(\d+)-(\d+)$")


def check_seeds(text: str) -> tuple[int, ...]:
    """The seeds of ``FIRST-LAST``: at least two, at most :data:`MAX_SEEDS`, FIRST < LAST.

    Raises:
        InputError: ``text`` breaks the rule.
    """
    found = _RANGE.match(text.strip())
    if found is not None:
        first, last = int(found.group(1)), int(found.group(2))
        if first < last and last - first < MAX_SEEDS:
            return tuple(range(first, last + 1))
    raise InputError(
        "--seeds",
        0,
        f"expected FIRST-LAST with 0 ≤ FIRST < LAST and at most {MAX_SEEDS} seeds (e.g. 0-19: a confidence "
        f"interval needs two seeds or more), found {text!r}",
    )


@dataclass(frozen=True)
class SweepResult:
    """Every seed's campaign.

    Attributes:
        results: Seed → the campaign's result, in seed order.
        engine: What ran the jobs.
        retried: Stage → jobs run again after a worker died or the job raised, over every seed.
    """

    results: FrozenMap[int, CampaignResult]
    engine: str
    retried: FrozenMap[str, int]


def _together(one: Callable[[int], CampaignResult], order: Sequence[int]) -> list[CampaignResult]:
    """Every seed's campaign in a thread of its own, so that all their jobs are queued on the engine at once.

    Raises:
        JobError: The first failure of any seed (the other seeds are abandoned).
    """
    threads = ThreadPoolExecutor(max_workers=len(order), thread_name_prefix="onedemo-seed")
    try:
        futures = [threads.submit(one, seed) for seed in order]
        wait(futures, return_when=FIRST_EXCEPTION)
        for future in futures:
            error = future.exception() if future.done() else None
            if error is not None:
                raise error
        return [future.result() for future in futures]
    finally:
        threads.shutdown(wait=False, cancel_futures=True)


def run_sweep(
    seeds: Iterable[int],
    folder_of: Callable[[int], Path],
    options: CampaignOptions = CampaignOptions(),
    engine: Engine | EngineOptions = EngineOptions(),
    progress: Progress | None = None,
    status: Status | None = None,
) -> SweepResult:
    """Runs one campaign per seed, together, on one engine (the other arguments are ``run_campaign``'s).

    Args:
        seeds: The seeds.
        folder_of: Where a seed's logs go.
        options: Every seed's campaign: volunteers, variants, planning, faults.
        engine: An engine already open, or what to open one on.
        progress: ``progress(stage, total)`` returns a callable ticked once per finished job (of any seed).
        status: Told of the workers and the retries on a cluster opened here.

    Raises:
        JobError: A job failed on every try on the cluster (the other seeds are abandoned).
    """
    if isinstance(engine, EngineOptions):
        with open_engine(engine, status) as opened:
            return run_sweep(seeds, folder_of, options, opened, progress)
    order = sorted(set(seeds))
    on = engine

    def one(seed: int) -> CampaignResult:
        pool = WorkerPool(on, progress or silent, f"seed {seed}")
        return campaign_on(pool, seed, folder_of(seed), options)

    results = [one(seed) for seed in order] if isinstance(engine, InProcess) else _together(one, order)
    return SweepResult(
        FrozenMap(zip(order, results, strict=True)), engine.name, FrozenMap(sorted(engine.retried().items()))
    )
