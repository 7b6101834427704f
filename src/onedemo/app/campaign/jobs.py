"""The campaign's shared units of work, as frozen values that pickle, and the worker functions run on them.

Many problems need the same work: a domain repeated across volunteers, an ablation that changes no PDDL, or
two domains whose plans coincide. Each kind of work is therefore keyed by what determines its result, and done
once per key:

- a planner call (:class:`PlanJob`) by its domain and problem text (:data:`TaskKey`);
- a check in the reference model (:class:`CheckJob`) by the plan, what its skills do in reference terms, and
  the init and goal arrangements (:data:`CheckKey`);
- an execution in physics (:class:`ExecutionJob`) by the task, the init and goal scenes and the JSON records
  of the skills the plan uses, from which the program is generated (:data:`RunKey`).

:func:`plan`, :func:`check` and :func:`execute` are what a worker runs; each takes one job and returns data.
An execution writes the plan folder of ``onedemo plan`` into a temporary directory and runs it with
:func:`onedemo.app.simulate.simulate_folder`, open loop and, when a closed-loop variant needs it, closed loop.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

from onedemo.app.plan import render_plan_folder
from onedemo.app.workspace import WorkspaceError
from onedemo.errors import ProgramError
from onedemo.planning.options import PlanOptions
from onedemo.planning.session import PlanAnswer, PlanReport, plan_task
from onedemo.planning.task import PlanningTask
from onedemo.scene.files import Scene
from onedemo.skill.model import Skill
from onedemo.study.arrangement import Arrangement
from onedemo.study.reference import ReferenceCheck, check_plan

TaskKey = tuple[str, str]
"""The domain and problem PDDL of a planner call."""
ReferenceActions = tuple[tuple[str, tuple[str, ...]], ...]
CheckKey = tuple[tuple[str, ...], tuple[ReferenceActions, ...], int, int]
"""The plan's steps in PDDL, each step's reference actions, the init and goal indices."""
RunKey = tuple[TaskKey, int, int, tuple[str, ...]]
"""The task, the init and goal indices, the JSON records of the plan's skills (sorted by name)."""


@dataclass(frozen=True)
class PlanJob:
    """One planner call: the task and how to plan it."""

    task: PlanningTask
    options: PlanOptions


@dataclass(frozen=True)
class CheckJob:
    """One plan to check in the reference model: its steps (skills with original object names) and scenes."""

    steps: tuple[tuple[Skill, tuple[str, ...]], ...]
    init: Arrangement
    goal: Arrangement


@dataclass(frozen=True)
class ExecutionJob:
    """One program to run in physics.

    Attributes:
        report: The planning report the program is generated from.
        init: The scene the cell starts in.
        goal: The scene to reach.
        skills: The records of the plan's skills.
        closed_loop: Also run closed loop (frames re-measured before each skill).
    """

    report: PlanReport
    init: Scene
    goal: Scene
    skills: tuple[Skill, ...]
    closed_loop: bool


@dataclass(frozen=True)
class Run:
    """One execution: goal reached, why not, the step that failed."""

    reached: bool
    reason: str = ""
    failed_step: int | None = None


@dataclass(frozen=True)
class Runs:
    """The open-loop run of a program and, when asked for, its closed-loop run."""

    open_loop: Run
    closed_loop: Run | None


def plan(job: PlanJob) -> PlanAnswer:
    """Plans one task (the campaign replays a found plan in onedemo's semantics; the reference model checks it)."""
    return plan_task(job.task, job.options)


def check(job: CheckJob) -> ReferenceCheck:
    """Checks one plan in the reference model."""
    return check_plan(job.steps, job.init, job.goal)


def execute(job: ExecutionJob) -> Runs:
    """Writes the plan folder of ``onedemo plan`` and runs it open loop, then (when asked) closed loop."""
    from onedemo.app.simulate import simulate_folder
    from onedemo.robot.executor import ExecutorConfig

    try:
        files = render_plan_folder(job.report, job.init, job.goal)
    except (ProgramError, WorkspaceError) as err:  # a program that fails its own check: counted, its reason kept
        refused = Run(False, f"the generated program failed its check: {err.message}")
        return Runs(refused, refused if job.closed_loop else None)
    runs: list[Run] = []
    with tempfile.TemporaryDirectory(prefix="onedemo-study-") as tmp:
        for name, text in files.items():
            (Path(tmp) / name).write_text(text, encoding="utf-8")
        for live in (False, True) if job.closed_loop else (False,):
            try:
                result = simulate_folder(tmp, job.skills, ExecutorConfig(live_frames=live), images=False)
            except ProgramError as err:
                runs.append(Run(False, f"the executor refused the program: {err.message}"))
                continue
            if result.reached:
                runs.append(Run(True))
            elif not result.execution.ok:
                runs.append(Run(False, result.execution.reason, result.execution.failed_step))
            else:
                runs.append(Run(False, "the program ran but the goal does not hold: " + " ".join(result.unmet)))
    return Runs(runs[0], runs[1] if job.closed_loop else None)
