"""``onedemo demo [--out DIR] [--seed S] [--camera]``: the main job on the built-in cell, from teaching to physics.

The four stages (teach, learn, plan, execute) are :mod:`onedemo.app.demo`; this module parses and prints them.
Exit 0 when the goal is reached, 1 when planning or execution fails.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import TYPE_CHECKING

from rich.console import Console
from rich.markup import escape
from rich.text import Text

from onedemo.app import demo
from onedemo.app.plan import read_cell, step_words
from onedemo.cli.learn import print_skill
from onedemo.cli.output import Output

if TYPE_CHECKING:
    from onedemo.app.scenarios import CameraTeaching


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``demo``."""
    parser.add_argument("--out", type=Path, default=Path("demo-out"), metavar="DIR", help="output folder")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the teacher's variation and noise")
    parser.add_argument("--no-images", action="store_true", help="do not render images")
    parser.add_argument(
        "--camera", action="store_true", help="teach and observe through the simulated ArUco camera, not exact poses"
    )
    parser.add_argument(
        "--cell", type=Path, metavar="FILE", help="the robot cell (cell.yaml: gripper outputs, speed caps, TCP, robot)"
    )


def run(args: argparse.Namespace) -> int:
    """Runs the four stages and prints each."""
    from onedemo.cli.simulate import print_result  # MuJoCo is imported only when the demo runs

    console = Console(highlight=False, soft_wrap=True)
    output = Output(out=console, err=console)
    out: Path = args.out
    cell = read_cell(args.cell)  # a bad cell file is refused before anything runs
    started = time.perf_counter()

    banner(console, "[bold]1. teach[/bold]: the virtual teacher demonstrates four skills in the physics cell")
    taught = demo.teach(out, args.seed, args.camera)
    timings = [("teach: the demonstration in the physics cell", time.perf_counter() - started)]
    if taught.camera is None:
        console.print(
            f"demonstrated unstack, place, pick and stack (σ 2 mm, 1°, 2 % dropped); wrote {escape(str(taught.log))}"
        )
    else:
        _print_camera(console, out, taught.camera, taught.camera_agrees)

    banner(console, "[bold]2. learn[/bold]: one skill per segment")
    mark = time.perf_counter()
    library = demo.learn(out, list(taught.skills.values()), cell)
    timings.append(("learn: the skills written as a library", time.perf_counter() - mark))
    for skill in taught.skills.values():
        print_skill(output, skill, library.path)

    banner(
        console, "[bold]3. plan[/bold]: reverse the tower yellow/red/green on spot_1 onto spot_3 (never demonstrated)"
    )
    mark = time.perf_counter()
    plan = demo.plan_tower(out, library, args.camera, cell)
    timings.append(("plan: the planner's search", plan.planned.report.result.time_s))
    timings.append(("plan: grounding, search, validation and the plan folder", time.perf_counter() - mark))
    if plan.camera_errors_m is not None:
        console.print(
            f"initial scene seen by the camera: {len(plan.camera_errors_m)} of {len(demo.INIT_TOWER)} cubes located, "
            f"largest error {1000 * max(plan.camera_errors_m, default=0.0):.1f} mm"
        )
    report = plan.planned.report
    if not report.is_solved:
        console.print(f"[bold red]no plan[/bold red]: {escape(report.reason)}")
        return 1
    by_name = {s.name: s for s in report.assembly.skills}
    search = "optimal: no shorter plan exists" if report.result.optimal else "satisficing: the first plan found"
    console.print(f"plan of {len(report.result.steps)} steps by {report.result.planner} ({search}), validated:")
    if report.result.note:
        console.print(f"[yellow]note[/yellow]: {escape(report.result.note)}")
    for i, step in enumerate(report.result.steps, start=1):
        console.print(f"  {i}. {escape(step_words(step, by_name[step.skill]))}")
    console.print(f"wrote {escape(str(plan.planned.folder))}/ (plan.json, program.drl, program.script, …)")

    banner(console, "[bold]4. execute[/bold]: program.drl in the physics cell, every step checked")
    result = demo.execute(plan, library, not args.no_images, timings)
    print_result(output, result, plan.planned.folder)
    if result.report is not None:
        console.print(f"[bold]open {escape(str(result.report))}[/bold] to see the run: scenes, plan, checks, timings")
    console.print(f"[bold]done[/bold] in {time.perf_counter() - started:.1f} s wall time")
    return 0 if result.reached else 1


def banner(console: Console, title: str) -> None:
    """A stage's title as a rule across the terminal, or, when the title is wider, a rule and the title wrapped.

    ``Console.rule`` cuts a long title mid-word with an ellipsis; on a narrow terminal the title is printed on its
    own lines instead, broken between words.
    """
    if Text.from_markup(title).cell_len + 6 <= console.width:
        console.rule(title)
        return
    console.rule()
    console.print(title, soft_wrap=False, overflow="fold")


def _print_camera(console: Console, out: Path, camera: CameraTeaching, agrees: bool) -> None:
    timing = camera.timing
    console.print(
        f"demonstrated unstack, place, pick and stack before a 1280x720 camera: {timing.frames} frames at 10 Hz, "
        f"rendered in {timing.render_s:.1f} s and detected in {timing.detect_s:.1f} s "
        f"({timing.frames_per_s:.0f} frames/s)"
    )
    for name, report in sorted(camera.tracks.items()):
        console.print(
            f"  {escape(name)}: seen in {report.seen} frames, kept {report.kept} "
            f"(dropped {report.dropped_reprojection} for reprojection, {report.dropped_jumps} for jumps)"
        )
    verdict = "the same as" if agrees else "[bold red]not[/bold red] the same as"
    console.print(f"skills learned through the camera are {verdict} those from the exact log (truth.jsonl)")
    console.print(f"wrote {escape(str(out))}/teach.jsonl (through the camera), truth.jsonl, camera.yaml, markers.yaml")
