"""``onedemo simulate DIR [--library LIB] [--closed-loop]``: execute a planned program in the cell, check the goal.

A thin layer over :func:`onedemo.app.simulate.simulate_folder`: prints every step with its checks, the goal
verdict and the files written. ``--closed-loop`` gives each skill its frame objects' poses as measured in the
cell just before it runs, instead of the poses the program predicted at planning time (a camera in the loop).
Exit 0 when every step passed its checks and the goal holds, 1 when not (the
failed step and fact are printed), 2 on bad input.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from rich.console import Console
from rich.markup import escape

from onedemo.library import load_library

if TYPE_CHECKING:  # MuJoCo is imported only when a simulation runs, so that other commands never need it
    from onedemo.app.simulate import SimulationResult


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``simulate``."""
    parser.add_argument("folder", type=Path, metavar="DIR", help="output folder of `onedemo plan`")
    parser.add_argument(
        "--library", type=Path, metavar="LIB", help="skill library (default: the conditions written in program.drl)"
    )
    parser.add_argument("--no-images", action="store_true", help="do not render start.png and end.png")
    parser.add_argument(
        "--closed-loop",
        action="store_true",
        help="re-measure each skill's frame objects in the cell before it runs (default: the program's poses)",
    )


def run(args: argparse.Namespace) -> int:
    """Simulates the folder and prints the report."""
    from onedemo.app.simulate import simulate_folder
    from onedemo.sim.executor import ExecutorConfig

    console = Console(highlight=False, soft_wrap=True)
    skills = load_library(args.library).skills if args.library is not None else None
    config = ExecutorConfig(live_frames=args.closed_loop)
    result = simulate_folder(args.folder, skills, config, images=not args.no_images)
    print_result(console, result, args.folder)
    return 0 if result.reached else 1


def print_result(console: Console, result: SimulationResult, folder: Path) -> None:
    """Prints the steps, the verdict and the written files."""
    from onedemo.sim.executor import Status

    execution = result.execution
    for step in execution.steps:
        mark = "[green]ok[/green]" if step.status is Status.COMPLETED else f"[red]{step.status.value}[/red]"
        console.print(f"  {step.index}. {escape(step.step)}  {mark}  (t = {step.t_start_s:.2f}..{step.t_end_s:.2f} s)")
        for fact in step.failed:
            console.print(f"     [red]{escape(str(fact))}[/red]")
    console.print(
        f"executed {len(execution.steps)} step(s): {escape(execution.reason)} "
        f"({execution.sim_time_s:.1f} s simulated in {execution.wall_time_s:.2f} s)"
    )
    if result.reached:
        console.print(f"[bold green]goal reached[/bold green]: all {len(result.goal)} goal facts hold")
    else:
        console.print(
            f"[bold red]goal not reached[/bold red]: {len(result.unmet)} of {len(result.goal)} goal facts fail"
        )
        for unmet in result.unmet:
            console.print(f"  [red]{escape(unmet)}[/red]")
    names = ["final.json", *(p.name for p in result.images)]
    console.print(f"wrote {escape(str(folder))}/ ({', '.join(names)})")
    if result.note:
        console.print(f"[yellow]no images[/yellow]: {escape(result.note)}")
