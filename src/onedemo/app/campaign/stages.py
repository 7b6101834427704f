"""The campaign's shared work, stage by stage: plan, classify the plans, check them, execute them.

Each stage takes frozen values and returns frozen values, and runs its distinct jobs in the worker pool in a
fixed order (sorted keys), so the results do not depend on how the work is scheduled.

1. **Plan** (:func:`plan_problems`): one planner call per distinct task text, with
   :func:`onedemo.planning.session.plan_task` (each found plan replayed in onedemo's semantics; a missing one
   diagnosed).
2. **Classify** (:func:`classify_plans`): every problem with a valid plan gets the key of its reference check
   and of its execution, and the distinct checks and executions are collected; an execution runs closed loop
   too when a closed-loop variant needs it.
3. **Check** (:func:`check_plans`): each distinct plan is translated into the reference model of
   :mod:`onedemo.study.reference` and validated there.
4. **Execute** (:func:`execute_programs`): each distinct program runs in the physics cell, open loop and, when
   asked, closed loop.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

from onedemo.app.campaign.jobs import (
    CheckJob,
    CheckKey,
    ExecutionJob,
    PlanJob,
    RunKey,
    Runs,
    TaskKey,
    check,
    execute,
    plan,
)
from onedemo.app.campaign.pool import WorkerPool, run_jobs
from onedemo.app.campaign.problems import LearntDomain, Posed, ProblemJob
from onedemo.frozen import FrozenMap
from onedemo.planning.options import PlanOptions
from onedemo.planning.session import PlanAnswer, PlanReport
from onedemo.skill.model import Skill
from onedemo.study.reference import ReferenceCheck


@dataclass(frozen=True)
class Work:
    """The problems with the keys of their work, and the distinct checks and executions.

    Attributes:
        problems: Every problem, in the campaign's order, with its check and run keys when it has a plan.
        checks: The distinct reference checks.
        executions: The distinct executions.
    """

    problems: tuple[ProblemJob, ...]
    checks: FrozenMap[CheckKey, CheckJob]
    executions: FrozenMap[RunKey, ExecutionJob]


def problem_label(problem: ProblemJob) -> str:
    """What a job serves, for people: the first problem that needs it."""
    return (
        f"{problem.variant.name} domain of volunteer {problem.volunteer}, "
        f"arrangement {problem.init + 1} to {problem.goal + 1}"
    )


def _labels(
    problems: Sequence[ProblemJob], keys: Sequence[object], key_of: Callable[[ProblemJob], object]
) -> list[str]:
    """Each key's label: the first problem whose ``key_of`` it is."""
    first: dict[object, str] = {}
    for problem in problems:
        first.setdefault(key_of(problem), problem_label(problem))
    return [first[key] for key in keys]


def plan_problems(posed: Posed, pool: WorkerPool, options: PlanOptions) -> FrozenMap[TaskKey, PlanAnswer]:
    """One planner call per distinct task."""
    keys = sorted(posed.tasks)
    jobs = [PlanJob(posed.tasks[k], options) for k in keys]
    answers = run_jobs(pool, "planning", plan, jobs, _labels(posed.problems, keys, lambda p: p.task))
    return FrozenMap(zip(keys, answers, strict=True))


def plan_report(posed: Posed, answers: Mapping[TaskKey, PlanAnswer], problem: ProblemJob) -> PlanReport:
    """The planning report of one problem: its task's answer in its domain and init scene."""
    return PlanReport.of(
        answers[problem.task],
        posed.tasks[problem.task],
        posed.domains[problem.domain].assembly,
        posed.networks[problem.init],
    )


def classify_plans(posed: Posed, answers: Mapping[TaskKey, PlanAnswer]) -> Work:
    """Keys every planned problem's check and execution, collecting the distinct ones."""
    problems = []
    checks: dict[CheckKey, CheckJob] = {}
    runs: dict[RunKey, tuple[PlanReport, tuple[Skill, ...]]] = {}
    closed_loop: set[RunKey] = set()
    for problem in posed.problems:
        report = plan_report(posed, answers, problem)
        if not report.is_solved:
            problems.append(problem)
            continue
        domain = posed.domains[problem.domain]
        check_key, check_job = _check_of(posed, problem, report, domain)
        checks.setdefault(check_key, check_job)
        used = sorted({s.skill for s in report.result.steps})
        # the program is a function of the task (hence the plan), the two scenes and the used skills' records
        run_key = (problem.task, problem.init, problem.goal, tuple(domain.records[name] for name in used))
        runs.setdefault(run_key, (report, tuple(domain.skills[name] for name in used)))
        if problem.variant.closed_loop:
            closed_loop.add(run_key)
        problems.append(replace(problem, check=check_key, run=run_key))
    executions = {
        key: ExecutionJob(report, posed.scenes[key[1]], posed.scenes[key[2]], skills, key in closed_loop)
        for key, (report, skills) in runs.items()
    }
    return Work(tuple(problems), FrozenMap(checks), FrozenMap(executions))


def _check_of(posed: Posed, problem: ProblemJob, report: PlanReport, domain: LearntDomain) -> tuple[CheckKey, CheckJob]:
    """The key of a plan's reference check (the plan and what its steps do there) and the check."""
    steps = report.result.steps
    key = (
        tuple(s.pddl() for s in steps),
        tuple(domain.kinds[s.skill].actions for s in steps),
        problem.init,
        problem.goal,
    )
    job = CheckJob(
        tuple((domain.skills[s.skill], s.original_args) for s in steps),
        posed.arrangements[problem.init],
        posed.arrangements[problem.goal],
    )
    return key, job


def check_plans(work: Work, pool: WorkerPool) -> FrozenMap[CheckKey, ReferenceCheck]:
    """Every distinct plan checked in the reference model."""
    keys = sorted(work.checks, key=repr)
    labels = _labels(work.problems, keys, lambda p: p.check)
    checked = run_jobs(pool, "checking plans", check, [work.checks[k] for k in keys], labels)
    return FrozenMap(zip(keys, checked, strict=True))


def execute_programs(work: Work, pool: WorkerPool) -> FrozenMap[RunKey, Runs]:
    """Every distinct program run in the physics cell."""
    keys = sorted(work.executions)
    labels = _labels(work.problems, keys, lambda p: p.run)
    ran = run_jobs(pool, "executing in physics", execute, [work.executions[k] for k in keys], labels)
    return FrozenMap(zip(keys, ran, strict=True))
