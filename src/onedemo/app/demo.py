"""The main job on the built-in cell, from teaching to physics: the use case behind ``onedemo demo``.

1. :func:`teach`: in the paper's Fig. 6 cell (green on yellow on spot_1, red on spot_2) the virtual teacher
   demonstrates unstack, place, pick and stack once each in MuJoCo, recorded at 30 Hz with camera noise. With
   ``camera`` the cubes carry ArUco tags and the log is what the cell's fixed 1280x720 camera sees (frames rendered
   at 10 Hz, tags detected and located by onedemo's vision pipeline, tracks filtered:
   :func:`onedemo.app.scenarios.teach_through_camera`); ``DIR/camera.yaml`` and ``DIR/markers.yaml`` describe the
   camera and the tags, and ``DIR/truth.jsonl`` is the exact log of the same demonstration.
2. :func:`learn`: one skill per segment, written as a library (``DIR/library``).
3. :func:`plan_tower`: a rearrangement nobody demonstrated — the tower yellow/red/green on spot_1 reversed onto
   spot_3 — with the learned skills (``DIR/plan``, as ``onedemo plan`` writes it). With ``camera`` the initial
   scene is what the camera sees of the tower in the tagged cell.
4. :func:`execute`: the generated DRL program runs in the physics cell with every precondition and effect
   checked, and the final scene is judged against the goal (``DIR/plan/final.json``, ``start.png``, ``end.png``).
   ``DIR/report.html`` is the page of the run to open (:mod:`onedemo.app.run_report`), with the stages' timings.

MuJoCo is imported only inside the stages that need it, so importing this module stays cheap.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from onedemo.app.learn import save_skills
from onedemo.app.plan import CellFile, PlanFolder, write_plan_folder
from onedemo.jsonfile import write_atomic
from onedemo.library import Library
from onedemo.planning.pddl import format_action
from onedemo.planning.session import plan_scenes
from onedemo.scene.files import Scene, write_scene
from onedemo.skill.model import Skill

if TYPE_CHECKING:
    from onedemo.app.scenarios import CameraTeaching
    from onedemo.app.simulate import SimulationResult

CAMERA_FILES = ("truth.jsonl", "camera.yaml", "markers.yaml")
"""What a camera run of the demo adds to its folder."""

INIT_TOWER = ("yellow", "red", "green")
GOAL_SPOT = "spot_3"


@dataclass(frozen=True)
class Taught:
    """The outcome of :func:`teach`.

    Attributes:
        skills: Skill name → skill, in demonstration order.
        log: The log the skills were learned from.
        camera: What the camera recording measured (``None`` when taught from exact poses).
    """

    skills: dict[str, Skill]
    log: Path
    camera: CameraTeaching | None = None

    @property
    def camera_agrees(self) -> bool:
        """Whether the camera's skills are those of the exact log (true when there is no camera)."""
        if self.camera is None:
            return True
        ours, truth = list(self.camera.skills.values()), list(self.camera.truth.values())
        return len(ours) == len(truth) and all(_essence(a) == _essence(b) for a, b in zip(ours, truth, strict=True))


@dataclass(frozen=True)
class TowerPlan:
    """The outcome of :func:`plan_tower`: the tower's plan in its folder, and what the camera saw of the tower.

    Attributes:
        planned: The plan folder as ``onedemo plan`` writes it, with its planning report.
        camera_errors_m: With the camera: how far each located cube of the tower is from its true pose.
    """

    planned: PlanFolder
    camera_errors_m: tuple[float, ...] | None = None


def teach(out: Path, seed: int, camera: bool = False) -> Taught:
    """Stage 1: the virtual teacher demonstrates the four skills in ``out/teach.jsonl``, learned one per segment."""
    from onedemo.app.run_report import REPORT_FILE
    from onedemo.app.scenarios import teach_in_physics, teach_through_camera
    from onedemo.vision.camera import write_camera

    out.mkdir(parents=True, exist_ok=True)
    (out / REPORT_FILE).unlink(missing_ok=True)  # an earlier run's page would describe another run
    log = out / "teach.jsonl"
    rng = np.random.default_rng(seed)
    if not camera:
        for name in CAMERA_FILES:  # a camera run's files would not describe this run
            (out / name).unlink(missing_ok=True)
        return Taught(teach_in_physics(log, rng, names=None), log)
    taught = teach_through_camera(log, out / "truth.jsonl", rng, names=None)
    write_camera(out / "camera.yaml", taught.camera)
    write_atomic(out / "markers.yaml", taught.markers_yaml)
    return Taught(taught.skills, log, taught)


def learn(out: Path, skills: Sequence[Skill], cell: CellFile | None = None) -> Library:
    """Stage 2: the skills written as the library ``out/library`` (DRL files for ``cell``)."""
    return save_skills(out / "library", skills, cell=cell.config if cell is not None else None)


def plan_tower(out: Path, library: Library, camera: bool = False, cell: CellFile | None = None) -> TowerPlan:
    """Stage 3: plan the reversed tower onto spot_3 into ``out/plan`` (scenes in ``out/init.json``, ``goal.json``)."""
    from onedemo.app.scenarios import scene_of, tower_poses

    init = scene_of(*tower_poses(INIT_TOWER, "spot_1"), source=str(out / "init.json"))
    errors = None
    if camera:
        init, errors = _seen_by_camera(init)
    goal = scene_of(*tower_poses(tuple(reversed(INIT_TOWER)), GOAL_SPOT), source=str(out / "goal.json"))
    write_scene(out / "init.json", init)
    write_scene(out / "goal.json", goal)
    report = plan_scenes(library.skills, init, goal)
    folder = out / "plan"
    written = write_plan_folder(folder, report, init, goal, cell=cell, library=library.skills)
    return TowerPlan(PlanFolder(report, folder, tuple(written)), errors)


REPORT_TITLE = "onedemo demo: the tower yellow/red/green reversed onto spot_3"


def execute(
    plan: TowerPlan, library: Library, images: bool = True, timings: Sequence[tuple[str, float]] = ()
) -> SimulationResult:
    """Stage 4: the plan folder's program in the physics cell, every step checked, the goal judged.

    ``DIR/report.html`` (the folder above the plan's) shows the run, with ``timings`` of the stages before.
    """
    from onedemo.app.run_report import REPORT_FILE, ReportRequest
    from onedemo.app.simulate import simulate_folder

    folder = plan.planned.folder
    request = ReportRequest(REPORT_TITLE, tuple(timings), folder.parent / REPORT_FILE)
    return simulate_folder(folder, library.skills, images=images, report=request)


def _seen_by_camera(init: Scene) -> tuple[Scene, tuple[float, ...]]:
    from onedemo.sim.aruco import ArucoConfig
    from onedemo.sim.aruco_recorder import observe_scene
    from onedemo.sim.cell import Cell
    from onedemo.sim.mjcf import CellConfig

    cell = Cell.from_scene(init, CellConfig(aruco=ArucoConfig()))
    seen = observe_scene(cell, init.source)
    errors = tuple(
        seen.observation.poses[n].distance_to(cell.object_pose(n)) for n in INIT_TOWER if n in seen.observation.poses
    )
    return seen, errors


def _essence(skill: Skill) -> tuple[list[str], str, str | None]:
    return format_action(skill), skill.frame.branch, skill.frame.node
