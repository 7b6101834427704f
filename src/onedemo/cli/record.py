"""``onedemo record``: record a demonstration log from ArUco-tagged objects seen by a camera."""

from __future__ import annotations

import argparse
from pathlib import Path

from onedemo.app.record import CameraInput, count_segments, record_from_camera
from onedemo.vision.record import RecordingReport
from onedemo.vision.tracks import FilterSettings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``record``."""
    parser.add_argument("--camera", required=True, type=Path, help="camera.yaml (intrinsics and camera2world)")
    parser.add_argument("--markers", required=True, type=Path, help="markers.yaml (objects and their ArUco tags)")
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--video", type=Path, metavar="FILE", help="a recorded video")
    source.add_argument("--images", type=Path, metavar="DIR", help="a folder of images, in file-name order")
    source.add_argument("--device", type=int, metavar="N", help="a live camera; keys: space start/stop, w, g, q")
    parser.add_argument("--out", required=True, type=Path, metavar="LOG", help="the demonstration log to write")
    parser.add_argument("--events", type=Path, metavar="FILE", help="button and gripper events (recorded input)")
    parser.add_argument("--fps", type=float, default=30.0, help="frame rate of --images (and of videos without one)")
    parser.add_argument("--max-jump", type=float, default=0.05, metavar="M", help="outlier gate in metres")
    parser.add_argument("--median", type=int, default=3, metavar="N", help="median window in frames (1: off)")


def run(args: argparse.Namespace) -> int:
    """Records, filters and writes the log; prints a summary."""
    frames_from = CameraInput(args.video, args.images, args.device, args.fps)
    settings = FilterSettings(max_jump_m=args.max_jump, median_window=max(1, args.median))
    report = record_from_camera(args.camera, args.markers, frames_from, args.out, args.events, settings)
    _summary(report, args.out, has_events=args.events is not None or args.device is not None)
    return 0


def _summary(report: RecordingReport, out: Path, *, has_events: bool) -> None:
    segments = count_segments(report.records)
    print(f"wrote {out}: {report.frames} frames, {segments} segment(s)")
    for name, track in report.tracks.items():
        print(
            f"  {name}: seen in {track.seen} frames, kept {track.kept}, dropped {track.dropped_reprojection} "
            f"(reprojection) + {track.dropped_jumps} (jumps)"
        )
    if not has_events:
        print("  no --events file: no start/stop segment and the gripper stays open")
