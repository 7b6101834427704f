"""The validation campaign of the paper's section 4, run end to end: demonstrate, learn, plan, check, execute.

1. **Demonstrate and learn** (:mod:`onedemo.app.campaign.demonstration`). Each simulated volunteer
   (:mod:`onedemo.study.volunteers`) performs their script in the physics cell; the virtual teacher records a
   noisy 30 Hz log. For every *variant* — the paper's method, the paper's method with automatic segmentation
   at the gripper events, and the ablations of the paper's Table 2 — each log becomes a domain of skills.
2. **Pose** (:mod:`onedemo.app.campaign.problems`). Every arrangement left by a volunteer is an init and a
   goal: N² − N problems, each posed to every domain.
3. **Plan** (:mod:`onedemo.app.campaign.stages`). Planning is :func:`onedemo.planning.session.plan_task`
   (Fast Downward by default, each found plan replayed in onedemo's semantics; a missing plan is diagnosed).
4. **Check.** A found plan is translated into the independent reference model (:mod:`onedemo.study.reference`)
   and validated there.
5. **Execute.** The generated DRL program runs in the physics cell through the restricted interpreter, every
   step's preconditions and effects checked on the live network, and the final network is judged against the
   goal (:func:`onedemo.app.simulate.simulate_folder`, the code of ``onedemo simulate``). Each program runs
   twice: *open loop*, exactly as written (every frame pose predicted at planning time), and *closed loop*,
   each skill's frame poses read from the cell just before the skill runs, as a camera in the loop would
   give them (``ExecutorConfig.live_frames``). Open loop accumulates the small placement errors of every
   step; closed loop shows what remains when perception corrects them.
6. **Fault** (with ``faults``, :mod:`onedemo.app.campaign.faults`): every valid plan of the default method runs
   once more per fault kind with one seeded fault, monitored and recovering by replanning.
7. **Assemble** (:mod:`onedemo.app.campaign.outcomes`): each problem's outcome is built once, from its frozen
   record (:class:`onedemo.app.campaign.problems.ProblemJob`) and the results of the work it shares.

What campaign to run is one :class:`CampaignOptions` (volunteers, variants, faults, and how to plan: a
:class:`onedemo.planning.options.PlanOptions`), what runs its jobs one
:class:`onedemo.app.campaign.pool.EngineOptions`. Plans are optimal (A* with LM-cut) by default: on three cubes
the search costs nothing next to starting the planner, and the shortest program is the one a user wants
executed; ``PlanOptions(optimal=False)`` asks for ``lama-first``.

Planner calls are keyed by their PDDL text and executions by their program and init scene, so identical work
(a domain repeated across volunteers, an ablation that changes no PDDL) is done once
(:mod:`onedemo.app.campaign.jobs`). Unique jobs run on an engine (:mod:`onedemo.app.campaign.pool`): this
process, a process pool of ``jobs`` workers started by ``fork`` or ``spawn``, or a Dask cluster
(``scheduler``, :mod:`onedemo.app.campaign.cluster`) that retries a job whose worker died. Every job is a frozen
value that pickles, seeded from the campaign's seed and its own key, so nothing reaches a worker but its job.
Results are gathered in a fixed order, so a seed gives the same report whatever runs the jobs. A seed sweep
(:mod:`onedemo.app.campaign.sweep`) runs several campaigns on one engine at once.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from onedemo.app.campaign.demonstration import FLIP_COUNTS, demonstrate, demonstrate_volunteers, learn, spurious_flips
from onedemo.app.campaign.faults import fault_jobs, run_faults
from onedemo.app.campaign.outcomes import assemble_outcomes
from onedemo.app.campaign.pool import (
    START_METHODS,
    Engine,
    EngineOptions,
    Progress,
    StartMethod,
    Status,
    WorkerPool,
    process_engine,
    silent,
)
from onedemo.app.campaign.problems import pose_problems
from onedemo.app.campaign.stages import check_plans, classify_plans, execute_programs, plan_problems
from onedemo.frozen import FrozenMap
from onedemo.planning.options import PlanOptions
from onedemo.study.results import STUDY_PLANNING, VARIANTS, CampaignResult, FaultOutcome, Variant
from onedemo.study.volunteers import make_volunteers

__all__ = [
    "START_METHODS",
    "CampaignOptions",
    "EngineOptions",
    "StartMethod",
    "campaign_on",
    "chosen_variants",
    "demonstrate",
    "learn",
    "open_engine",
    "run_campaign",
    "spurious_flips",
]


@dataclass(frozen=True)
class CampaignOptions:
    """What campaign to run: its size, its variants, how to plan, and the fault stage.

    Attributes:
        volunteers: Number of volunteers (N² − N problems).
        variants: Names of the variants to run (all when ``None``).
        planning: How to plan (by default the campaign's planner, optimal, each plan replayed in onedemo's
            semantics: :data:`onedemo.study.results.STUDY_PLANNING`).
        faults: Fault kinds to run every valid plan of the default method with, one seeded fault per run.
    """

    volunteers: int = 8
    variants: tuple[str, ...] | None = None
    planning: PlanOptions = STUDY_PLANNING
    faults: tuple[str, ...] = ()


@contextmanager
def open_engine(options: EngineOptions = EngineOptions(), status: Status | None = None) -> Iterator[Engine]:
    """The engine the jobs run on: this process, a process pool, or (``options.scheduler``) a Dask cluster.

    Args:
        options: The pool's size and start method, or the cluster's scheduler.
        status: Told of the workers and the retries on a cluster.

    Raises:
        ValueError: ``options.start_method`` is not one of :data:`onedemo.app.campaign.pool.START_METHODS`.
        InputError: ``options.scheduler`` is malformed, unreachable, or its workers run another onedemo version.
    """
    if options.scheduler is None:
        with process_engine(options.jobs, options.start_method) as engine:
            yield engine
        return
    from onedemo.app.campaign.cluster import dask_engine

    with dask_engine(options.scheduler, status) as cluster:
        yield cluster


def chosen_variants(variants: Iterable[str] | None) -> tuple[Variant, ...]:
    """The variants of :data:`onedemo.study.results.VARIANTS` named (all when ``None``), in their order."""
    wanted = None if variants is None else set(variants)
    return tuple(v for v in VARIANTS if wanted is None or v.name in wanted)


def run_campaign(
    seed: int,
    folder: Path,
    options: CampaignOptions = CampaignOptions(),
    engine: Engine | EngineOptions = EngineOptions(),
    progress: Progress | None = None,
    status: Status | None = None,
) -> CampaignResult:
    """Runs the whole campaign.

    Args:
        seed: Seed of everything random (volunteers, arrangements, human variation, camera noise).
        folder: Where logs go.
        options: The campaign: volunteers, variants, planning, faults.
        engine: An engine already open (from :func:`open_engine`), or what to open one on.
        progress: ``progress(stage, total)`` returns a callable ticked once per finished job.
        status: Told of the workers and the retries on a cluster opened here.

    Returns:
        The result (``seconds`` holds the wall time of each stage, ``retried`` the jobs run again).

    Raises:
        ValueError: The start method is not one of :data:`onedemo.app.campaign.pool.START_METHODS`.
        InputError: The scheduler is malformed, unreachable, or its workers run another onedemo version.
        JobError: A job failed on every try on the cluster.
    """
    if isinstance(engine, EngineOptions):
        with open_engine(engine, status) as opened:
            return run_campaign(seed, folder, options, opened, progress)
    pool = WorkerPool(engine, progress or silent)
    result = campaign_on(pool, seed, folder, options)
    return replace(result, retried=FrozenMap(sorted(engine.retried().items())))


def campaign_on(pool: WorkerPool, seed: int, folder: Path, options: CampaignOptions) -> CampaignResult:
    """The campaign of one seed, its jobs on ``pool`` (the arguments are :func:`run_campaign`'s)."""
    clock = _Clock()
    chosen = chosen_variants(options.variants)
    volunteers = make_volunteers(options.volunteers, np.random.default_rng(seed))
    demonstrated = demonstrate_volunteers(volunteers, folder, seed, chosen, pool)
    clock.lap("demonstrating, learning")
    posed = pose_problems(volunteers, demonstrated, chosen)
    clock.lap("posing problems")
    answers = plan_problems(posed, pool, options.planning)
    clock.lap("planning")
    work = classify_plans(posed, answers)
    clock.lap("classifying plans")
    checked = check_plans(work, pool)
    clock.lap("checking plans")
    ran = execute_programs(work, pool)
    clock.lap("executing in physics")
    faulted: tuple[FaultOutcome, ...] = ()
    if options.faults:
        faulted = run_faults(fault_jobs(posed, work, checked, seed, options.faults, options.planning.planner), pool)
        clock.lap("faulted runs")
    counts = {
        "planner_calls": len(answers),
        "reference_checks": len(checked),
        "executions": len(ran) + sum(job.closed_loop for job in work.executions.values()),
    }
    return CampaignResult(
        volunteers=tuple(volunteers),
        demonstrations=tuple(d.demonstration for d in demonstrated),
        skills=FrozenMap(
            ((v.name, d.demonstration.volunteer.index), d.skills[v.name]) for d in demonstrated for v in chosen
        ),
        outcomes=assemble_outcomes(posed, answers, work, checked, ran),
        flips=FrozenMap((key, sum(d.flips[key] for d in demonstrated)) for key in FLIP_COUNTS),
        variants=chosen,
        counts=FrozenMap(counts),
        seconds=FrozenMap(clock.seconds),
        planning=options.planning,
        faults=faulted,
        engine=pool.engine.name,
    )


class _Clock:
    """Wall time per stage."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}
        self._last = time.perf_counter()

    def lap(self, stage: str) -> None:
        now = time.perf_counter()
        self.seconds[stage] = round(now - self._last, 2)
        self._last = now
