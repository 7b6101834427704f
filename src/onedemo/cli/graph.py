"""``onedemo graph LOG --at T --out FILE``: draw the semantic network at time T."""

from __future__ import annotations

import argparse
from pathlib import Path

from onedemo.app.look import draw_network_at


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``graph``."""
    parser.add_argument("log", type=Path, metavar="LOG", help="demonstration log (.jsonl)")
    parser.add_argument("--at", type=float, required=True, metavar="T", help="time in seconds")
    parser.add_argument("--out", type=Path, required=True, metavar="FILE", help="output .png or .svg")


def run(args: argparse.Namespace) -> int:
    """Draws the network."""
    network = draw_network_at(args.log, args.at, args.out)
    print(f"wrote {args.out} ({len(network.nodes)} nodes, {len(network.facts)} triplets at t = {network.t_s:.2f} s)")
    return 0
