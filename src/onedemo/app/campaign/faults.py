"""The campaign's fault stage (``onedemo study --faults``): every valid plan of the default method once more, faulted.

For each distinct program of a problem the default method planned validly, one run per fault kind of
:data:`onedemo.sim.faults.FAULT_KINDS`, each with one seeded fault (the seed drawn from the campaign's seed, the
program's place in the sorted keys and the kind, so it does not depend on the workers). A run is
:func:`onedemo.app.simulate.simulate_folder` on the plan folder with ``faults=(kind,)``: monitored, and recovering
by replanning with the domain's skills (the campaign's planner, optimal) from the observed scene.

Each run gives a :class:`onedemo.study.results.FaultOutcome`: whether the fault fired, whether the goal was
reached, whether that was a *false success* — ``goal_reached`` while the final scene, grounded afresh from
``final.json`` alone with no history, does not satisfy the goal, or its cubes read by plain geometry
(:func:`onedemo.study.arrangement.arrangement_of`) are not the goal's arrangement — the steps executed
against the plan's, the steps of the replans (each an optimal plan from its observed scene), the recoveries,
the simulated time from the first deviation to the end and the wall time of replanning, and why a run ended
without the goal.
"""

from __future__ import annotations

import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from onedemo.app.campaign.jobs import CheckKey, RunKey
from onedemo.app.campaign.pool import WorkerPool, run_jobs
from onedemo.app.campaign.problems import Posed
from onedemo.app.campaign.stages import Work
from onedemo.app.plan import render_plan_folder
from onedemo.app.workspace import WorkspaceError
from onedemo.demo.log import read_scene
from onedemo.errors import ProgramError
from onedemo.planning.session import PlanReport
from onedemo.robot.contract import unmet_goal
from onedemo.scene.files import Scene, scene_network
from onedemo.skill.model import Skill
from onedemo.study.arrangement import arrangement_of
from onedemo.study.reference import ReferenceCheck
from onedemo.study.results import FaultOutcome

FAULT_VARIANT = "default"


@dataclass(frozen=True)
class FaultJob:
    """One program to run with one seeded fault.

    Attributes:
        report: The planning report the program is generated from.
        init: The scene the cell starts in.
        goal: The scene to reach.
        skills: Every skill of the domain (a replan may use any of them).
        kind: The fault's kind.
        seed: The fault's seed.
        planner: The planner of the replans.
    """

    report: PlanReport
    init: Scene
    goal: Scene
    skills: tuple[Skill, ...]
    kind: str
    seed: int
    planner: str


def fault_jobs(
    posed: Posed,
    work: Work,
    checked: Mapping[CheckKey, ReferenceCheck],
    seed: int,
    kinds: tuple[str, ...],
    planner: str,
) -> list[FaultJob]:
    """One job per distinct validly planned program of the default method and per fault kind.

    Args:
        posed: The campaign's problems and domains.
        work: The problems with the keys of their work, and the distinct executions.
        checked: The reference checks, by key.
        seed: The campaign's seed.
        kinds: The fault kinds, one run each per program.
        planner: The planner of the replans.
    """
    programs: dict[RunKey, tuple[Skill, ...]] = {}
    for problem in work.problems:
        if problem.variant.name != FAULT_VARIANT or problem.run is None or problem.check is None:
            continue
        if checked[problem.check].valid:
            programs[problem.run] = tuple(posed.domains[problem.domain].skills.values())
    jobs = []
    for index, key in enumerate(sorted(programs)):
        execution = work.executions[key]
        for k, kind in enumerate(kinds):
            fault_seed = int(np.random.SeedSequence([seed, index, k]).generate_state(1)[0])
            jobs.append(
                FaultJob(execution.report, execution.init, execution.goal, programs[key], kind, fault_seed, planner)
            )
    return jobs


def run_faults(jobs: list[FaultJob], pool: WorkerPool) -> tuple[FaultOutcome, ...]:
    """Every faulted run, in the order of the jobs."""
    labels = [f"{job.kind} fault, fault seed {job.seed}" for job in jobs]
    return run_jobs(pool, "faulted runs", execute_faulted, jobs, labels)


def execute_faulted(job: FaultJob) -> FaultOutcome:
    """Writes the plan folder and runs it with the job's fault, monitored and recovering."""
    from onedemo.app.recovery import REPLANNING, RecoveryConfig
    from onedemo.app.simulate import simulate_folder
    from onedemo.robot.executor import ExecutorConfig

    planned = len(job.report.result.steps)
    try:
        files = render_plan_folder(job.report, job.init, job.goal)
    except (ProgramError, WorkspaceError) as err:
        return FaultOutcome(job.kind, job.seed, planned, reason=f"no program: {err.message}")
    recovery = RecoveryConfig(planning=replace(REPLANNING, planner=job.planner))
    with tempfile.TemporaryDirectory(prefix="onedemo-faults-") as tmp:
        for name, text in files.items():
            (Path(tmp) / name).write_text(text, encoding="utf-8")
        try:
            result = simulate_folder(
                tmp,
                job.skills,
                ExecutorConfig(),
                images=False,
                faults=(job.kind,),
                fault_seed=job.seed,
                recovery=recovery,
            )
        except ProgramError as err:
            return FaultOutcome(job.kind, job.seed, planned, reason=f"refused: {err.message}")
        final = read_scene(Path(tmp) / "final.json")
        reached = result.reached  # what final.json says
    fresh = scene_network(final)
    fresh_unmet = unmet_goal(result.goal, fresh)
    wrong_place = arrangement_of(final) != arrangement_of(job.goal)
    # the replans are optimal (A* with LM-cut): each is as long as an optimal plan from its observed scene
    replanned = sum(len(r.replanned) for r in result.recoveries if r.outcome == "replanned")
    after = result.execution.sim_time_s - result.recoveries[0].t_s if result.recoveries else 0.0
    first = result.recoveries[0] if result.recoveries else None
    over = None
    if reached and first is not None and first.optimal_steps is not None:
        # the steps run from the first deviation on, against an optimal plan from the scene observed there
        over = result.execution.completed - (first.step - 1) - first.optimal_steps
    reason = "" if reached else (result.person or result.execution.reason)
    return FaultOutcome(
        job.kind,
        job.seed,
        planned,
        injected=bool(result.injected),
        reached=reached,
        false_success=reached and (bool(fresh_unmet) or wrong_place),
        executed_steps=result.execution.completed,
        replanned_steps=replanned,
        over_optimal=over,
        recoveries=len(result.recoveries),
        no_plan=any(r.outcome == "no plan" for r in result.recoveries),
        detected=result.recoveries[0].fault if result.recoveries else "",
        recovery_sim_s=round(after, 2),
        replan_wall_s=sum(r.recovery_s for r in result.recoveries),
        reason=reason,
        injected_step=result.injected[0].step if result.injected else None,
    )
