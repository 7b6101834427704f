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
        rows = matrix[:3, :3].ravel().tolist()
        x, y, z = (float(v) for v in matrix[:3, 3])
        return _from_rows((x, y, z), rows)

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
        a00, a01, a02, a10, a11, a12, a20, a21, a22 = self.rotation_rows()
        b00, b01, b02, b10, b11, b12, b20, b21, b22 = other.rotation_rows()
        bx, by, bz = other.position
        x, y, z = self.position
        rows = [
            a00 * b00 + a01 * b10 + a02 * b20,
            a00 * b01 + a01 * b11 + a02 * b21,
            a00 * b02 + a01 * b12 + a02 * b22,
            a10 * b00 + a11 * b10 + a12 * b20,
            a10 * b01 + a11 * b11 + a12 * b21,
            a10 * b02 + a11 * b12 + a12 * b22,
            a20 * b00 + a21 * b10 + a22 * b20,
            a20 * b01 + a21 * b11 + a22 * b21,
            a20 * b02 + a21 * b12 + a22 * b22,
        ]
        position = (
            a00 * bx + a01 * by + a02 * bz + x,
            a10 * bx + a11 * by + a12 * bz + y,
            a20 * bx + a21 * by + a22 * bz + z,
        )
        return _from_rows(position, rows)

    def inverse(self) -> Pose:
        """The inverse transform ``parent2frame``."""
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = self.rotation_rows()
        x, y, z = self.position
        rows = [r00, r10, r20, r01, r11, r21, r02, r12, r22]
        position = (
            -(r00 * x + r10 * y + r20 * z),
            -(r01 * x + r11 * y + r21 * z),
            -(r02 * x + r12 * y + r22 * z),
        )
        return _from_rows(position, rows)

    def translated(self, dx: float, dy: float, dz: float) -> Pose:
        """The same orientation, shifted in the parent frame."""
        x, y, z = self.position
        return Pose((x + dx, y + dy, z + dz), self.quaternion)

    def distance_to(self, other: Pose) -> float:
        """Euclidean distance between the two positions in metres."""
        return float(np.linalg.norm(np.subtract(self.position, other.position)))

    def angle_to(self, other: Pose) -> float:
        """Angle of the relative rotation in radians: ``2 atan2(|v|, |w|)`` of ``q_self⁻¹ q_other``."""
        x, y, z, w = self.quaternion
        vx, vy, vz, vw = quaternion_product((-x, -y, -z, w), other.quaternion)
        return 2.0 * math.atan2(math.sqrt(vx * vx + vy * vy + vz * vz), abs(vw))


def quaternion_product(
    a: tuple[float, float, float, float], b: tuple[float, float, float, float]
) -> tuple[float, float, float, float]:
    """The Hamilton product ``a b`` of two ``(x, y, z, w)`` quaternions, in plain floats (``a`` rotates after ``b``)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def _from_rows(position: tuple[float, float, float], rows: list[float]) -> Pose:
    """A pose from a position and a rotation matrix's nine entries, row-major.

    A rotation matrix (orthonormal to 1e-12, determinant 1: every product of poses) becomes a quaternion by the
    method scipy's ``Rotation.from_matrix`` uses (Markley's: from the largest of the trace and the diagonal), in
    plain floats, several times faster on the hot paths (a held part carried along a move, the program checks);
    anything else goes through scipy, which orthogonalises it (or refuses a reflection).
    """
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = rows
    if not _orthonormal(rows):
        quat = Rotation.from_matrix(np.reshape(rows, (3, 3))).as_quat()
        return Pose.from_list([*position, *(float(v) for v in quat)])
    trace = m00 + m11 + m22
    choice = max(range(4), key=(m00, m11, m22, trace).__getitem__)  # the first of the largest, as numpy's argmax
    if choice == 0:
        q = [1 - trace + 2 * m00, m10 + m01, m20 + m02, m21 - m12]
    elif choice == 1:
        q = [m01 + m10, 1 - trace + 2 * m11, m21 + m12, m02 - m20]
    elif choice == 2:
        q = [m02 + m20, m12 + m21, 1 - trace + 2 * m22, m10 - m01]
    else:
        q = [m21 - m12, m02 - m20, m10 - m01, 1 + trace]
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    qx, qy, qz, qw = q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm
    if qw < 0 or (qw == 0 and next((v for v in (qx, qy, qz) if v != 0), 0.0) < 0):
        qx, qy, qz, qw = -qx, -qy, -qz, -qw  # the canonical sign of from_list
    x, y, z = position
    return Pose((float(x), float(y), float(z)), (qx, qy, qz, qw))


def _orthonormal(rows: list[float]) -> bool:
    """Whether the rows form a rotation as scipy's test has it (``numpy.isclose`` with ``atol=1e-12``).

    That is ``det > 0`` and ``R Rᵀ = I`` within 1e-12 off the diagonal and 1e-5 on it.
    """
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = rows
    gram = (
        m00 * m00 + m01 * m01 + m02 * m02 - 1.0,
        m10 * m10 + m11 * m11 + m12 * m12 - 1.0,
        m20 * m20 + m21 * m21 + m22 * m22 - 1.0,
        m00 * m10 + m01 * m11 + m02 * m12,
        m00 * m20 + m01 * m21 + m02 * m22,
        m10 * m20 + m11 * m21 + m12 * m22,
    )
    det = m00 * (m11 * m22 - m12 * m21) - m01 * (m10 * m22 - m12 * m20) + m02 * (m10 * m21 - m11 * m20)
    return det > 0 and all(abs(v) <= 1e-12 + 1e-5 for v in gram[:3]) and all(abs(v) <= 1e-12 for v in gram[3:])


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
