"""``onedemo import-bag BAG --map topics.yaml --out LOG``: turn a ROS 2 bag into a demonstration log."""

from __future__ import annotations

import argparse
from pathlib import Path

from onedemo.demo.events import read_events
from onedemo.demo.log import write_log
from onedemo.rosbag.importer import import_bag
from onedemo.rosbag.topics import load_topic_map
from onedemo.scene.codec import Event


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``import-bag``."""
    parser.add_argument("bag", type=Path, metavar="BAG", help="a ROS 2 bag folder (sqlite3 or mcap storage)")
    parser.add_argument("--map", required=True, type=Path, metavar="YAML", help="topics.yaml: topics → objects")
    parser.add_argument("--out", required=True, type=Path, metavar="LOG", help="the demonstration log to write")
    parser.add_argument("--events", type=Path, metavar="FILE", help="button/gripper events instead of topics")


def run(args: argparse.Namespace) -> int:
    """Imports the bag and writes the log."""
    topics = load_topic_map(args.map)
    script = read_events(args.events) if args.events else None
    result = import_bag(args.bag, topics, script)
    write_log(args.out, result.header, result.records)
    frames = sum(1 for r in result.records if not isinstance(r, Event))
    segments = sum(1 for r in result.records if isinstance(r, Event) and r.kind == "start")
    print(f"wrote {args.out}: {frames} frames, {segments} segment(s) from {result.messages} messages")
    if result.skipped:
        print(f"  skipped {result.skipped} pose message(s): bad quaternion or frame not reachable through tf")
    return 0
