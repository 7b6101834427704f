"""``onedemo learn LOG… --library LIB``: learn every segment of the logs into the library, and print each skill.

The learning itself is :func:`onedemo.app.learn.learn_into_library`; this module parses and prints.
"""

from __future__ import annotations

import argparse
from collections import Counter
from collections.abc import Mapping
from pathlib import Path

from rich.console import Console
from rich.markup import escape

from onedemo.app.learn import Learned, learn_into_library
from onedemo.planning.pddl import format_action
from onedemo.scene.predicates import default_predicates
from onedemo.skill.conditions import METHODS
from onedemo.skill.explain import describe, literal_words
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
    parser.add_argument(
        "--method",
        choices=sorted(METHODS),
        default="default",
        help="default: the paper's rules made safe (the gripper always takes part, a pick-and-place moves "
        "relative to the cube then to the target, further demonstrations refine a skill); "
        "paper: the paper's rules exactly (default: %(default)s)",
    )
    parser.add_argument(
        "--refine", metavar="SKILL", help="a further demonstration of this skill: keep what every demonstration needs"
    )
    parser.add_argument(
        "--predicates",
        type=Path,
        metavar="FILE",
        help="user relations (YAML) on top of the default predicates; the library keeps a copy",
    )


def run(args: argparse.Namespace) -> int:
    """Learns and prints each skill."""
    console = Console(highlight=False, soft_wrap=True)
    result = learn_into_library(
        args.logs,
        args.library,
        args.name,
        args.split,
        METHODS[args.method],
        refine_target=args.refine,
        predicates_file=args.predicates,
    )
    if len(args.name) > len(result.learned):
        console.print(
            f"[yellow]warning[/yellow]: {len(args.name)} --name given for {len(result.learned)} segment(s); "
            f"unused: {', '.join(args.name[len(result.learned) :])}"
        )
    if not result.learned:
        console.print("no start/stop segment in the logs: nothing learned")
    words = {**default_predicates(close_to=True).words(), **result.library.predicates.words()}
    for item in result.learned:
        print_learned(console, item, args.library, words)
    counts = Counter(item.outcome for item in result.learned)
    done = ", ".join(f"{n} {OUTCOME_WORDS[o]}" for o, n in sorted(counts.items()))
    console.print(f"{len(result.library.skills)} skill(s) in {escape(str(args.library))} ({done})")
    return 0


OUTCOME_WORDS = {"known": "already learned", "new": "new", "refined": "refined", "replaced": "learned again"}


def print_learned(console: Console, item: Learned, library: Path, words: Mapping[str, str]) -> None:
    """Prints what became of one segment, then the skill."""
    skill = item.skill
    if item.outcome == "replaced":
        console.print(f"[dim]this segment was learned before: {skill.name} is replaced, not copied[/dim]")
    elif item.outcome == "known":
        console.print(f"[dim]this segment is already one of {skill.name}'s demonstrations: nothing to do[/dim]")
        return
    elif item.outcome == "refined":
        n = len(skill.provenance)
        console.print(f"a further demonstration of {skill.name}: refined, now from {n} demonstrations")
        for lit in item.dropped:
            console.print(f"  it no longer needs {escape(literal_words(lit, words))}  [dim]{escape(lit.pddl())}[/dim]")
    if item.differs:
        console.print(f"[yellow]learned as a skill of its own[/yellow]: {escape(item.differs)}")
    print_skill(console, skill, library, words)


def print_skill(console: Console, skill: Skill, library: Path, words: Mapping[str, str] | None = None) -> None:
    """Prints a learned skill: words, PDDL, frame and files."""
    source = skill.provenance[0]
    console.print(
        f"[bold]{skill.name}[/bold]  (segment {source.segment} of {source.log}, "
        f"t = {source.t_start_s:.2f}..{source.t_stop_s:.2f} s)"
    )
    for line in describe(skill, words):
        console.print(f"  {escape(line)}")
    for i, frame in enumerate(skill.frames, start=1):
        part = f" (part {i} of {len(skill.frames)})" if len(skill.frames) > 1 else ""
        console.print(f"  frame{part}: {frame.branch} — {frame.reason}")
        if frame.facts:
            console.print(f"         because {' and '.join(frame.facts)}")
    for warning in skill.warnings:
        console.print(f"  [yellow]note[/yellow]: {escape(warning)}")
    for line in format_action(skill):
        console.print(f"  [dim]{line}[/dim]")
    console.print(f"  wrote {library / 'skills' / (skill.name + '.json')}, {skill.name}.drl; {library / 'domain.pddl'}")
