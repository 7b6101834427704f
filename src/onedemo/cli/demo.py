"""``onedemo demo [--out DIR] [--seed S]``: the main job on the built-in cell, from teaching to physics.

1. **Teach**: in the paper's Fig. 6 cell (green on yellow on spot_1, red on spot_2) the virtual teacher
   demonstrates unstack, place, pick and stack once each in MuJoCo, recorded at 30 Hz with camera noise.
2. **Learn**: one skill per segment, written as a library (``DIR/library``), each printed with its conditions.
3. **Plan**: a rearrangement nobody demonstrated — the tower yellow/red/green on spot_1 reversed onto spot_3 —
   with the learned skills (``DIR/plan``, as ``onedemo plan`` writes it).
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
from onedemo.library import save_library
from onedemo.planning.folder import step_words, write_plan_folder
from onedemo.planning.session import plan_scenes
from onedemo.scene.files import write_scene

INIT_TOWER = ("yellow", "red", "green")
GOAL_SPOT = "spot_3"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``demo``."""
    parser.add_argument("--out", type=Path, default=Path("demo-out"), metavar="DIR", help="output folder")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the teacher's variation and noise")
    parser.add_argument("--no-images", action="store_true", help="do not render images")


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
    skills = teach_in_physics(log, np.random.default_rng(args.seed), names=None)
    console.print(f"demonstrated unstack, place, pick and stack (σ 2 mm, 1°, 2 % dropped); wrote {escape(str(log))}")

    console.rule("[bold]2. learn[/bold]: one skill per segment")
    library = save_library(out / "library", list(skills.values()))
    for skill in skills.values():
        print_skill(console, skill, library.path)

    console.rule("[bold]3. plan[/bold]: reverse the tower yellow/red/green on spot_1 onto spot_3 (never demonstrated)")
    init = scene_of(*tower_poses(INIT_TOWER, "spot_1"), source=str(out / "init.json"))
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
