"""``onedemo plan --library LIB --init SCENE --goal SCENE --out DIR``: plan with taught skills.

Plans into the output folder (:func:`onedemo.app.plan.plan_into_folder`) and prints the plan as numbered steps
in words.
Exit 0 with a valid plan, 1 when there is none (the reason is printed, in words and in PDDL), 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rich.console import Console
from rich.markup import escape

from onedemo.app.plan import plan_into_folder, step_words
from onedemo.planning.planners import DEFAULT_PLANNER, PLANNERS
from onedemo.planning.session import DEFAULT_TIMEOUT_S


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``plan``."""
    parser.add_argument("--library", required=True, type=Path, metavar="LIB", help="skill library folder")
    parser.add_argument("--init", required=True, type=Path, metavar="SCENE", help="initial scene (or log)")
    parser.add_argument("--goal", type=Path, metavar="SCENE", help="goal scene (or log)")
    parser.add_argument("--goal-facts", metavar="FACTS", help='goal as PDDL facts, e.g. "(is_stacked_on red green)"')
    parser.add_argument("--goal-all", action="store_true", help="keep the gripper's state in the goal too")
    parser.add_argument("--out", required=True, type=Path, metavar="DIR", help="output folder")
    parser.add_argument("--planner", choices=sorted(PLANNERS), default=DEFAULT_PLANNER, help="planner to use")
    parser.add_argument("--optimal", action="store_true", help="ask for a shortest plan")
    parser.add_argument("--timeout-s", type=float, default=DEFAULT_TIMEOUT_S, metavar="S", help="planner time limit")


def run(args: argparse.Namespace) -> int:
    """Plans and writes the output folder."""
    console = Console(highlight=False, soft_wrap=True)
    report = plan_into_folder(
        args.library,
        args.init,
        args.out,
        args.goal,
        args.goal_facts,
        planner=args.planner,
        timeout_s=args.timeout_s,
        optimal=args.optimal,
        include_all=args.goal_all,
    ).report
    for merge in report.assembly.merges:
        console.print(f"merged {', '.join(merge.merged)} into {merge.kept} (same conditions up to renaming)")
    if not report.is_solved:
        print(f"no plan: {report.reason}", file=sys.stderr)
        for line in report.diagnosis.lines()[1:] if report.diagnosis else []:
            print(f"  {line}", file=sys.stderr)
        console.print(f"wrote {escape(str(args.out))}/ (problem.pddl, diagnosis.txt, planner.log)")
        return 1
    skills = {s.name: s for s in report.assembly.skills}
    steps = report.result.steps
    console.print(f"plan of {len(steps)} step(s) by {report.result.planner}, validated:")
    for i, step in enumerate(steps, start=1):
        console.print(f"  {i}. {escape(step_words(step, skills[step.skill]))}")
    console.print(f"wrote {escape(str(args.out))}/ (plan.txt, plan.json, program.drl, program.script, problem.pddl)")
    return 0
