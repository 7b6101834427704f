"""``onedemo calibrate``: camera intrinsics from ChArUco board images, extrinsics from a board on the table."""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2

from onedemo.errors import VisionError
from onedemo.geometry import check_pose
from onedemo.vision.calibrate import BOARD_FACE_UP, BoardSpec, calibrate_intrinsics, table_extrinsics
from onedemo.vision.camera import Camera, load_camera, write_camera
from onedemo.vision.markers import DICTIONARIES
from onedemo.vision.source import check_size, image_files, read_image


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
        cv2.imwrite(str(args.print_board), spec.image())
    if args.images is not None:
        views = [(str(p), read_image(p)) for p in image_files(args.images)]
        result = calibrate_intrinsics(views, spec)
        camera = result.camera
        print(f"intrinsics from {len(result.used)} of {len(views)} images: RMS {result.rms_px:.3f} px")
        print(
            f"  fx {camera.matrix[0][0]:.1f}  fy {camera.matrix[1][1]:.1f}  cx {camera.matrix[0][2]:.1f}  "
            f"cy {camera.matrix[1][2]:.1f}"
        )
        for name in result.skipped:
            print(f"  skipped {name}: board not found")
    else:
        camera = load_camera(args.camera)
    if args.table is not None:
        camera = _with_extrinsics(camera, args, spec)
    elif args.images is None:
        raise VisionError(
            str(args.camera), 0, "expected --table IMAGE to calibrate the extrinsics, found nothing to do"
        )
    write_camera(args.out, camera)
    print(f"wrote {args.out}")
    return 0


def _with_extrinsics(camera: Camera, args: argparse.Namespace, spec: BoardSpec) -> Camera:
    board2world = BOARD_FACE_UP.translated(0.0, 0.0, args.table_z)
    if args.board_pose is not None:
        checked = check_pose(list(args.board_pose))
        if isinstance(checked, str):
            raise VisionError("--board-pose", 0, checked)
        board2world = checked
    image = read_image(args.table)
    check_size(image, (camera.width, camera.height), str(args.table))
    camera2world, rms = table_extrinsics(camera, image, spec, board2world, str(args.table))
    x, y, z = camera2world.position
    print(f"extrinsics from {args.table}: RMS {rms:.3f} px, camera at ({x:.3f}, {y:.3f}, {z:.3f}) m in the world")
    return Camera(camera.width, camera.height, camera.matrix, camera.distortion, camera2world, camera.rms_px)
