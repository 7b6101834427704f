"""Simulating a plan folder of ``onedemo plan``: the whole of ``onedemo simulate DIR`` as a library function.

:func:`simulate_folder` builds the cell from ``DIR/init.json``, reads ``DIR/program.drl`` through the restricted
interpreter, binds the steps of ``DIR/plan.json`` to their contracts (each step's own, written by ``onedemo plan``,
or the skill library's records when one is given), executes the program
with every check (:func:`onedemo.sim.executor.execute`), and judges the goal on the final semantic network. The
goal is the relational facts of ``DIR/goal.json`` grounded by the update function, by the goal rule of
:func:`onedemo.planning.problem.goal_triplets` (as for a problem's goal), together with the goal literals
``plan.json`` records. It writes ``DIR/final.json`` (the end state as a scene file, with ``goal_reached``:
whether every check passed and the goal holds) and, when offscreen rendering works, ``DIR/start.png`` and
``DIR/end.png`` (removing those of an earlier run otherwise). A ``DIR/predicates.yaml`` (the library's user
relations, copied by ``onedemo plan``) grounds the cell and the goal as the skills were learned.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

from onedemo.app.plan import CELL_FILE
from onedemo.codegen.cell import load_cell
from onedemo.errors import ProgramError
from onedemo.jsonfile import dumps, read_text, write_atomic
from onedemo.library import PREDICATES_FILE
from onedemo.planning.problem import goal_triplets
from onedemo.scene.files import format_scene, read_scene, scene_network
from onedemo.scene.network import Triplet
from onedemo.scene.predicate_file import load_predicates
from onedemo.scene.predicates import PredicateSet
from onedemo.sim.cell import Cell
from onedemo.sim.contract import bindings_from_plan, goal_from_plan
from onedemo.sim.executor import ExecutionReport, ExecutorConfig, execute
from onedemo.sim.lowering import parse_program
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
    """

    execution: ExecutionReport
    goal: tuple[tuple[Triplet, bool], ...]
    unmet: tuple[str, ...]
    images: tuple[Path, ...]
    note: str | None

    @property
    def reached(self) -> bool:
        """Whether the program ran through every check and the goal holds at the end."""
        return self.execution.ok and not self.unmet


def simulate_folder(
    folder: Path | str,
    skills: tuple[Skill, ...] | None = None,
    config: ExecutorConfig | None = None,
    images: bool = True,
) -> SimulationResult:
    """Executes ``DIR/program.drl`` in the cell of ``DIR/init.json`` and checks ``DIR``'s goal.

    Args:
        folder: The output folder of ``onedemo plan``.
        skills: The skill records of the plan's skills; the contracts ``plan.json`` carries when omitted.
        config: How the executor drives the cell.
        images: Whether to render ``start.png`` and ``end.png``.

    Raises:
        InputError: A file is missing or malformed (``LogError`` for scenes, ``ProgramError`` for the program).
    """
    folder = Path(folder)
    init = read_scene(folder / "init.json")
    program_path = folder / "program.drl"
    if not program_path.exists() and (folder / "diagnosis.txt").exists():
        raise ProgramError(str(program_path), 0, "expected a program, found none: the planner found no plan")
    text = read_text(program_path, ProgramError)
    program = parse_program(text, str(program_path))
    plan_path = folder / "plan.json"
    steps = bindings_from_plan(plan_path, skills, program.functions) if plan_path.exists() else []
    predicates = load_predicates(folder / PREDICATES_FILE) if (folder / PREDICATES_FILE).is_file() else None
    goal = _goal(folder, predicates)
    cell = Cell.from_scene(init)
    written: list[Path] = []
    note = None
    try:
        if images:
            written.append(save_png(cell, folder / "start.png"))
    except RenderError as err:
        note = str(err)
    config = config or ExecutorConfig()
    if (folder / CELL_FILE).is_file():  # the robot cell the programs were made for
        config = replace(config, cell=load_cell(folder / CELL_FILE))
    report = execute(cell, program, steps, config, predicates=predicates)
    unmet = tuple(_pddl(fact, value) for fact, value in goal if (fact in report.network.facts) != value)
    final = json.loads(format_scene(cell.scene(str(folder / "final.json"))))
    final["goal_reached"] = report.ok and not unmet
    write_atomic(folder / "final.json", dumps(final))
    try:
        if images and note is None:
            written.append(save_png(cell, folder / "end.png"))
    except RenderError as err:
        note = str(err)
    for name in ("start.png", "end.png"):  # images of an earlier run would show another outcome
        if folder / name not in written:
            (folder / name).unlink(missing_ok=True)
    return SimulationResult(report, goal, unmet, tuple(written), note)


def _goal(folder: Path, predicates: PredicateSet | None) -> tuple[tuple[Triplet, bool], ...]:
    literals: set[tuple[Triplet, bool]] = set()
    if (folder / "goal.json").exists():
        literals.update(
            (fact, True) for fact in goal_triplets(scene_network(read_scene(folder / "goal.json"), predicates))
        )
    if (folder / "plan.json").exists():
        literals.update(goal_from_plan(folder / "plan.json") or [])
    return tuple(sorted(literals))


def _pddl(fact: Triplet, value: bool) -> str:
    return str(fact) if value else f"(not {fact})"
