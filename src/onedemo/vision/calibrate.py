"""Camera calibration from ChArUco boards: intrinsics from several views, extrinsics from a board on the table.

A ChArUco board is a chessboard whose white squares hold ArUco markers, so every chessboard corner is identified
even when the board is partly out of view. **Intrinsics**: in each image ``cv2.aruco.CharucoDetector`` finds the
markers and interpolates the chessboard corners; ``board.matchImagePoints`` pairs them with their positions on the
board; views with fewer than ``min_corners`` corners are skipped; ``cv2.calibrateCamera`` then fits ``K`` and the
distortion ``(k1, k2, p1, p2, k3)`` (``k3`` held at 0 unless ``fit_k3``) by minimising the reprojection error over
all views (Zhang's method). **Extrinsics**: one image of the board lying flat on the table gives ``board2camera``
by ``cv2.solvePnP`` on its corners; with the board's pose in the world ``board2world`` (by default
:data:`BOARD_FACE_UP`: the board's top-left corner as printed at the world origin, x along its first row, z up) the
camera's pose is ``camera2world = board2world @ inverse(board2camera)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from onedemo.errors import VisionError
from onedemo.geometry import FloatArray, Pose
from onedemo.vision.camera import Camera
from onedemo.vision.detect import aruco_dictionary

Image = NDArray[np.uint8]

BOARD_FACE_UP = Pose((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))
"""``board2world`` of a board lying face up with its top-left corner at the world origin.

OpenCV's board frame has x along the first row of squares, y down the columns and z into the board; turned half a
turn about x, its x stays the world's x, its y becomes the world's -y and its z the world's up."""


@dataclass(frozen=True)
class BoardSpec:
    """A ChArUco board: squares across and down, square and marker sides in metres, the marker dictionary."""

    squares_x: int
    squares_y: int
    square_m: float
    marker_m: float
    dictionary: str = "DICT_5X5_100"

    def board(self) -> cv2.aruco.CharucoBoard:
        """The OpenCV board."""
        size = (self.squares_x, self.squares_y)
        return cv2.aruco.CharucoBoard(size, self.square_m, self.marker_m, aruco_dictionary(self.dictionary))

    def image(self, pixels_per_square: int = 100) -> Image:
        """The board drawn edge to edge (for printing, or as a texture for synthetic views)."""
        size = (self.squares_x * pixels_per_square, self.squares_y * pixels_per_square)
        return np.asarray(self.board().generateImage(size, marginSize=0, borderBits=1), dtype=np.uint8)


@dataclass(frozen=True)
class Calibration:
    """The result of an intrinsic calibration.

    Attributes:
        camera: The camera (without extrinsics).
        rms_px: RMS reprojection error over all corners used.
        used: Names of the views used.
        skipped: Names of the views with too few corners.
    """

    camera: Camera
    rms_px: float
    used: tuple[str, ...]
    skipped: tuple[str, ...]


def board_points(spec: BoardSpec, image: Image, min_corners: int = 6) -> tuple[FloatArray, FloatArray] | None:
    """The board's corners found in ``image`` as ``(points_in_board (N, 3), pixels (N, 2))``, or ``None``."""
    board = spec.board()
    grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    corners, ids, _, _ = cv2.aruco.CharucoDetector(board).detectBoard(grey)
    if ids is None or len(ids) < min_corners:
        return None
    obj, img = board.matchImagePoints(list(corners), ids)
    return np.asarray(obj, dtype=np.float64).reshape(-1, 3), np.asarray(img, dtype=np.float64).reshape(-1, 2)


def calibrate_intrinsics(
    views: Sequence[tuple[str, Image]], spec: BoardSpec, *, min_views: int = 4, fit_k3: bool = False
) -> Calibration:
    """Fits ``K`` and distortion to views of the board.

    Args:
        views: ``(name, image)`` pairs, all of one size; names are used in messages.
        spec: The board.
        min_views: Fewest usable views accepted.
        fit_k3: Also fit the third radial coefficient (wide-angle lenses).

    Raises:
        VisionError: The images differ in size, or fewer than ``min_views`` show the board.
    """
    if not views:
        raise VisionError("--images", 0, "expected images of the ChArUco board, found none")
    height, width = views[0][1].shape[:2]
    objects, pixels, used, skipped = [], [], [], []
    for name, image in views:
        if image.shape[:2] != (height, width):
            raise VisionError(
                name, 0, f"expected {width}x{height} like the first image, found {image.shape[1]}x{image.shape[0]}"
            )
        found = board_points(spec, image)
        if found is None:
            skipped.append(name)
            continue
        objects.append(found[0].astype(np.float32))
        pixels.append(found[1].astype(np.float32))
        used.append(name)
    if len(used) < min_views:
        raise VisionError(
            views[0][0],
            0,
            f"expected at least {min_views} images showing the {spec.squares_x}x{spec.squares_y} "
            f"{spec.dictionary} board, found {len(used)}",
        )
    flags = 0 if fit_k3 else cv2.CALIB_FIX_K3
    rms, k, dist, _, _ = cv2.calibrateCamera(objects, pixels, (width, height), None, None, flags=flags)
    coeffs = np.asarray(dist, dtype=np.float64).ravel()[:5]
    camera = Camera.from_arrays((width, height), np.asarray(k, dtype=np.float64), coeffs, rms_px=float(rms))
    return Calibration(camera, float(rms), tuple(used), tuple(skipped))


def table_extrinsics(
    camera: Camera, image: Image, spec: BoardSpec, board2world: Pose, where: str
) -> tuple[Pose, float]:
    """``camera2world`` and the reprojection RMS from one image of the board lying on the table.

    Raises:
        VisionError: The board is not found in the image.
    """
    found = board_points(spec, image)
    if found is None:
        raise VisionError(
            where, 0, f"expected the {spec.squares_x}x{spec.squares_y} {spec.dictionary} board, found too few corners"
        )
    obj, pix = found
    ok, rvec, tvec = cv2.solvePnP(obj, pix, camera.k, camera.dist, flags=cv2.SOLVEPNP_ITERATIVE)
    if not ok:
        raise VisionError(where, 0, "expected a board pose, found that solvePnP did not converge")
    projected, _ = cv2.projectPoints(obj, rvec, tvec, camera.k, camera.dist)
    rms = float(np.sqrt(np.mean(np.sum((projected.reshape(-1, 2) - pix) ** 2, axis=1))))
    quat = Rotation.from_rotvec(np.asarray(rvec, dtype=float).ravel()).as_quat()
    board2camera = Pose.from_list([*np.asarray(tvec, dtype=float).ravel(), *quat])
    return board2world @ board2camera.inverse(), rms
