"""``onedemo learn LOG… --library LIB``: learn every segment of the logs into the library, and print each skill.

The learning itself is :func:`onedemo.app.learn.learn_into_library`; this module parses and prints.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.console import Console

from onedemo.app.learn import learn_into_library
from onedemo.planning.pddl import format_action
from onedemo.skill.explain import describe
from onedemo.skill.model import Skill


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``learn``."""
    parser.add_argument("logs", nargs="+", type=Path, metavar="LOG", help="demonstration logs (.jsonl)")
    parser.add_argument("--library", required=True, type=Path, metavar="LIB", help="skill library folder")
    parser.add_argument("--name", action="append", default=[], help="name of the next learned skill (repeatable)")
    parser.add_argument(
        "--split",
        action="store_true",
        help="cut segments at the gripper's closing and opening (automatic segmentation)",
    )


def run(args: argparse.Namespace) -> int:
    """Learns and prints each skill."""
    console = Console(highlight=False, soft_wrap=True)
    learned = learn_into_library(args.logs, args.library, args.name, args.split).learned
    if not learned:
        console.print("no start/stop segment in the logs: nothing learned")
    for skill in learned:
        print_skill(console, skill, args.library)
    return 0


def print_skill(console: Console, skill: Skill, library: Path) -> None:
    """Prints a learned skill: words, PDDL, frame and files."""
    source = skill.provenance[0]
    console.print(
        f"[bold]{skill.name}[/bold]  (segment {source.segment} of {source.log}, "
        f"t = {source.t_start_s:.2f}..{source.t_stop_s:.2f} s)"
    )
    for line in describe(skill):
        console.print(f"  {line}")
    console.print(f"  frame: {skill.frame.branch} — {skill.frame.reason}")
    if skill.frame.facts:
        console.print(f"         because {' and '.join(skill.frame.facts)}")
    for line in format_action(skill):
        console.print(f"  [dim]{line}[/dim]")
    console.print(f"  wrote {library / 'skills' / (skill.name + '.json')}, {skill.name}.drl; {library / 'domain.pddl'}")
