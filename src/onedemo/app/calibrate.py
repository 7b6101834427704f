"""Camera calibration: the use case behind ``onedemo calibrate``.

The intrinsics come from views of a ChArUco board (:func:`onedemo.vision.calibrate.calibrate_intrinsics`), or from
an existing ``camera.yaml``; the extrinsics, the camera's pose in the world, from one image of the board lying on
the table at a known pose (:func:`onedemo.vision.calibrate.table_extrinsics`, the board face up at the table's
height unless told otherwise). The result is written as ``camera.yaml``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2

from onedemo.errors import VisionError
from onedemo.geometry import Pose
from onedemo.vision.calibrate import BOARD_FACE_UP, BoardSpec, Calibration, calibrate_intrinsics, table_extrinsics
from onedemo.vision.camera import Camera, load_camera, write_camera
from onedemo.vision.source import check_size, image_files, read_image


@dataclass(frozen=True)
class CalibrationOutcome:
    """What :func:`calibrate_camera` measured.

    Attributes:
        camera: The calibrated camera, as written.
        intrinsics: The intrinsic calibration, when it was computed from board views.
        extrinsics_rms_px: The reprojection error of the extrinsics, when they were computed.
    """

    camera: Camera
    intrinsics: Calibration | None
    extrinsics_rms_px: float | None


def calibrate_camera(
    spec: BoardSpec,
    out: Path,
    images: Path | None = None,
    camera_yaml: Path | None = None,
    table: Path | None = None,
    board2world: Pose | None = None,
    table_z: float = 0.0,
) -> CalibrationOutcome:
    """Calibrates a camera and writes ``out``.

    Args:
        spec: The board.
        out: The ``camera.yaml`` to write.
        images: Views of the board for the intrinsics (else ``camera_yaml`` gives them).
        camera_yaml: An existing calibration whose intrinsics are reused.
        table: An image of the board lying on the table, for the extrinsics.
        board2world: The board's pose on the table (default: face up at ``table_z``).
        table_z: The table's height.

    Raises:
        VisionError: An input is missing or unreadable, the board is not found, or there is nothing to do.
    """
    intrinsics = None
    if images is not None:
        views = [(str(p), read_image(p)) for p in image_files(images)]
        intrinsics = calibrate_intrinsics(views, spec)
        camera = intrinsics.camera
    elif camera_yaml is not None:
        camera = load_camera(camera_yaml)
    else:
        raise VisionError("--images", 0, "expected board images or a camera.yaml, found neither")
    rms = None
    if table is not None:
        image = read_image(table)
        check_size(image, (camera.width, camera.height), str(table))
        where = board2world or BOARD_FACE_UP.translated(0.0, 0.0, table_z)
        camera2world, rms = table_extrinsics(camera, image, spec, where, str(table))
        camera = Camera(camera.width, camera.height, camera.matrix, camera.distortion, camera2world, camera.rms_px)
    elif images is None:
        raise VisionError(
            str(camera_yaml), 0, "expected --table IMAGE to calibrate the extrinsics, found nothing to do"
        )
    write_camera(out, camera)
    return CalibrationOutcome(camera, intrinsics, rms)


def write_board_image(path: Path, spec: BoardSpec) -> None:
    """Writes the board's image for printing.

    Raises:
        VisionError: The image cannot be written.
    """
    if not cv2.imwrite(str(path), spec.image()):
        raise VisionError(str(path), 0, "expected a writable .png path for the board image, found none")
