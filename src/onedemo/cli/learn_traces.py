"""``onedemo learn-traces TRAJ… --problems PROB… --out DOMAIN.pddl``: action models from symbolic trajectories.

Reads AMLGym trajectories and the problems that type their objects (one per trajectory, or one for all), and
optionally a domain whose types, constants, predicates and action signatures the learned domain then uses
(``--signature``). Learns one schema per action label (:mod:`onedemo.traces.learn`) and writes the domain
(deterministic text, written atomically); prints each action with its rules.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from onedemo.cli.output import Output, add_output_arguments, said
from onedemo.jsonfile import write_atomic
from onedemo.skill.model import METHOD_NAMES
from onedemo.traces.domain_text import format_learned_domain
from onedemo.traces.learn import learn_files


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``learn-traces``."""
    parser.add_argument("trajectories", nargs="+", type=Path, metavar="TRAJ", help="AMLGym trajectory files")
    parser.add_argument(
        "--problems",
        nargs="+",
        type=Path,
        required=True,
        metavar="PROB",
        help="PDDL problems typing the objects: one per trajectory in the same order, or one for all",
    )
    parser.add_argument("--out", type=Path, required=True, metavar="DOMAIN.pddl", help="the learned domain")
    parser.add_argument(
        "--signature", type=Path, metavar="DOMAIN.pddl", help="a domain giving types, predicates and action signatures"
    )
    parser.add_argument("--method", choices=METHOD_NAMES, default="default", help="the learning rules")
    parser.add_argument(
        "--no-inequalities", action="store_true", help="leave out (not (= ?a ?b)) preconditions (for scoring)"
    )
    add_output_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Learns the domain and writes it."""
    output = Output.of(args)
    domain = learn_files(
        args.trajectories, args.problems, args.signature, args.method, inequalities=not args.no_inequalities
    )
    text = format_learned_domain(domain)
    write_atomic(args.out, text)
    output.document(
        {
            "domain": str(args.out),
            "method": domain.method,
            "transitions": domain.transitions,
            "actions": [
                {
                    "name": a.name,
                    "parameters": [list(p) for p in a.parameters],
                    "transitions": a.schema.transitions,
                    "rules": list(a.rules),
                    "notes": list(a.notes),
                }
                for a in domain.actions
            ],
            "unobserved": list(domain.unobserved),
        }
    )
    output.result(
        f"{len(domain.actions)} action(s) from {domain.transitions} transition(s) of {domain.trajectories}"
        f" trajectory(ies), method {domain.method}, written to {said(args.out)}"
    )
    for action in domain.actions:
        params = " ".join(f"?{v} - {t}" for v, t in action.parameters)
        output.result(f"  {said(action.name)} ({said(params)}): {action.schema.transitions} transition(s)")
        for note in action.notes:
            output.result(f"    {said(note)}")
    if domain.unobserved:
        output.note(f"not in any transition, so not learned: {said(', '.join(domain.unobserved))}")
    return 0
