"""``onedemo show LIB``: list the skills of a library with their conditions in plain words.

The skills are shown as the planner sees them (:func:`onedemo.planning.assembly.assemble`): skills equal up
to parameter renaming appear once, listing every demonstration they came from and the names merged into
them; a skill that needs more than another for the same effects says which one subsumes it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.console import Console
from rich.markup import escape

from onedemo.library import load_library
from onedemo.planning.assembly import assemble
from onedemo.scene.predicates import default_predicates
from onedemo.skill.explain import describe


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``show``."""
    parser.add_argument("library", type=Path, metavar="LIB", help="skill library folder")


def run(args: argparse.Namespace) -> int:
    """Prints every kept skill with the demonstrations it came from."""
    console = Console(highlight=False, soft_wrap=True)
    library = load_library(args.library)
    assembly = assemble(library.skills)
    words = {**default_predicates(close_to=True).words(), **library.predicates.words()}
    kept = len(assembly.skills)
    console.print(f"{len(library.skills)} skill(s) in {escape(str(args.library))}, {kept} after merging duplicates")
    for skill in assembly.skills:
        sources = ", ".join(
            f"{p.log} segment {p.segment} ({p.t_start_s:.2f}-{p.t_stop_s:.2f} s)" for p in skill.provenance
        )
        count = len(skill.provenance)
        console.print(
            f"[bold]{skill.name}[/bold]  ({skill.method} method, {count} demonstration{'s' if count > 1 else ''}) "
            f"from {escape(sources)}"
        )
        merged = assembly.merged_into(skill.name)
        if merged:
            console.print(f"  merges {', '.join(merged)} (the same conditions and effects up to parameter renaming)")
        for by in assembly.subsumers(skill.name):
            console.print(f"  subsumed by {by} (same effects, fewer preconditions)")
        for line in describe(skill, words):
            console.print(f"  {escape(line)}")
        console.print(f"  frame: {skill.frame.branch} ({skill.frame.var or 'world'}), {len(skill.waypoints)} waypoints")
    return 0
