"""The study's size variant: the paper's tasks with parts of 3, 5 and 7 cm (``onedemo study --sizes``).

Skills are taught once, by the kinematic teacher, on the paper's 5 cm cubes (unstack, place, pick, stack). For
each part size of :data:`SIZES_M` the paper's cell gets cubes of that size; ``n`` arrangements are drawn from
the seed and every ordered pair of different ones is a task (N² − N, as in the campaign). Each task is planned
with the taught skills, its program generated from the plan's sizes (:mod:`onedemo.codegen.contact`), checked
from its own poses (:func:`onedemo.robot.motion_check.check_motion`) and executed open loop in physics. Two
numbers are measured on the physics, not on the program: **penetration**, the deepest contact between a part and
another part, its support or the table seen before each step and at the end (MuJoCo's contact distance; the
jaws' pads on the part they hold are the grip and do not count), and **collateral**, the largest
displacement of an object a step does not handle, from before the step to after it. A task counts as executed
when every step passed its checks, the goal holds and the motion check found nothing.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from itertools import permutations
from pathlib import Path

import numpy as np

from onedemo.app.plan import plan_program
from onedemo.codegen.cell import default_cell
from onedemo.codegen.program import format_drl_program
from onedemo.demo.log import read_log, write_log
from onedemo.demo.segment import segments
from onedemo.demo.synthetic import KinematicTeacher
from onedemo.demo.teacher import teach_paper_skills
from onedemo.geometry import Pose
from onedemo.names import original_name
from onedemo.planning.options import PlanOptions
from onedemo.planning.problem import goal_triplets
from onedemo.planning.session import plan_scenes
from onedemo.robot.contract import StepBinding, unmet_goal
from onedemo.robot.lowering import parse_program
from onedemo.robot.motion_check import check_motion
from onedemo.scene.cells import paper_cell
from onedemo.scene.files import scene_network
from onedemo.scene.model import OBJECT, Header
from onedemo.sim.cell import Cell
from onedemo.sim.executor import execute
from onedemo.skill.extract import extract
from onedemo.skill.model import Skill
from onedemo.study.arrangement import Arrangement, random_arrangement, scene_of

SIZES_M = (0.03, 0.05, 0.07)
"""The part sizes of the variant (cubes)."""

PLANNER = "pyperplan"
"""The planner of the variant (the tasks are small)."""


@dataclasses.dataclass(frozen=True)
class SizeRow:
    """One row of the variant: a part size and what its tasks did.

    Attributes:
        size_m: The cubes' edge.
        tasks: How many tasks were posed.
        planned: How many got a valid plan.
        executed: How many planned tasks executed: every check passed, the goal holds, no motion violation.
        penetration_mm: The deepest a part was pressed into another, its support or the table, in physics, over
            all its runs.
        collateral_mm: The largest move of an object a step did not handle.
        failures: The first failure of each task that did not execute, in words.
    """

    size_m: float
    tasks: int
    planned: int
    executed: int
    penetration_mm: float
    collateral_mm: float
    failures: tuple[str, ...] = ()


def taught_skills(folder: Path) -> list[Skill]:
    """The paper's four skills, taught by the kinematic teacher on 5 cm cubes (the log goes into ``folder``)."""
    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    teach_paper_skills(teacher)
    path = folder / "sizes_teach.jsonl"
    write_log(path, header, teacher.records)
    out: list[Skill] = []
    for segment in segments(read_log(path)):
        out.append(extract(segment, taken=[s.name for s in out]))
    return out


def sized_header(size_m: float) -> Header:
    """The paper's cell with every cube ``size_m`` on each side."""
    header, _ = paper_cell()
    nodes = tuple(
        dataclasses.replace(n, size_m=(size_m, size_m, size_m)) if n.kind == OBJECT else n for n in header.nodes
    )
    return dataclasses.replace(header, nodes=nodes)


def run_sizes(folder: Path, n: int = 4, seed: int = 0, sizes: Sequence[float] = SIZES_M) -> tuple[SizeRow, ...]:
    """Runs the variant: one row per size.

    Args:
        folder: Where the teaching log goes.
        n: Number of arrangements (N² − N tasks per size).
        seed: Seed of the arrangements.
        sizes: The cube sizes.
    """
    skills = taught_skills(folder)
    header, _ = paper_cell()
    cubes = [node.name for node in header.nodes if node.kind == OBJECT]
    spots = sorted(header.fixed_poses)
    rng = np.random.default_rng(seed)
    arrangements = [random_arrangement(rng, cubes, spots) for _ in range(n)]
    rows = []
    for size in sizes:
        sized = sized_header(size)
        outcomes = [_task(skills, sized, a, b) for a, b in permutations(arrangements, 2)]
        planned = [o for o in outcomes if o is not None]
        rows.append(
            SizeRow(
                size,
                len(outcomes),
                len(planned),
                sum(o[0] is None for o in planned),
                max((o[1] for o in planned), default=0.0) * 1000,
                max((o[2] for o in planned), default=0.0) * 1000,
                tuple(o[0] for o in planned if o[0] is not None),
            )
        )
    return tuple(rows)


def _task(
    skills: Sequence[Skill], header: Header, a: Arrangement, b: Arrangement
) -> tuple[str | None, float, float] | None:
    """Plans and runs one task: ``(failure or None, penetration m, collateral m)``, ``None`` without a plan."""
    init, goal = scene_of(a, header, "init"), scene_of(b, header, "goal")
    report = plan_scenes(skills, init, goal, options=PlanOptions(PLANNER))
    if not report.is_solved:
        return None
    by_name = {s.name: s for s in report.assembly.skills}
    steps = [
        StepBinding.of(by_name[step.skill], tuple(original_name(x) for x in step.args)) for step in report.result.steps
    ]
    text = format_drl_program(plan_program(report, report.init, None))
    violations = check_motion(parse_program(text), header, init.observation.poses, steps, default_cell())
    cell = Cell.from_scene(init)
    deepest, moved = [0.0], [0.0]
    before: list[dict[str, Pose]] = []

    def look(c: Cell, number: int) -> None:
        deepest[0] = max(deepest[0], part_penetration_m(c))
        poses = dict(c.observation().poses)
        if before:
            handled = set(steps[number - 2].objects)
            moved[0] = max(moved[0], _collateral(before[-1], poses, handled))
        before.append(poses)

    run = execute(cell, text, steps, on_step=look)
    look(cell, len(steps) + 1)
    unmet = unmet_goal(((fact, True) for fact in sorted(goal_triplets(scene_network(goal)))), run.network)
    failure = None
    if not run.ok:
        failure = run.reason
    elif unmet:
        failure = f"goal not reached: {len(unmet)} goal facts fail"
    elif violations:
        failure = violations[0].words
    return failure, deepest[0], moved[0]


ARM_ROOT = "base_0"
"""The arm's base body: the links, the palm and the jaws hang below it."""


def part_penetration_m(cell: Cell) -> float:
    """How deep a part is pressed into another part, its support or the table now (0 when nothing overlaps).

    The contacts of the arm (its links, the palm and the jaws' pads) do not count: the pads squeezing the part
    they hold, about a millimetre deep in MuJoCo's soft contacts at the jaws' force, are the grip, not a part
    pressed into another.
    """
    data, model = cell.data, cell.model
    if not data.ncon:
        return 0.0
    arm = model.body(ARM_ROOT).id
    roots = model.body_rootid[model.geom_bodyid[data.contact.geom[: data.ncon]]]
    depths = -data.contact.dist[: data.ncon]
    parts = (roots != arm).all(axis=1)
    return max(float(depths[parts].max()), 0.0) if parts.any() else 0.0


def _collateral(before: dict[str, Pose], after: dict[str, Pose], handled: set[str]) -> float:
    """The largest displacement of an object the step did not handle."""
    moved = [
        before[name].distance_to(after[name])
        for name in before
        if name in after and name not in handled and name != "gripper"
    ]
    return max(moved, default=0.0)


def sizes_json(rows: Sequence[SizeRow]) -> list[dict[str, object]]:
    """The rows as JSON: one object per size."""
    return [
        {
            "size_m": row.size_m,
            "tasks": row.tasks,
            "planned": row.planned,
            "executed": row.executed,
            "penetration_mm": round(row.penetration_mm, 3),
            "collateral_mm": round(row.collateral_mm, 3),
            "failures": list(row.failures),
        }
        for row in rows
    ]


def sizes_markdown(rows: Sequence[SizeRow]) -> str:
    """The variant's section of ``report.md``: one row per size."""
    lines = [
        "## Size variant",
        "",
        "Skills taught on 5 cm cubes, the tasks posed with cubes of another size (`onedemo study --sizes`).",
        "Penetration is the deepest a part is pressed into another part, its support or the table in physics",
        "(the jaws' pads on the part they hold are the grip, not counted), collateral the largest move of an",
        "object a step does not handle.",
        "",
        "| parts | tasks | planned | executed | penetration (mm) | collateral (mm) |",
        "|---|---|---|---|---|---|",
    ]
    lines += [
        f"| {row.size_m * 100:g} cm | {row.tasks} | {row.planned} | {row.executed} | {row.penetration_mm:.2f} "
        f"| {row.collateral_mm:.2f} |"
        for row in rows
    ]
    failures = [f"- {row.size_m * 100:g} cm: {text}" for row in rows for text in row.failures]
    return "\n".join([*lines, *(["", *failures] if failures else []), ""])


def write_sizes(folder: Path, n: int, seed: int) -> list[dict[str, object]]:
    """Runs the variant, appends its section to ``folder/report.md`` and returns its rows as JSON."""
    rows = run_sizes(folder, n, seed)
    report = folder / "report.md"
    text = report.read_text(encoding="utf-8") if report.exists() else ""
    report.write_text(text.rstrip("\n") + "\n\n" + sizes_markdown(rows), encoding="utf-8")
    return sizes_json(rows)
