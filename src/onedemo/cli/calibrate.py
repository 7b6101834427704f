"""``onedemo calibrate``: camera intrinsics from ChArUco board images, extrinsics from a board on the table."""

from __future__ import annotations

import argparse
from pathlib import Path

from onedemo.app.calibrate import calibrate_camera, write_board_image
from onedemo.errors import VisionError
from onedemo.geometry import check_pose
from onedemo.vision.calibrate import BoardSpec
from onedemo.vision.markers import DICTIONARIES


def _board_size(text: str) -> tuple[int, int]:
    parts = text.lower().split("x")
    if len(parts) != 2 or not all(p.isdigit() and int(p) >= 2 for p in parts):
        raise argparse.ArgumentTypeError(f"expected squares across x down such as 7x5, found {text!r}")
    return int(parts[0]), int(parts[1])


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares the arguments of ``calibrate``."""
    parser.add_argument("--board", required=True, type=_board_size, metavar="NxM", help="squares across x down, 7x5")
    parser.add_argument("--square", required=True, type=float, metavar="M", help="chessboard square side in metres")
    parser.add_argument("--marker", required=True, type=float, metavar="M", help="marker side in metres")
    parser.add_argument("--dictionary", default="DICT_5X5_100", choices=DICTIONARIES, help="the board's dictionary")
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--images", type=Path, metavar="DIR", help="views of the board for the intrinsics")
    source.add_argument("--camera", type=Path, metavar="YAML", help="reuse these intrinsics (extrinsics only)")
    parser.add_argument("--table", type=Path, metavar="IMAGE", help="an image of the board lying on the table")
    parser.add_argument(
        "--board-pose", type=float, nargs=7, metavar="V", help="board2world [x y z qx qy qz qw] (default: face up at 0)"
    )
    parser.add_argument("--table-z", type=float, default=0.0, help="table height when --board-pose is not given")
    parser.add_argument("--out", required=True, type=Path, metavar="YAML", help="camera.yaml to write")
    parser.add_argument("--print-board", type=Path, metavar="PNG", help="also write the board image for printing")


def run(args: argparse.Namespace) -> int:
    """Calibrates and writes camera.yaml."""
    spec = BoardSpec(args.board[0], args.board[1], args.square, args.marker, args.dictionary)
    if args.print_board:
        write_board_image(args.print_board, spec)
    board2world = None
    if args.board_pose is not None:
        checked = check_pose(list(args.board_pose))
        if isinstance(checked, str):
            raise VisionError("--board-pose", 0, checked)
        board2world = checked
    outcome = calibrate_camera(spec, args.out, args.images, args.camera, args.table, board2world, args.table_z)
    if outcome.intrinsics is not None:
        result, camera = outcome.intrinsics, outcome.intrinsics.camera
        views = len(result.used) + len(result.skipped)
        print(f"intrinsics from {len(result.used)} of {views} images: RMS {result.rms_px:.3f} px")
        print(
            f"  fx {camera.matrix[0][0]:.1f}  fy {camera.matrix[1][1]:.1f}  cx {camera.matrix[0][2]:.1f}  "
            f"cy {camera.matrix[1][2]:.1f}"
        )
        for name in result.skipped:
            print(f"  skipped {name}: board not found")
    if outcome.extrinsics_rms_px is not None and outcome.camera.camera2world is not None:
        x, y, z = outcome.camera.camera2world.position
        print(
            f"extrinsics from {args.table}: RMS {outcome.extrinsics_rms_px:.3f} px, "
            f"camera at ({x:.3f}, {y:.3f}, {z:.3f}) m in the world"
        )
    print(f"wrote {args.out}")
    return 0
