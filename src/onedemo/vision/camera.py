"""The camera model file ``camera.yaml``: pinhole intrinsics, lens distortion and the camera's pose in the world.

A camera maps a point ``p_in_camera`` (x right, y down, z along the optical axis, OpenCV's convention) to pixels
with the 3x3 matrix ``K`` and OpenCV's distortion coefficients ``(k1, k2, p1, p2[, k3, ...])``. ``camera2world``
is the extrinsic calibration: the camera's pose in the world frame (docs/formats.md: z up), so that
``object2world = camera2world @ object2camera``. :func:`load_camera` validates the file once;
:func:`format_camera` writes it back as deterministic text (docs/inputs.md documents the format).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from onedemo.errors import VisionError
from onedemo.geometry import FloatArray, Pose
from onedemo.jsonfile import write_atomic
from onedemo.scene.yamlfile import Fields, load_yaml_map

CAMERA_FORMAT = "onedemo-camera"


@dataclass(frozen=True)
class Camera:
    """A calibrated camera.

    Attributes:
        width: Image width in pixels.
        height: Image height in pixels.
        matrix: The 3x3 intrinsic matrix ``K`` as rows.
        distortion: OpenCV distortion coefficients (4, 5, 8, 12 or 14 numbers).
        camera2world: The camera's pose in the world, or ``None`` before the extrinsic calibration.
        rms_px: Reprojection RMS of the intrinsic calibration, when known.
    """

    width: int
    height: int
    matrix: tuple[tuple[float, float, float], ...]
    distortion: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)
    camera2world: Pose | None = None
    rms_px: float | None = None

    @property
    def k(self) -> FloatArray:
        """``K`` as a numpy array."""
        return np.asarray(self.matrix, dtype=float)

    @property
    def dist(self) -> FloatArray:
        """The distortion coefficients as a numpy array."""
        return np.asarray(self.distortion, dtype=float)

    @classmethod
    def from_arrays(
        cls,
        size: tuple[int, int],
        k: FloatArray,
        dist: FloatArray,
        camera2world: Pose | None = None,
        rms_px: float | None = None,
    ) -> Camera:
        """Builds a camera from ``(width, height)``, ``K`` and distortion arrays."""
        rows = tuple((float(r[0]), float(r[1]), float(r[2])) for r in np.asarray(k, dtype=float))
        coeffs = tuple(float(v) for v in np.asarray(dist, dtype=float).ravel())
        return cls(int(size[0]), int(size[1]), rows, coeffs, camera2world, rms_px)


def load_camera(path: Path | str) -> Camera:
    """Reads and validates ``camera.yaml``.

    Raises:
        VisionError: The file is unreadable, not YAML, or a field is missing or malformed.
    """
    path = Path(path)
    fields = Fields(load_yaml_map(path, VisionError), path, VisionError)
    if fields.has("format") and fields.string("format") != CAMERA_FORMAT:
        raise fields.fail("format", f"expected {CAMERA_FORMAT!r}, found {fields.mapping['format']!r}")
    width = fields.integer("width", minimum=1)
    height = fields.integer("height", minimum=1)
    k = fields.matrix("camera_matrix", 3, 3)
    if k[0][0] <= 0 or k[1][1] <= 0 or k[2] != [0.0, 0.0, 1.0]:
        raise fields.fail("camera_matrix", f"expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] with fx, fy > 0, found {k}")
    dist = fields.mapping.get("distortion", [0.0] * 5)
    if not isinstance(dist, list) or len(dist) not in (4, 5, 8, 12, 14):
        raise fields.fail("distortion", f"expected a list of 4, 5, 8, 12 or 14 numbers, found {dist!r}")
    coeffs = fields.numbers("distortion", len(dist)) if fields.has("distortion") else [0.0] * 5
    camera2world = fields.pose("camera2world") if fields.has("camera2world") else None
    rms = fields.number("rms_px") if fields.has("rms_px") else None
    return Camera(width, height, tuple((r[0], r[1], r[2]) for r in k), tuple(coeffs), camera2world, rms)


def format_camera(camera: Camera) -> str:
    """Deterministic YAML text of a camera (the inverse of :func:`load_camera`)."""
    value: dict[str, object] = {
        "format": CAMERA_FORMAT,
        "version": 1,
        "width": camera.width,
        "height": camera.height,
        "camera_matrix": [list(row) for row in camera.matrix],
        "distortion": list(camera.distortion),
    }
    if camera.camera2world is not None:
        value["camera2world"] = camera.camera2world.to_list()
    if camera.rms_px is not None:
        value["rms_px"] = camera.rms_px
    body = yaml.safe_dump(value, sort_keys=False, default_flow_style=None, width=200)
    return (
        "# onedemo camera model: intrinsics (pixels), distortion (OpenCV), camera2world pose [x y z qx qy qz qw]\n"
        + body
    )


def write_camera(path: Path | str, camera: Camera) -> None:
    """Writes ``camera.yaml`` atomically."""
    write_atomic(Path(path), format_camera(camera))
