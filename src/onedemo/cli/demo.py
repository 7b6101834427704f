"""``onedemo demo [--out DIR] [--seed S] [--camera]``: the main job on the built-in cell, from teaching to physics.

1. **Teach**: in the paper's Fig. 6 cell (green on yellow on spot_1, red on spot_2) the virtual teacher
   demonstrates unstack, place, pick and stack once each in MuJoCo, recorded at 30 Hz with camera noise. With
   ``--camera`` the cubes carry ArUco tags and the log is what the cell's fixed 1280x720 camera sees: frames
   rendered at 10 Hz, tags detected and located by onedemo's vision pipeline, tracks filtered
   (:func:`onedemo.sim.scenarios.teach_through_camera`); ``DIR/camera.yaml`` and ``DIR/markers.yaml`` describe
   the camera and the tags, ``DIR/truth.jsonl`` is the exact log of the same demonstration, and the skills
   learned from both are compared.
2. **Learn**: one skill per segment, written as a library (``DIR/library``), each printed with its conditions.
3. **Plan**: a rearrangement nobody demonstrated — the tower yellow/red/green on spot_1 reversed onto spot_3 —
   with the learned skills (``DIR/plan``, as ``onedemo plan`` writes it). With ``--camera`` the initial scene is
   what the camera sees of the tower in the tagged cell.
4. **Execute**: the generated DRL program runs in the physics cell with every precondition and effect checked,
   and the final scene is judged against the goal (``DIR/plan/final.json``, ``start.png``, ``end.png``).

Exit 0 when the goal is reached, 1 when planning or execution fails.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.markup import escape

from onedemo.cli.learn import print_skill
from onedemo.jsonfile import write_atomic
from onedemo.library import save_library
from onedemo.planning.folder import step_words, write_plan_folder
from onedemo.planning.pddl import format_action
from onedemo.planning.session import plan_scenes
from onedemo.scene.files import Scene, write_scene
from onedemo.skill.model import Skill

INIT_TOWER = ("yellow", "red", "green")
GOAL_SPOT = "spot_3"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``demo``."""
    parser.add_argument("--out", type=Path, default=Path("demo-out"), metavar="DIR", help="output folder")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the teacher's variation and noise")
    parser.add_argument("--no-images", action="store_true", help="do not render images")
    parser.add_argument(
        "--camera", action="store_true", help="teach and observe through the simulated ArUco camera, not exact poses"
    )


def run(args: argparse.Namespace) -> int:
    """Runs the four stages and prints each."""
    from onedemo.cli.simulate import print_result  # MuJoCo is imported only when the demo runs
    from onedemo.sim.folder import simulate_folder
    from onedemo.sim.scenarios import scene_of, teach_in_physics, tower_poses

    console = Console(highlight=False, soft_wrap=True)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()

    console.rule("[bold]1. teach[/bold]: the virtual teacher demonstrates four skills in the physics cell")
    log = out / "teach.jsonl"
    if args.camera:
        skills = _teach_through_camera(console, out, args.seed)
    else:
        skills = teach_in_physics(log, np.random.default_rng(args.seed), names=None)
        console.print(
            f"demonstrated unstack, place, pick and stack (σ 2 mm, 1°, 2 % dropped); wrote {escape(str(log))}"
        )

    console.rule("[bold]2. learn[/bold]: one skill per segment")
    library = save_library(out / "library", list(skills.values()))
    for skill in skills.values():
        print_skill(console, skill, library.path)

    console.rule("[bold]3. plan[/bold]: reverse the tower yellow/red/green on spot_1 onto spot_3 (never demonstrated)")
    init = scene_of(*tower_poses(INIT_TOWER, "spot_1"), source=str(out / "init.json"))
    if args.camera:
        init = _seen_by_camera(console, init)
    goal = scene_of(*tower_poses(tuple(reversed(INIT_TOWER)), GOAL_SPOT), source=str(out / "goal.json"))
    write_scene(out / "init.json", init)
    write_scene(out / "goal.json", goal)
    report = plan_scenes(library.skills, init, goal)
    plan_dir = out / "plan"
    write_plan_folder(plan_dir, report, init, goal)
    if not report.is_solved:
        console.print(f"[bold red]no plan[/bold red]: {escape(report.reason)}")
        return 1
    by_name = {s.name: s for s in report.assembly.skills}
    console.print(f"plan of {len(report.result.steps)} steps by {report.result.planner}, validated:")
    for i, step in enumerate(report.result.steps, start=1):
        console.print(f"  {i}. {escape(step_words(step, by_name[step.skill]))}")
    console.print(f"wrote {escape(str(plan_dir))}/ (plan.json, program.drl, program.script, …)")

    console.rule("[bold]4. execute[/bold]: program.drl in the physics cell, every step checked")
    result = simulate_folder(plan_dir, library.skills, images=not args.no_images)
    print_result(console, result, plan_dir)
    console.print(f"[bold]done[/bold] in {time.perf_counter() - started:.1f} s wall time")
    return 0 if result.reached else 1


def _teach_through_camera(console: Console, out: Path, seed: int) -> dict[str, Skill]:
    from onedemo.sim.scenarios import teach_through_camera
    from onedemo.vision.camera import write_camera

    taught = teach_through_camera(out / "teach.jsonl", out / "truth.jsonl", np.random.default_rng(seed), names=None)
    write_camera(out / "camera.yaml", taught.camera)
    write_atomic(out / "markers.yaml", taught.markers_yaml)
    timing = taught.timing
    console.print(
        f"demonstrated unstack, place, pick and stack before a 1280x720 camera: {timing.frames} frames at 10 Hz, "
        f"rendered in {timing.render_s:.1f} s and detected in {timing.detect_s:.1f} s "
        f"({timing.frames_per_s:.0f} frames/s)"
    )
    for name, report in sorted(taught.tracks.items()):
        console.print(
            f"  {escape(name)}: seen in {report.seen} frames, kept {report.kept} "
            f"(dropped {report.dropped_reprojection} for reprojection, {report.dropped_jumps} for jumps)"
        )
    same = [_essence(a) == _essence(b) for a, b in zip(taught.skills.values(), taught.truth.values(), strict=False)]
    verdict = (
        "the same as"
        if all(same) and len(taught.skills) == len(taught.truth)
        else "[bold red]not[/bold red] the same as"
    )
    console.print(f"skills learned through the camera are {verdict} those from the exact log (truth.jsonl)")
    console.print(f"wrote {escape(str(out))}/teach.jsonl (through the camera), truth.jsonl, camera.yaml, markers.yaml")
    return taught.skills


def _seen_by_camera(console: Console, init: Scene) -> Scene:
    from onedemo.sim.aruco import ArucoConfig
    from onedemo.sim.aruco_recorder import observe_scene
    from onedemo.sim.cell import Cell
    from onedemo.sim.mjcf import CellConfig

    cell = Cell.from_scene(init, CellConfig(aruco=ArucoConfig()))
    seen = observe_scene(cell, init.source)
    errors = [
        seen.observation.poses[n].distance_to(cell.object_pose(n)) for n in INIT_TOWER if n in seen.observation.poses
    ]
    console.print(
        f"initial scene seen by the camera: {len(errors)} of {len(INIT_TOWER)} cubes located, "
        f"largest error {1000 * max(errors, default=0.0):.1f} mm"
    )
    return seen


def _essence(skill: Skill) -> tuple[list[str], str, str | None]:
    return format_action(skill), skill.frame.branch, skill.frame.node
