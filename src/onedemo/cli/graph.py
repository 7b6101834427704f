"""``onedemo graph LOG --at T --out FILE``: draw the semantic network at time T."""

from __future__ import annotations

import argparse
from pathlib import Path

from onedemo.demo.log import read_log
from onedemo.demo.segment import network_at
from onedemo.errors import InputError
from onedemo.view.network import draw_network


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``graph``."""
    parser.add_argument("log", type=Path, metavar="LOG", help="demonstration log (.jsonl)")
    parser.add_argument("--at", type=float, required=True, metavar="T", help="time in seconds")
    parser.add_argument("--out", type=Path, required=True, metavar="FILE", help="output .png or .svg")


def run(args: argparse.Namespace) -> int:
    """Draws the network."""
    if args.out.suffix.lower() not in (".png", ".svg"):
        raise InputError(str(args.out), 0, f"expected a .png or .svg output file, found {args.out.suffix or 'none'}")
    network = network_at(read_log(args.log), args.at)
    draw_network(network, args.out, title=f"{args.log.name} at t = {network.t_s:.2f} s")
    print(f"wrote {args.out} ({len(network.nodes)} nodes, {len(network.facts)} triplets at t = {network.t_s:.2f} s)")
    return 0
