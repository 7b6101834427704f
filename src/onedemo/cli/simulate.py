"""``onedemo simulate DIR [--library LIB] [--closed-loop] [--faults KINDS] [--fault-seed S] [--recover]``.

A thin layer over :func:`onedemo.app.simulate.simulate_folder`: prints every step with its checks, the goal
verdict and the files written. ``--closed-loop`` gives each skill its frame objects' poses as measured in the
cell just before it runs, instead of the poses the program predicted at planning time (a camera in the loop).
``--faults slip,nudge,move,topple`` injects seeded faults (``--fault-seed``) and runs monitored, replanning from
the observed scene after each deviation (at most ``--attempts`` times) with the library of ``--library`` (or the
skills ``onedemo plan`` copied into the folder);
``--recover`` does the same without injecting anything. Every recovery is printed in words with its facts.
``--report`` also writes ``DIR/report.html`` (:mod:`onedemo.app.run_report`).
Exit 0 when every step passed its checks and the goal holds, 1 when not (the
failed step and fact are printed), 2 on bad input.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from onedemo.cli.output import Output, add_output_arguments, said
from onedemo.errors import InputError
from onedemo.jsonfile import JsonObject
from onedemo.library import load_library

if TYPE_CHECKING:  # MuJoCo is imported only when a simulation runs, so that other commands never need it
    from onedemo.app.simulate import SimulationResult

_FAULT_KEYS = ("kind", "step", "words")
"""What the document keeps of each fault injected (``final.json`` has the time and the objects too)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``simulate``."""
    parser.add_argument("folder", type=Path, metavar="DIR", help="output folder of `onedemo plan`")
    parser.add_argument(
        "--library", type=Path, metavar="LIB", help="check the steps against this library (default: plan.json's)"
    )
    parser.add_argument("--no-images", action="store_true", help="do not render start.png and end.png")
    parser.add_argument(
        "--save-model",
        type=Path,
        metavar="FILE",
        help="write the cell's MJCF at the init scene to FILE (MuJoCo loads it; its keyframe 'init' holds the arm)",
    )
    parser.add_argument(
        "--closed-loop",
        action="store_true",
        help="re-measure each skill's frame objects in the cell before it runs (default: the program's poses)",
    )
    parser.add_argument(
        "--faults",
        default=None,
        metavar="KINDS",
        help="inject seeded faults, comma-separated among slip, nudge, move, topple, and recover from them "
        "(replans with --library, or the skills the plan folder carries)",
    )
    parser.add_argument("--fault-seed", type=int, default=0, metavar="S", help="seed of the faults (0)")
    parser.add_argument("--recover", action="store_true", help="monitor and recover without injecting faults")
    parser.add_argument("--attempts", type=int, default=3, metavar="N", help="replans at most per run")
    parser.add_argument(
        "--report", action="store_true", help="also write DIR/report.html: the run on one page to open in a browser"
    )
    add_output_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Simulates the folder and prints the report."""
    from onedemo.app.recovery import RecoveryConfig
    from onedemo.app.run_report import ReportRequest
    from onedemo.app.simulate import simulate_folder
    from onedemo.robot.executor import ExecutorConfig
    from onedemo.sim.faults import parse_fault_kinds

    output = Output.of(args)
    faults = None
    if args.faults is not None:
        try:
            faults = parse_fault_kinds(args.faults)
        except ValueError as err:
            raise InputError("--faults", 0, str(err)) from err
    if args.attempts < 0:
        raise InputError("--attempts", 0, f"expected 0 or more replans, found {args.attempts}")
    skills = load_library(args.library).skills if args.library is not None else None
    config = ExecutorConfig(live_frames=args.closed_loop)
    result = simulate_folder(
        args.folder,
        skills,
        config,
        images=not args.no_images,
        faults=faults,
        fault_seed=args.fault_seed,
        recover=args.recover,
        recovery=RecoveryConfig(attempts=args.attempts),
        report=ReportRequest(f"onedemo simulate {args.folder}") if args.report else None,
        save_model=args.save_model,
    )
    output.document(result_json(result, args.closed_loop))
    print_result(output, result, args.folder, args.closed_loop)
    return 0 if result.reached else 1


def result_json(result: SimulationResult, closed_loop: bool) -> JsonObject:
    """The simulation as JSON: the verdict, each step with its failed checks, the unmet goal facts."""
    execution = result.execution
    return {
        "goal_reached": result.reached,
        "closed_loop": closed_loop,
        "reason": execution.reason,
        "failed_step": execution.failed_step,
        "steps": [
            {
                "index": step.index,
                "step": step.step,
                "status": step.status.value,
                "failed": [str(fact) for fact in step.failed],
                "t_start_s": step.t_start_s,
                "t_end_s": step.t_end_s,
            }
            for step in execution.steps
        ],
        "unmet": list(result.unmet),
        "images": [p.name for p in result.images],
        "sim_time_s": execution.sim_time_s,
        **(
            {}
            if execution.stop is None
            else {"stop": execution.stop.to_json(execution.failed_step, execution.stop_line)}
        ),
        **(_monitored(result) if result.monitored else {}),
    }


def _monitored(result: SimulationResult) -> JsonObject:
    """The recoveries, the faults (only their kind, step and words) and what a person must do."""
    from onedemo.app.simulate import monitored_json

    monitored = monitored_json(result)
    faults = [{key: fault[key] for key in _FAULT_KEYS} for fault in monitored["faults"]]
    return {"recoveries": monitored["recoveries"], "faults": faults, "person": monitored["person"]}


def print_result(output: Output, result: SimulationResult, folder: Path, closed_loop: bool = False) -> None:
    """Prints the steps and the verdict (stdout) and the written files (stderr)."""
    from onedemo.robot.executor import Status

    execution = result.execution
    for step in execution.steps:
        mark = "[green]ok[/green]" if step.status is Status.COMPLETED else f"[red]{step.status.value}[/red]"
        output.result(f"  {step.index}. {said(step.step)}  {mark}  (t = {step.t_start_s:.2f}..{step.t_end_s:.2f} s)")
        for fact in step.failed:
            output.result(f"     [red]{said(fact)}[/red]")
    for injected in result.injected:
        output.result(f"  [yellow]fault[/yellow] at step {injected.step}: {said(injected.words)}")
    for recovery in result.recoveries:
        output.result(
            f"  [yellow]recovery[/yellow] ({recovery.fault}, step {recovery.step}, t = {recovery.t_s:.2f} s, "
            f"{recovery.outcome}): {said(recovery.words)}"
        )
        for line in recovery.diagnosis:
            output.result(f"     {said(line)}")
    if execution.stop is not None:
        output.result(
            f"[bold red]protective stop[/bold red] ({execution.stop.kind}) at line {execution.stop_line}: "
            f"{said(execution.stop.words)}"
        )
    if result.person is not None:
        output.result(f"[bold red]a person must act[/bold red]: {said(result.person)}")
    loop = "closed loop, frames re-measured before each skill" if closed_loop else "open loop, poses as planned"
    output.result(
        f"executed {len(execution.steps)} {'step' if len(execution.steps) == 1 else 'steps'} ({loop}): "
        f"{said(execution.reason)} "
        f"({execution.sim_time_s:.1f} s simulated in {execution.wall_time_s:.2f} s)"
    )
    if result.reached:
        held = "the goal fact holds" if len(result.goal) == 1 else f"all {len(result.goal)} goal facts hold"
        output.result(f"[bold green]goal reached[/bold green]: {held}")
    else:
        output.result(
            f"[bold red]goal not reached[/bold red]: {len(result.unmet)} of {len(result.goal)} goal facts fail"
        )
        for unmet in result.unmet:
            output.result(f"  [red]{said(unmet)}[/red]")
    names = ["final.json", *(p.name for p in result.images)]
    names += [result.report.name] if result.report is not None and result.report.parent == folder else []
    output.note(f"wrote {said(folder)}/ ({', '.join(names)})")
    if result.note:
        output.note(f"[yellow]no images[/yellow]: {said(result.note)}")
