"""The campaign's last stage: one outcome per problem, built once from its record and the shared work's results.

A problem without a valid plan records the planner's reason and the diagnosed missing skills (and, for a
closed-loop variant, a failed closed-loop run). A problem with a plan records its steps (how many are
non-atomic moves), whether the reference model accepts the plan, and whether the program reached the goal
open loop and, for a closed-loop variant, closed loop; its reason joins the reference model's objection and
the open-loop failure.
"""

from __future__ import annotations

from collections.abc import Mapping

from onedemo.app.campaign.jobs import CheckKey, RunKey, Runs, TaskKey
from onedemo.app.campaign.problems import LearntDomain, Posed, ProblemJob
from onedemo.app.campaign.stages import Work, plan_report
from onedemo.planning.session import PlanAnswer, PlanReport
from onedemo.study.reference import ReferenceCheck
from onedemo.study.results import Outcome


def assemble_outcomes(
    posed: Posed,
    answers: Mapping[TaskKey, PlanAnswer],
    work: Work,
    checked: Mapping[CheckKey, ReferenceCheck],
    ran: Mapping[RunKey, Runs],
) -> tuple[Outcome, ...]:
    """Every problem's outcome, in the campaign's order."""
    return tuple(
        outcome_of(
            problem,
            plan_report(posed, answers, problem),
            posed.domains[problem.domain],
            None if problem.check is None else checked[problem.check],
            None if problem.run is None else ran[problem.run],
        )
        for problem in work.problems
    )


def outcome_of(
    problem: ProblemJob, report: PlanReport, domain: LearntDomain, check: ReferenceCheck | None, runs: Runs | None
) -> Outcome:
    """The outcome of one problem (``check`` and ``runs`` are ``None`` when it has no valid plan)."""
    variant, volunteer, init, goal = problem.variant.name, problem.volunteer, problem.init + 1, problem.goal + 1
    if check is None or runs is None:
        missing = report.diagnosis.missing if report.diagnosis is not None else ()
        return Outcome(
            variant,
            volunteer,
            init,
            goal,
            reason=report.reason,
            missing=tuple(m.words + " — " + m.demonstrate for m in missing),
            executed_closed_loop=False if problem.variant.closed_loop else None,
        )
    steps = report.result.steps
    closed = runs.closed_loop if problem.variant.closed_loop else None
    return Outcome(
        variant,
        volunteer,
        init,
        goal,
        planned=True,
        valid=check.valid,
        executed=runs.open_loop.reached,
        steps=len(steps),
        move_steps=sum(domain.kinds[s.skill].kind == "move" for s in steps),
        reason="; ".join(r for r in ("" if check.valid else check.reason, runs.open_loop.reason) if r),
        failed_step=runs.open_loop.failed_step,
        plan=tuple(s.pddl() for s in steps),
        executed_closed_loop=None if closed is None else closed.reached,
        closed_loop_reason="" if closed is None else closed.reason,
    )
