"""The task panel: plan from the cell as it is to a goal, and run the plan in the live cell with every check.

:func:`plan_goal` grounds the cell's current scene and the goal (PDDL facts, a goal scene, or both) and plans with
the library's skills through :func:`onedemo.planning.session.plan_scenes` (a goal that can never hold is answered
``invalid_goal`` before any planner runs; no plan comes with the missing-skill diagnosis; a plan the cell's arm
cannot run is answered ``unreachable``, its reason naming the step, the skill, the object and the limit, by
:func:`onedemo.app.plan.arm_checked`), then writes the plan folder exactly as ``onedemo plan`` does
(:func:`onedemo.app.plan.write_plan_folder`: ``program.drl``, ``program.script``, ``plan.json``, …).
:func:`plan_doc` tells the plan in words.

:func:`run_plan` executes the folder's ``program.drl`` on the live cell through ``onedemo simulate``'s own
:func:`onedemo.app.simulate.execute_folder`: before and after each step the live network is grounded and the step's
preconditions and effects checked, and the goal is judged as ``onedemo simulate`` judges it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from onedemo.app.plan import CellFile, plan_library_into_folder, step_words
from onedemo.app.simulate import execute_folder
from onedemo.errors import InputError, error_line
from onedemo.jsonfile import JsonObject
from onedemo.library import load_library
from onedemo.pendant.refused import PendantError, page_words
from onedemo.planning.options import PlanOptions
from onedemo.planning.session import PlanReport
from onedemo.planning.task import Step
from onedemo.robot.executor import StepReport
from onedemo.scene.files import Scene, scene_json
from onedemo.scene.predicates import PredicateSet
from onedemo.sim.cell import Cell


@dataclass
class PlannedTask:
    """The plan the pendant holds: its report, the request it answered (init, goal), its folder, whether it ran.

    Not an answer of its own: the answer is ``report`` (:class:`onedemo.planning.session.PlanReport`); this is the
    pendant's state around it, kept to run the plan or to plan the same goal again from where the cell is now.
    """

    report: PlanReport
    init: Scene
    goal: Scene | None
    goal_facts: str | None
    folder: Path
    ran: bool = False


def plan_goal(
    library: Path,
    folder: Path,
    init: Scene,
    goal: Scene | None,
    goal_facts: str | None,
    options: PlanOptions,
    cell: CellFile | None = None,
) -> PlannedTask:
    """Plans from ``init`` to the goal with the library's skills and writes the plan folder.

    Raises:
        PendantError: No goal, a goal naming nodes the cell does not have, or bad goal facts (422).
    """
    if goal_facts is None and goal is None:
        raise PendantError("plan: expected goal_facts or goal_scene, found neither", 422)
    lib = load_library(library, must_exist=False)
    try:
        planned = plan_library_into_folder(lib, init, goal, goal_facts, folder, options, cell=cell)
    except InputError as err:
        raise PendantError(error_line(err), 422) from err
    return PlannedTask(planned.report, init, goal, goal_facts, folder)


def plan_doc(plan: PlannedTask) -> JsonObject:
    """``POST /api/plan``'s answer: status, steps, reason, and the plan in words or the diagnosis."""
    report = plan.report
    by_name = {s.name: s for s in report.assembly.skills}
    steps = report.result.steps if report.is_solved else ()
    files = sorted(p.name for p in plan.folder.iterdir() if p.is_file()) if plan.folder.is_dir() else []
    return {
        "status": report.status,
        "steps": [{"skill": s.skill, "args": list(s.original_args)} for s in steps],
        "reason": page_words(report.reason),
        "words": [step_words(s, by_name[s.skill]) for s in steps if s.skill in by_name],
        "diagnosis": [page_words(line) for line in report.diagnosis.lines()] if report.diagnosis is not None else [],
        "goal": [g.pddl() for g in report.task.problem.goal],
        "downloads": files,
    }


def run_plan(plan: PlannedTask, cell: Cell, library: Path, predicates: PredicateSet, replanned: bool) -> JsonObject:
    """Executes the plan folder's program on ``cell`` with every check and judges the goal; ``/api/run``'s answer.

    The run is ``onedemo simulate``'s own (:func:`onedemo.app.simulate.execute_folder`), on the live cell.

    Raises:
        PendantError: The folder's program or plan is unreadable (422).
    """
    lib = load_library(library, must_exist=False)
    try:
        result = execute_folder(plan.folder, cell, lib.skills, predicates=predicates)
    except InputError as err:
        raise PendantError(error_line(err), 422) from err
    report = result.execution
    return {
        "goal_reached": result.reached,
        "status": report.status.value,
        "reason": report.reason,
        "unmet": list(result.unmet),
        "replanned": replanned,
        "steps": [_step_doc(s, plan.report.result.steps) for s in report.steps],
        "final": scene_json(report.final),
    }


def _step_doc(step: StepReport, planned: Sequence[Step]) -> JsonObject:
    """One executed step as the page shows it: the plan's step, how it ended, the facts that failed."""
    known = 0 < step.index <= len(planned)
    return {
        "skill": planned[step.index - 1].skill if known else step.step,
        "args": list(planned[step.index - 1].original_args) if known else [],
        "step": step.step,
        "status": step.status.value,
        "failed": [str(f) for f in step.failed],
    }
