"""Planning into a folder: the use case behind ``onedemo plan``, the folder it writes, and the plan told in words.

:func:`plan_into_folder` reads the library and the scenes, plans with :func:`onedemo.planning.session.plan_scenes`
and writes the output folder (``docs/formats.md``, "The plan folder").

Always written: ``domain.pddl`` (the assembled domain the plan is for), ``problem.pddl``, ``planner.log``
and the scenes as ``init.json`` and ``goal.json`` (when the goal is a scene). With a valid plan also
``plan.txt`` (one ``(skill obj…)`` per line, PDDL names), ``plan.json`` (the steps with original names),
``program.drl`` and ``program.script``. Without one, ``diagnosis.txt`` instead. A valid plan whose program the
cell's arm cannot run (:func:`arm_checked`: out of reach, beyond a joint limit, through a singularity, a joint too
fast, a part wider than the gripper's stroke) is answered like no plan, status ``unreachable``: ``plan.json`` with
the status, the reason and the refused steps, and ``diagnosis.txt``, but no program. Every file onedemo writes into a
plan folder (:data:`OWNED_FILES`, ``simulate``'s results included) that this run does not write is removed, so
that nothing left by an earlier run can be mistaken for this run's; other files are left alone. Every file is
rendered first and then written atomically; the text is deterministic.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from onedemo.app.workspace import check_workspace
from onedemo.codegen.cell import CellConfig, CellError, default_cell, load_cell
from onedemo.codegen.check_urscript import GeneratedProgramError
from onedemo.codegen.program import Program, format_drl_program, program_from_plan, transit_height
from onedemo.codegen.urscript import format_urscript_program
from onedemo.demo.log import read_scene
from onedemo.errors import InputError, LibraryError
from onedemo.jsonfile import JsonObject, dumps, read_json, read_text, write_atomic
from onedemo.library import PREDICATES_FILE, Library, load_library
from onedemo.names import original_name
from onedemo.planning.contracts import contract_json
from onedemo.planning.options import PlanOptions
from onedemo.planning.session import PlanReport, plan_scenes
from onedemo.planning.task import PlanStatus, Step
from onedemo.robot.lowering import parse_program
from onedemo.robot.program_check import check_programs
from onedemo.robot.reachability import PlanStep, check_plan_reach
from onedemo.scene.files import Scene, format_scene
from onedemo.scene.model import GRIPPER, OBJECT
from onedemo.scene.network import SemanticNetwork
from onedemo.scene.predicates import default_predicates
from onedemo.skill.model import Skill
from onedemo.skill.record import skill_from_json
from onedemo.skill.record_checks import RecordError, describe

PLAN_FILES = ("plan.txt", "plan.json", "program.drl", "program.script")
CELL_FILE = "cell.yaml"
"""The robot cell the programs were made for, when ``plan --cell`` gave one; ``simulate`` drives the cell by it."""
SKILLS_FILE = "skills.json"
"""The library's skill records the plan was made with: ``simulate --faults`` replans with them (no ``--library``)."""
SKILLS_FORMAT = "onedemo-plan-skills"

OWNED_FILES = (
    *PLAN_FILES,
    "diagnosis.txt",
    "domain.pddl",
    "problem.pddl",
    "planner.log",
    "init.json",
    "goal.json",
    PREDICATES_FILE,
    CELL_FILE,
    SKILLS_FILE,
    "final.json",
    "start.png",
    "end.png",
    "report.html",
)
"""Every file ``onedemo plan`` and ``onedemo simulate`` write into a plan folder: a new plan removes the ones it
does not write, so the folder always holds one run (other files are left alone)."""


@dataclass(frozen=True)
class PlanFolder:
    """A plan request's report written into its folder (what :func:`plan_into_folder` did).

    Attributes:
        report: The planning report (plan or diagnosis).
        folder: The output folder.
        written: The files written, sorted.
    """

    report: PlanReport
    folder: Path
    written: tuple[Path, ...]


def plan_into_folder(
    library: Path | str,
    init: Path | str,
    out: Path | str,
    goal: Path | str | None = None,
    goal_facts: str | None = None,
    options: PlanOptions = PlanOptions(),
    include_all: bool = False,
    cell: Path | str | None = None,
) -> PlanFolder:
    """Plans from the init scene to the goal (a scene, PDDL facts or both) with a library, into ``out``.

    Raises:
        InputError: The library, a scene or the goal is malformed, or the folder cannot be written.
    """
    lib = load_library(library)
    cell_file = read_cell(cell)
    init_scene = read_scene(init)
    goal_scene = read_scene(goal) if goal is not None else None
    return plan_library_into_folder(lib, init_scene, goal_scene, goal_facts, out, options, include_all, cell_file)


def plan_library_into_folder(
    lib: Library,
    init: Scene,
    goal: Scene | None,
    goal_facts: str | None,
    out: Path | str,
    options: PlanOptions = PlanOptions(),
    include_all: bool = False,
    cell: CellFile | None = None,
) -> PlanFolder:
    """:func:`plan_into_folder` for a library and scenes already read (the teach pendant plans from its live cell).

    Raises:
        InputError: The goal is malformed, or the folder cannot be written.
    """
    report = plan_scenes(lib.skills, init, goal, goal_facts, options, include_all, lib.predicates)
    report = arm_checked(report, cell.config if cell is not None else None)
    written = write_plan_folder(out, report, init, goal, lib.relations, cell, lib.skills)
    return PlanFolder(report, Path(out), tuple(written))


def arm_checked(report: PlanReport, cell: CellConfig | None) -> PlanReport:
    """``report``, or, when the cell's arm cannot run its plan's program, the same plan refused as ``unreachable``.

    The program is generated as the plan folder gets it and checked from the init scene's gripper pose by
    :func:`onedemo.robot.reachability.check_plan_reach`; the refusal's reason is its sentence.
    """
    if not report.is_solved or not report.result.steps:
        return report
    config = cell or default_cell()
    program = parse_program(format_drl_program(plan_program(report, report.init, config)), "program.drl")
    steps = [PlanStep(s.skill, s.original_args) for s in report.result.steps]
    nodes = report.init.nodes
    gripper = next((report.init.poses.get(name) for name, node in nodes.items() if node.kind == GRIPPER), None)
    problem = check_plan_reach(program, steps, nodes, gripper, config)
    if problem is None:
        return report
    return replace(report, result=replace(report.result, status=PlanStatus.UNREACHABLE, reason=problem.sentence))


def plan_program(report: PlanReport, scene: SemanticNetwork, cell: CellConfig | None) -> Program:
    """The robot program of a solved plan from ``scene``'s poses, travelling above its tallest object.

    Args:
        report: A solved planning report.
        scene: The scene the plan starts from (the init scene, or the live scene a recovery replanned from).
        cell: The robot cell (the built-in one when ``None``).
    """
    heights = [node.size_m[2] for node in scene.nodes.values() if node.kind == OBJECT]
    transit = transit_height(heights, scene.table_z)
    steps, skills = report.result.steps, report.assembly.skills
    return program_from_plan(steps, skills, scene.poses, transit, cell=cell, nodes=scene.nodes)


def render_plan_folder(
    report: PlanReport,
    init: Scene,
    goal: Scene | None,
    relations: str | None = None,
    cell: CellFile | None = None,
    library: Sequence[Skill] = (),
) -> dict[str, str]:
    """Every file of the output folder, name → text.

    Args:
        report: The planning report.
        init: The init scene.
        goal: The goal scene, if the goal was one.
        relations: The library's predicates file, copied so that ``simulate`` grounds with it.
        cell: The robot cell the programs are for and its file's text, copied as ``cell.yaml`` (the built-in cell
            when omitted).
        library: The library's skills, copied as ``skills.json`` (a recovering ``simulate`` replans with them);
            none when empty.

    Raises:
        WorkspaceError: A step of the plan moves the tool outside the cell's workspace (nothing is written then).
        ProgramError: A generated program fails its own check otherwise (a bug: nothing is written then).
    """
    files = {
        "domain.pddl": report.task.domain_pddl,
        "problem.pddl": report.task.problem_pddl,
        "planner.log": report.result.log,
        "init.json": format_scene(init),
    }
    if goal is not None:
        files["goal.json"] = format_scene(goal)
    if relations is not None:
        files[PREDICATES_FILE] = relations
    if cell is not None:
        files[CELL_FILE] = cell.text
    if library:
        records = [skill.to_json() for skill in sorted(library, key=lambda skill: skill.name)]
        files[SKILLS_FILE] = dumps({"format": SKILLS_FORMAT, "version": 1, "skills": records})
    if not report.is_solved:
        lines = [report.reason, *(report.diagnosis.lines()[1:] if report.diagnosis else [])]
        files["diagnosis.txt"] = "\n".join(lines) + "\n"
        if report.result.status == PlanStatus.UNREACHABLE:
            files["plan.json"] = dumps(plan_json(report))
        return files
    steps = report.result.steps
    config = cell.config if cell is not None else None
    program = plan_program(report, report.init, config)
    files["plan.txt"] = "".join(step.pddl() + "\n" for step in steps)
    files["plan.json"] = dumps(plan_json(report))
    files["program.drl"] = format_drl_program(program)
    files["program.script"] = format_urscript_program(program)
    try:
        check_programs(files["program.drl"], files["program.script"], "the generated programs", config)
    except GeneratedProgramError:
        check_workspace(files["program.drl"], program, config or default_cell())  # a cell too small, by step
        raise
    return files


@dataclass(frozen=True)
class CellFile:
    """A robot cell read from its file (``--cell``): the configuration and the file's text, to copy."""

    config: CellConfig
    text: str


def read_cell(path: Path | str | None) -> CellFile | None:
    """The cell file at ``path``, or ``None`` for the built-in cell.

    Raises:
        CellError: The file is unreadable or malformed.
    """
    if path is None:
        return None
    return CellFile(load_cell(Path(path)), read_text(Path(path), CellError))


def plan_json(report: PlanReport) -> JsonObject:
    """``plan.json``: the steps with original names and their whole contracts, the planner, its search, the goal.

    Its ``status`` is ``solved``, or ``unreachable`` with the ``reason`` when the arm cannot run the plan.
    """
    search: JsonObject = {"search": "optimal" if report.result.optimal else "satisficing"}
    if report.result.note:
        search["search_note"] = report.result.note
    refused = {"reason": report.reason} if report.result.status == PlanStatus.UNREACHABLE else {}
    return {
        "format": "onedemo-plan",
        "version": 1,
        "status": report.status,
        **refused,
        "planner": report.result.planner,
        **search,
        "goal": [g.pddl() for g in report.task.problem.goal],
        "steps": [
            {
                "skill": s.skill,
                "args": list(s.original_args),
                "pddl": s.pddl(),
                "contract": contract_json(report.task.domain.action(s.skill)),
            }
            for s in report.result.steps
        ],
    }


def write_plan_folder(
    out: Path | str,
    report: PlanReport,
    init: Scene,
    goal: Scene | None,
    relations: str | None = None,
    cell: CellFile | None = None,
    library: Sequence[Skill] = (),
) -> list[Path]:
    """Writes the output folder (:func:`render_plan_folder`) and returns the written paths, sorted.

    Raises:
        InputError: The folder cannot be written.
    """
    out = Path(out)
    files = render_plan_folder(report, init, goal, relations, cell, library)
    try:
        for name in OWNED_FILES:
            if name not in files:
                (out / name).unlink(missing_ok=True)
        for name, text in sorted(files.items()):
            write_atomic(out / name, text)
    except OSError as err:
        raise InputError(str(out), 0, f"expected a writable output folder, found {err.strerror or err}") from err
    return sorted(out / name for name in files)


def step_words(step: Step, skill: Skill) -> str:
    """A step in words: what holds afterwards, with the objects' original names."""
    words = default_predicates(close_to=True).words()
    binding = {p.var: original_name(a) for p, a in zip(skill.parameters, step.args, strict=True)}
    told = []
    for lit in skill.effects:
        if lit.negated:
            continue
        names = [repr(binding[a]) for a in lit.args]
        template = words.get(lit.label)
        told.append(template.format(*names) if template else f"{lit.label}({', '.join(names)})")
    args = ", ".join(repr(binding[p.var]) for p in skill.parameters)
    return f"{skill.name}({args}): afterwards " + ("; ".join(told) if told else "nothing new holds")


def read_plan_skills(folder: Path | str) -> tuple[Skill, ...] | None:
    """The skill records a plan folder carries (``skills.json``), each checked as a library's; ``None`` without one.

    Raises:
        LibraryError: The file is not a list of valid skill records; the message names the field.
    """
    path = Path(folder) / SKILLS_FILE
    if not path.is_file():
        return None
    document = read_json(path, LibraryError)
    if not isinstance(document, dict) or document.get("format") != SKILLS_FORMAT:
        raise LibraryError(str(path), 0, f"expected the plan's skills (format {SKILLS_FORMAT!r}), found another file")
    if document.get("version") != 1:
        raise LibraryError(str(path), 0, f"field 'version': expected 1, found {describe(document.get('version'))}")
    records = document.get("skills")
    if not isinstance(records, list):
        raise LibraryError(str(path), 0, f"field 'skills': expected a list, found {describe(records)}")
    skills = []
    for i, record in enumerate(records):
        try:
            skills.append(skill_from_json(record))
        except RecordError as err:
            raise LibraryError(str(path), 0, f"skills[{i}]: {err}") from err
    names = [skill.name for skill in skills]
    if len(set(names)) != len(names):
        raise LibraryError(str(path), 0, "field 'skills': expected distinct skill names, found a repeated one")
    return tuple(sorted(skills, key=lambda skill: skill.name))
