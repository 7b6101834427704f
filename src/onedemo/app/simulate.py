"""Simulating a plan folder of ``onedemo plan``: the whole of ``onedemo simulate DIR`` as a library function.

:func:`simulate_folder` builds the cell from ``DIR/init.json``, reads ``DIR/program.drl`` through the restricted
interpreter, binds the steps of ``DIR/plan.json`` to their contracts (each step's own, written by ``onedemo plan``,
or the skill library's records when one is given), executes the program
with every check (:func:`onedemo.robot.executor.execute`), and judges the goal on the final semantic network. The
goal is the relational facts of ``DIR/goal.json`` grounded by the update function, by the goal rule of
:func:`onedemo.planning.problem.goal_triplets` (as for a problem's goal), together with the goal literals
``plan.json`` records. It writes ``DIR/final.json`` (the end state as a scene file, with ``goal_reached``:
whether every check passed and the goal holds) and, when offscreen rendering works, ``DIR/start.png`` and
``DIR/end.png`` (removing those of an earlier run otherwise). A ``DIR/predicates.yaml`` (the library's user
relations, copied by ``onedemo plan``) grounds the cell and the goal as the skills were learned. With ``report``
it also writes ``DIR/report.html``, the page of :mod:`onedemo.app.run_report` (and removes an earlier run's
otherwise).

With ``faults`` (``onedemo simulate DIR --faults slip,nudge,move,topple --fault-seed S``) the run is monitored
and recovers (:func:`onedemo.app.recovery.run_recovering`): the seeded faults of :mod:`onedemo.sim.faults` act
on the cell, every deviation is replanned from the observed scene with the library's skills, and
``final.json`` gains ``recoveries`` (one entry per deviation: the step, the fault, the facts, the words, the new
plan, the time), ``faults`` (what was injected) and, when the run stopped without the goal, ``person`` (what a
person must do). ``recover`` alone monitors and recovers without injecting anything. Both replan with the skill
library (``skills``, or the records ``onedemo plan`` copied into ``DIR/skills.json``): a new plan may use skills
the first program did not.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TypedDict

from onedemo.app.plan import CELL_FILE, SKILLS_FILE, read_plan_skills
from onedemo.app.recovery import Recovery, RecoveryConfig, run_recovering
from onedemo.app.run_report import REPORT_FILE, ReportRequest, camera_of, write_run_report
from onedemo.codegen.cell import load_cell
from onedemo.demo.log import read_scene
from onedemo.errors import InputError, ProgramError
from onedemo.jsonfile import JsonObject, dumps, read_text, write_atomic
from onedemo.library import PREDICATES_FILE
from onedemo.planning.problem import goal_triplets
from onedemo.robot.contract import StepBinding, bindings_from_plan, goal_from_plan, unmet_goal
from onedemo.robot.executor import ExecutionReport, ExecutorConfig
from onedemo.robot.lowering import parse_program
from onedemo.robot.motion_check import check_motion, motion_failed
from onedemo.robot.program_form import Program
from onedemo.scene.files import format_scene, scene_network
from onedemo.scene.network import Triplet
from onedemo.scene.predicate_file import load_predicates
from onedemo.scene.predicates import PredicateSet
from onedemo.sim.cell import Cell
from onedemo.sim.executor import execute
from onedemo.sim.faults import FaultInjector, Injected
from onedemo.sim.mjcf import CellConfig as SimConfig
from onedemo.sim.render import RenderError, save_png
from onedemo.skill.model import Skill


@dataclass(frozen=True)
class SimulationResult:
    """The outcome of simulating a plan folder.

    Attributes:
        execution: The executor's report.
        goal: Every goal literal as ``(fact, must hold)``.
        unmet: The goal literals the final network does not satisfy, in PDDL.
        images: The images written.
        note: Why images are missing, if they are.
        recoveries: Every deviation of a monitored run and what was done (empty otherwise).
        injected: The faults that fired.
        person: What a person must do when a monitored run stopped without the goal.
        monitored: Whether the run was monitored and recovering.
        report: The ``report.html`` written, if one was asked for.
    """

    execution: ExecutionReport
    goal: tuple[tuple[Triplet, bool], ...]
    unmet: tuple[str, ...]
    images: tuple[Path, ...]
    note: str | None
    recoveries: tuple[Recovery, ...] = ()
    injected: tuple[Injected, ...] = ()
    person: str | None = None
    monitored: bool = False
    report: Path | None = None

    @property
    def reached(self) -> bool:
        """Whether the program ran through every check and the goal holds at the end."""
        return self.execution.ok and not self.unmet


def simulate_folder(
    folder: Path | str,
    skills: tuple[Skill, ...] | None = None,
    config: ExecutorConfig | None = None,
    images: bool = True,
    faults: tuple[str, ...] | None = None,
    fault_seed: int = 0,
    recover: bool = False,
    recovery: RecoveryConfig | None = None,
    report: ReportRequest | None = None,
    save_model: Path | None = None,
) -> SimulationResult:
    """Executes ``DIR/program.drl`` in the cell of ``DIR/init.json`` and checks ``DIR``'s goal.

    Args:
        folder: The output folder of ``onedemo plan``.
        skills: The skill records of the plan's skills; the contracts ``plan.json`` carries when omitted. A
            monitored run replans with them, so give the whole library then.
        config: How the executor drives the cell.
        images: Whether to render ``start.png`` and ``end.png``.
        faults: Fault kinds to inject (:data:`onedemo.sim.faults.FAULT_KINDS`); the run is then monitored and
            recovers.
        fault_seed: The seed of the faults.
        recover: Monitor and recover without injecting faults.
        recovery: How to recover (attempts, planner).
        report: Write ``DIR/report.html`` with this heading and these timings.
        save_model: Where to write the cell's MJCF at the init scene (its ``init`` keyframe holds the arm's
            joints), before anything runs.

    Raises:
        InputError: A file is missing or malformed (``LogError`` for scenes, ``ProgramError`` for the program),
            or a monitored run is asked for without the skill library.
    """
    folder = Path(folder)
    init = read_scene(folder / "init.json")
    prepared = _prepare(folder, skills, config, None)
    cell = Cell.from_scene(init, SimConfig(robot=prepared.config.cell))
    if save_model is not None:
        _save_model(cell, save_model)
    written: list[Path] = []
    note = _image(cell, folder / "start.png", written) if images else None
    result = _run(prepared, cell, skills, faults, fault_seed, recover, recovery)
    write_atomic(folder / "final.json", dumps(final_json(result, cell, str(folder / "final.json"))))
    if images and note is None:
        note = _image(cell, folder / "end.png", written)
    for name in ("start.png", "end.png"):  # images of an earlier run would show another outcome
        if folder / name not in written:
            (folder / name).unlink(missing_ok=True)
    result = replace(result, images=tuple(written), note=note)
    if report is None:
        (folder / REPORT_FILE).unlink(missing_ok=True)
        return result
    page = write_run_report(
        folder, result, camera_of(cell), report.timings, report.title, prepared.predicates, report.path
    )
    return replace(result, report=page)


def _save_model(cell: Cell, path: Path) -> None:
    """Writes the cell's MJCF at the init scene (``--save-model``)."""
    try:
        write_atomic(path, cell.mjcf())
    except OSError as err:
        raise InputError(str(path), 0, f"expected a file the model can be written to, found {err.strerror}") from err


def _image(cell: Cell, path: Path, written: list[Path]) -> str | None:
    """Renders the cell into ``path`` (added to ``written``); the reason when no image can be made."""
    try:
        written.append(save_png(cell, path))
    except RenderError as err:
        return str(err)
    return None


def execute_folder(
    folder: Path | str,
    cell: Cell,
    skills: tuple[Skill, ...] | None = None,
    config: ExecutorConfig | None = None,
    faults: tuple[str, ...] | None = None,
    fault_seed: int = 0,
    recover: bool = False,
    recovery: RecoveryConfig | None = None,
    predicates: PredicateSet | None = None,
) -> SimulationResult:
    """Executes a plan folder's program on ``cell`` as it is now, with every check, and judges ``DIR``'s goal.

    The part of :func:`simulate_folder` after the cell is built, for a caller that owns a live cell (the teach
    pendant runs its plans on the cell the person arranged). Nothing is written; :func:`final_json` gives the
    ``final.json`` document.

    Args:
        folder: The output folder of ``onedemo plan``.
        cell: The cell to run on; it is left in the end state.
        skills: As for :func:`simulate_folder`.
        config: How the executor drives the cell; ``DIR/cell.yaml`` gives its robot cell.
        faults: As for :func:`simulate_folder`.
        fault_seed: The seed of the faults.
        recover: Monitor and recover without injecting faults.
        recovery: How to recover (attempts, planner).
        predicates: The predicate set; ``DIR/predicates.yaml`` (or the defaults) when omitted.

    Raises:
        InputError: As for :func:`simulate_folder`.
    """
    return _run(_prepare(Path(folder), skills, config, predicates), cell, skills, faults, fault_seed, recover, recovery)


@dataclass(frozen=True)
class _Prepared:
    """A plan folder read and checked, ready to run: the program, its steps, the goal, how to drive the cell."""

    folder: Path
    program: Program
    steps: list[StepBinding]
    predicates: PredicateSet | None
    goal: tuple[tuple[Triplet, bool], ...]
    config: ExecutorConfig


def _prepare(
    folder: Path, skills: tuple[Skill, ...] | None, config: ExecutorConfig | None, predicates: PredicateSet | None
) -> _Prepared:
    program_path = folder / "program.drl"
    if not program_path.exists() and (folder / "diagnosis.txt").exists():
        raise ProgramError(str(program_path), 0, "expected a program, found none: the planner found no plan")
    program = parse_program(read_text(program_path, ProgramError), str(program_path))
    plan_path = folder / "plan.json"
    steps = bindings_from_plan(plan_path, skills, program.functions) if plan_path.exists() else []
    if predicates is None and (folder / PREDICATES_FILE).is_file():
        predicates = load_predicates(folder / PREDICATES_FILE)
    config = config or ExecutorConfig()
    if (folder / CELL_FILE).is_file():  # the robot cell the programs were made for
        config = replace(config, cell=load_cell(folder / CELL_FILE))
    return _Prepared(folder, program, steps, predicates, _goal(folder, predicates), config)


def _run(
    prepared: _Prepared,
    cell: Cell,
    skills: tuple[Skill, ...] | None,
    faults: tuple[str, ...] | None,
    fault_seed: int,
    recover: bool,
    recovery: RecoveryConfig | None,
) -> SimulationResult:
    program, steps, goal, predicates = prepared.program, prepared.steps, prepared.goal, prepared.predicates
    planned = read_scene(prepared.folder / "init.json").observation.poses  # what the program was computed from
    violations = (  # closed loop runs on the live poses, not the program's: nothing of its own to replay
        () if prepared.config.live_frames else check_motion(program, cell.header, planned, steps, prepared.config.cell)
    )
    if not (recover or faults is not None):
        report = motion_failed(execute(cell, program, steps, prepared.config, predicates=predicates), violations)
        return SimulationResult(report, goal, unmet_goal(goal, report.network), (), None)
    skills = skills if skills is not None else read_plan_skills(prepared.folder)
    if skills is None:
        raise ProgramError(
            str(prepared.folder),
            0,
            f"expected the skill library to replan with (--library LIB, or the plan's {SKILLS_FILE}), found none",
        )
    injector = FaultInjector(faults or (), fault_seed, steps, predicates) if faults else None
    recovered = run_recovering(cell, program, steps, skills, goal, prepared.config, recovery, injector, predicates)
    return SimulationResult(
        motion_failed(recovered.execution, violations),
        goal,
        recovered.unmet,
        (),
        None,
        recovered.recoveries,
        tuple(injector.injected) if injector is not None else (),
        recovered.person,
        True,
    )


def final_json(result: SimulationResult, cell: Cell, source: str) -> JsonObject:
    """``final.json``: the cell's end state as a scene file, ``goal_reached`` and, when monitored, the recoveries."""
    final: JsonObject = json.loads(format_scene(cell.scene(source)))
    final["goal_reached"] = result.reached
    execution = result.execution
    if execution.stop is not None:
        final["stop"] = execution.stop.to_json(execution.failed_step, execution.stop_line)
    if result.monitored:
        monitored = monitored_json(result)
        final["recoveries"], final["faults"] = monitored["recoveries"], monitored["faults"]
        if monitored["person"] is not None:  # final.json names a person only when one must act
            final["person"] = monitored["person"]
    return final


class Monitored(TypedDict):
    """The monitored part of a simulation's documents."""

    recoveries: list[JsonObject]
    faults: list[JsonObject]
    person: str | None


def monitored_json(result: SimulationResult) -> Monitored:
    """The monitored part of a simulation's documents: ``recoveries``, ``faults`` and ``person`` (``None`` if none).

    Args:
        result: A monitored simulation.

    Returns:
        Every recovery and every fault injected, whole, and what a person must do.
    """
    return {
        "recoveries": [r.to_json() for r in result.recoveries],
        "faults": [i.to_json() for i in result.injected],
        "person": result.person,
    }


def _goal(folder: Path, predicates: PredicateSet | None) -> tuple[tuple[Triplet, bool], ...]:
    literals: set[tuple[Triplet, bool]] = set()
    if (folder / "goal.json").exists():
        literals.update(
            (fact, True) for fact in goal_triplets(scene_network(read_scene(folder / "goal.json"), predicates))
        )
    if (folder / "plan.json").exists():
        literals.update(goal_from_plan(folder / "plan.json") or [])
    return tuple(sorted(literals))
