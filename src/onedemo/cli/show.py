"""``onedemo show LIB``: list the skills of a library with their conditions in plain words."""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.console import Console

from onedemo.library import load_library
from onedemo.skill.explain import describe


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``show``."""
    parser.add_argument("library", type=Path, metavar="LIB", help="skill library folder")


def run(args: argparse.Namespace) -> int:
    """Prints every skill."""
    console = Console(highlight=False, soft_wrap=True)
    library = load_library(args.library)
    console.print(f"{len(library.skills)} skill(s) in {args.library}")
    for skill in library.skills:
        sources = ", ".join(f"{p.log} segment {p.segment} ({p.t_start:.2f}-{p.t_stop:.2f} s)" for p in skill.provenance)
        console.print(f"[bold]{skill.name}[/bold]  from {sources}")
        for line in describe(skill):
            console.print(f"  {line}")
        console.print(f"  frame: {skill.frame.branch} ({skill.frame.var or 'world'}), {len(skill.waypoints)} waypoints")
    return 0
