"""``onedemo plan --library LIB --init SCENE --goal SCENE --out DIR``: plan with taught skills.

Plans into the output folder (:func:`onedemo.app.plan.plan_into_folder`) and prints the plan as numbered steps
in words. By default the plan is a shortest one when the search for it is quick, else the first plan found, with
a note (:mod:`onedemo.planning.session`); ``--optimal`` and ``--satisficing`` force either search.
Exit 0 with a valid plan, 1 when there is none (the reason is printed, in words and in PDDL) or when the cell's arm
cannot run it (status ``unreachable``, the reason naming the step, the skill, the object and the limit), 2 on bad
input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from onedemo.app.plan import plan_into_folder, plan_json, step_words
from onedemo.cli.library_argument import add_library_arguments, library_of
from onedemo.cli.output import Output, add_output_arguments, said
from onedemo.planning.options import DEFAULT_TIMEOUT_S, PlanOptions
from onedemo.planning.planners import DEFAULT_PLANNER, PLANNERS


def positive_seconds(text: str) -> float:
    """A time limit: a finite number of seconds above zero."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, found {text!r}") from None
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a time limit above 0 s, found {text}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``plan``."""
    add_library_arguments(parser)
    parser.add_argument("--init", required=True, type=Path, metavar="SCENE", help="initial scene (or log)")
    parser.add_argument("--goal", type=Path, metavar="SCENE", help="goal scene (or log)")
    parser.add_argument("--goal-facts", metavar="FACTS", help='goal as PDDL facts, e.g. "(is_stacked_on red green)"')
    parser.add_argument("--goal-all", action="store_true", help="keep the gripper's state in the goal too")
    parser.add_argument("--out", required=True, type=Path, metavar="DIR", help="output folder")
    parser.add_argument(
        "--planner",
        choices=sorted(PLANNERS),
        default=DEFAULT_PLANNER,
        help="fast-downward: Fast Downward through unified-planning; fast-downward-driver: the same Fast Downward "
        "through its own driver, quicker for many small tasks (what `onedemo study` uses); pyperplan: a pure "
        "Python fallback",
    )
    search = parser.add_mutually_exclusive_group()
    search.add_argument(
        "--optimal",
        action="store_const",
        const=True,
        dest="optimal",
        help="only a shortest plan (A* with LM-cut), however long it takes within --timeout-s",
    )
    search.add_argument(
        "--satisficing",
        action="store_const",
        const=False,
        dest="optimal",
        help="the first plan found (lama-first), not necessarily the shortest",
    )
    parser.set_defaults(optimal=None)
    parser.add_argument(
        "--timeout-s", type=positive_seconds, default=DEFAULT_TIMEOUT_S, metavar="S", help="planner time limit, seconds"
    )
    parser.add_argument(
        "--cell", type=Path, metavar="FILE", help="the robot cell (cell.yaml: gripper outputs, speed caps, TCP, robot)"
    )
    add_output_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Plans and writes the output folder."""
    output = Output.of(args)
    outcome = plan_into_folder(
        library_of(args),
        args.init,
        args.out,
        args.goal,
        args.goal_facts,
        PlanOptions(args.planner, args.optimal, args.timeout_s),
        include_all=args.goal_all,
        cell=args.cell,
    )
    report = outcome.report
    for merge in report.assembly.merges:
        output.note(f"merged {said(', '.join(merge.merged))} into {said(merge.kept)} (same conditions up to renaming)")
    mode = "optimal, A* with LM-cut" if report.result.optimal else "satisficing, lama-first"
    document = {
        "status": report.status,
        "reason": report.reason,
        "planner": args.planner,
        "optimal": report.result.optimal,
        "folder": str(args.out),
        "diagnosis": report.diagnosis.lines() if report.diagnosis else [],
        "steps": [],
    }
    if report.status == "unreachable":
        output.document({**document, **plan_json(report)})
        if not output.json:
            print(f"the arm cannot run the plan: {report.reason}", file=sys.stderr)
        output.note(f"wrote {said(args.out)}/ (plan.json, diagnosis.txt, problem.pddl)")
        return 1
    if not report.is_solved:
        output.document(document)
        if not output.json:
            print(f"no plan: {report.reason}", file=sys.stderr)
            for line in report.diagnosis.lines()[1:] if report.diagnosis else []:
                print(f"  {line}", file=sys.stderr)
        output.note(f"wrote {said(args.out)}/ (problem.pddl, diagnosis.txt, planner.log)")
        return 1
    output.document({**document, **plan_json(report)})
    skills = {s.name: s for s in report.assembly.skills}
    steps = report.result.steps
    output.result(f"plan of {_steps(len(steps))} by {said(report.result.planner)} ({mode}), validated:")
    for i, step in enumerate(steps, start=1):
        output.result(f"  {i}. {said(step_words(step, skills[step.skill]))}")
    if report.result.note:
        output.note(f"note: {said(report.result.note)} (--optimal waits for the shortest one)")
    output.note(f"wrote {said(args.out)}/ (plan.txt, plan.json, program.drl, program.script, problem.pddl)")
    return 0


def _steps(count: int) -> str:
    return "1 step" if count == 1 else f"{count} steps"
