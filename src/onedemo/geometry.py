"""Rigid transforms in SE(3) and the robot pose formats onedemo emits.

A :class:`Pose` is a position in metres and a unit quaternion ``(qx, qy, qz, qw)`` (scalar last, as scipy),
read as the transform ``object2world``. Poses compose with ``@`` (``a2c = b2c @ a2b``) and invert with
:meth:`Pose.inverse`. Doosan ``posx`` is ``[x, y, z, a, b, c]`` in millimetres and intrinsic ZYZ Euler
angles in degrees (scipy's ``"ZYZ"``); URScript poses are ``p[x, y, z, rx, ry, rz]`` in metres with a
rotation vector. ZYZ is singular at the tool-down pose (b = 180°), so only the rotation, not the three
angles, survives a round trip: compare rotations as matrices.
"""

from __future__ import annotations

import math
import sys
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

FloatArray = NDArray[np.float64]

QUATERNION_TOLERANCE = 0.05
"""Largest accepted deviation of a quaternion's norm from 1 before it is normalised."""


@dataclass(frozen=True)
class Pose:
    """A rigid transform ``frame2parent``: position in metres and unit quaternion xyzw."""

    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)

    @classmethod
    def from_list(cls, values: Sequence[float]) -> Pose:
        """Builds a pose from ``[x, y, z, qx, qy, qz, qw]``, normalising the quaternion."""
        q = np.asarray(values[3:7], dtype=float)
        q = q / np.linalg.norm(q)
        if q[3] < 0 or (q[3] == 0 and _first_nonzero(q) < 0):
            q = -q  # one canonical sign, so equal rotations give equal values
        x, y, z = (float(v) for v in values[:3])
        return cls((x, y, z), (float(q[0]), float(q[1]), float(q[2]), float(q[3])))

    @classmethod
    def from_matrix(cls, matrix: FloatArray) -> Pose:
        """Builds a pose from a 4x4 homogeneous matrix."""
        quat = Rotation.from_matrix(matrix[:3, :3]).as_quat()
        return cls.from_list([*matrix[:3, 3], *quat])

    @classmethod
    def identity(cls) -> Pose:
        """The identity transform."""
        return cls((0.0, 0.0, 0.0))

    def to_list(self) -> list[float]:
        """Returns ``[x, y, z, qx, qy, qz, qw]``."""
        return [*self.position, *self.quaternion]

    def rotation(self) -> FloatArray:
        """The 3x3 rotation matrix of the unit quaternion."""
        return np.array(self.rotation_rows(), dtype=float).reshape(3, 3)

    def rotation_rows(self) -> tuple[float, float, float, float, float, float, float, float, float]:
        """The rotation matrix as nine floats, row-major (written out: this is on the hot path of h)."""
        x, y, z, w = self.quaternion
        return (
            1 - 2 * (y * y + z * z),
            2 * (x * y - z * w),
            2 * (x * z + y * w),
            2 * (x * y + z * w),
            1 - 2 * (x * x + z * z),
            2 * (y * z - x * w),
            2 * (x * z - y * w),
            2 * (y * z + x * w),
            1 - 2 * (x * x + y * y),
        )

    def matrix(self) -> FloatArray:
        """The 4x4 homogeneous matrix."""
        out = np.eye(4)
        out[:3, :3] = self.rotation()
        out[:3, 3] = self.position
        return out

    def __matmul__(self, other: Pose) -> Pose:
        return Pose.from_matrix(self.matrix() @ other.matrix())

    def inverse(self) -> Pose:
        """The inverse transform ``parent2frame``."""
        rot = self.rotation()
        out = np.eye(4)
        out[:3, :3] = rot.T
        out[:3, 3] = -rot.T @ np.asarray(self.position)
        return Pose.from_matrix(out)

    def translated(self, dx: float, dy: float, dz: float) -> Pose:
        """The same orientation, shifted in the parent frame."""
        x, y, z = self.position
        return Pose((x + dx, y + dy, z + dz), self.quaternion)

    def distance_to(self, other: Pose) -> float:
        """Euclidean distance between the two positions in metres."""
        return float(np.linalg.norm(np.subtract(self.position, other.position)))

    def angle_to(self, other: Pose) -> float:
        """Angle of the relative rotation in radians."""
        rel = Rotation.from_quat(self.quaternion).inv() * Rotation.from_quat(other.quaternion)
        return float(rel.magnitude())


def _first_nonzero(values: FloatArray) -> float:
    for value in values:
        if value != 0:
            return float(value)
    return 0.0


MAX_COORDINATE_M = 1000.0
"""No cell is a kilometre wide: a position beyond this is a mistake (and would make the physics unstable)."""


def check_pose(values: object) -> Pose | str:
    """Validates a raw pose value.

    Args:
        values: Anything read from a file.

    Returns:
        The pose, or a message saying what was expected and what was found.
    """
    if not isinstance(values, list) or len(values) != 7:
        return f"expected a pose of 7 numbers [x, y, z, qx, qy, qz, qw], found {_short(values)}"
    if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
        return f"expected a pose of 7 numbers, found {_short(values)}"
    if not all(abs(v) <= sys.float_info.max and math.isfinite(v) for v in values):  # a huge int overflows isfinite
        return f"expected 7 finite numbers, found {_short(values)}"
    if any(abs(v) > MAX_COORDINATE_M for v in values[:3]):
        return f"expected a position within {MAX_COORDINATE_M:g} m of the origin, found {_short(values)}"
    norm = math.sqrt(sum(v * v for v in values[3:]))
    if abs(norm - 1.0) > QUATERNION_TOLERANCE:
        return f"expected a unit quaternion, found one of norm {norm:.3f}"
    return Pose.from_list(values)


def _short(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def posx_from_pose(pose: Pose) -> tuple[float, float, float, float, float, float]:
    """Converts a pose to Doosan ``posx``: millimetres and ZYZ Euler angles in degrees."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # gimbal lock at the tool-down pose is expected
        a, b, c = Rotation.from_quat(pose.quaternion).as_euler("ZYZ", degrees=True)
    x, y, z = (1000.0 * v for v in pose.position)
    return (x, y, z, float(a), float(b), float(c))


def pose_from_posx(posx: Sequence[float]) -> Pose:
    """Converts Doosan ``posx`` (mm, ZYZ degrees) back to a pose."""
    quat = Rotation.from_euler("ZYZ", list(posx[3:6]), degrees=True).as_quat()
    return Pose.from_list([posx[0] / 1000.0, posx[1] / 1000.0, posx[2] / 1000.0, *quat])


def urpose_from_pose(pose: Pose) -> tuple[float, float, float, float, float, float]:
    """Converts a pose to a URScript pose ``p[x, y, z, rx, ry, rz]`` (metres, rotation vector)."""
    rx, ry, rz = Rotation.from_quat(pose.quaternion).as_rotvec()
    return (*pose.position, float(rx), float(ry), float(rz))


def pose_from_urpose(values: Sequence[float]) -> Pose:
    """Converts a URScript pose back to a pose."""
    quat = Rotation.from_rotvec(list(values[3:6])).as_quat()
    return Pose.from_list([*values[:3], *quat])


TOOL_DOWN = (1.0, 0.0, 0.0, 0.0)
"""The TCP orientation of a grasp from above: z axis pointing down."""
