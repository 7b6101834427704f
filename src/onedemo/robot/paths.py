"""What the arm can do: a straight TCP line (``movel``) or a joint move (``movej``), checked before it runs.

A ``movel`` from a joint position to a target pose is sampled every :data:`STEP_M` of its length (and every
:data:`STEP_RAD` of its rotation, which turns about one axis at a constant rate, as the controller's does); each
sample is solved by :meth:`onedemo.robot.kinematics.Kinematics.inverse` from the previous sample's solution (the
target itself first, so that a target out of reach is named as such), so
the arm stays on one branch, as a controller's does. The first problem, in the order they are checked at each
sample, is the answer, as data (:class:`PathProblem`), never an exception:

- ``reach``: the inverse kinematics does not reach the sample;
- ``joint_limit``: the solution puts a joint beyond its limit (``robot.joint_limits_deg``);
- ``singularity``: the Jacobian's smallest singular value falls below :data:`SINGULAR_VALUE_MIN` (about 2° from a
  wrist singularity, joint 5 at 0, or 4° from the stretched elbow, joint 3 at 0), or the solution jumps between two
  samples by more than :data:`JUMP_RAD` on a joint (the inverse kinematics changed branch);
- ``joint_speed``: at the program's TCP speed a joint turns faster than its limit (``robot.joint_speed_deg_s``); the
  path runs at the slowest of its linear speed over its length and its angular speed over its rotation (as a
  controller's ``movel`` with ``vel=[mm/s, °/s]``), and a move too short to reach that speed at the given
  accelerations peaks at ``√(a / L)`` (a triangular profile): each joint's peak speed is its turn per unit of path
  times that rate.

A ``movej`` interpolates the joints linearly, the leading joint at the program's joint speed: the target's limits
and each joint's share of that speed are checked. :func:`home` is the arm's home position in radians.

:func:`furthest_along` walks a straight line the same way but without looking at the target first: it answers
the last sample the arm can take and the first problem after it, which is how far a dragged TCP follows the hand
(the teach pendant's drag, where the arm stops at a joint limit or the edge of its reach instead of refusing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from scipy.spatial.transform import Rotation

from onedemo.codegen.hardware import Arm
from onedemo.geometry import FloatArray
from onedemo.robot.kinematics import FOREARM_M, REACH_M, SHOULDER_HEIGHT_M, UPPER_ARM_M, Kinematics

ProblemKind = Literal["reach", "joint_limit", "joint_speed", "singularity"]

STEP_M = 0.01
"""The sampling of a straight line, metres."""

STEP_RAD = math.radians(2.0)
"""The sampling of a rotation, radians."""

SINGULAR_VALUE_MIN = 0.01
"""The smallest singular value of the TCP Jacobian (metres and radians) the controller moves through."""

JUMP_RAD = 0.3
"""A joint moving more than this between two samples means the inverse kinematics changed branch."""


@dataclass(frozen=True)
class PathProblem:
    """The first thing on a path the arm cannot do.

    Attributes:
        kind: ``reach``, ``joint_limit``, ``joint_speed`` or ``singularity``.
        joint: The joint concerned (1 to 6), or ``None`` for ``reach`` and a singularity of the whole arm.
        value: ``reach``: the target's distance from the base (m); ``joint_limit``: the joint's angle (°);
            ``joint_speed``: its speed (°/s); ``singularity``: the smallest singular value, or the jump (°).
        limit: The limit the value passes: the reach (m), the position limit (± °), the speed limit (°/s), the
            smallest singular value allowed, or the largest jump (°).
        fraction: Where on the path, 0 (start) to 1 (target).
        position: The TCP's position there, world frame (m).
        detail: For a singularity, which: ``wrist``, ``elbow``, ``shoulder`` or ``branch`` (a jump); for
            ``reach``, ``wrist`` when the target is within the reach but not with the orientation it asks.
    """

    kind: ProblemKind
    joint: int | None
    value: float
    limit: float
    fraction: float
    position: tuple[float, float, float]
    detail: str = ""

    def describe(self) -> str:
        """The problem as the end of a sentence, e.g. ``joint 3 would reach 152° beyond its limit of ±150°``.

        A ``reach`` problem reads after the target's name and "is": ``1.12 m from the base, beyond …``.
        """
        if self.kind == "reach":
            if self.detail == "wrist":
                return (
                    f"{self.value:.2f} m from the base, out of the M0609's reach with the gripper pointing as the "
                    f"step needs (its wrist at most {UPPER_ARM_M + FOREARM_M:.3g} m from the shoulder)"
                )
            return f"{self.value:.2f} m from the base, beyond the M0609's reach of {self.limit:.2g} m"
        if self.kind == "joint_limit":
            return f"joint {self.joint} would reach {self.value:.0f}°, beyond its limit of ±{self.limit:.0f}°"
        if self.kind == "joint_speed":
            return f"joint {self.joint} would turn at {self.value:.0f}°/s, faster than its limit of {self.limit:.0f}°/s"
        if self.detail == "branch":
            return f"joint {self.joint} would jump by {self.value:.0f}° (the path passes a singularity)"
        return f"the straight line passes a {self.detail} singularity of the M0609"


@dataclass(frozen=True)
class PathResult:
    """A checked move: where the arm ends and the first problem, if any.

    Attributes:
        q_end_rad: The joint position at the end (at the problem, when there is one).
        problem: The first problem, or ``None``.
    """

    q_end_rad: FloatArray = field(compare=False)
    problem: PathProblem | None


def home(arm: Arm) -> FloatArray:
    """The arm's home position (``robot.home_deg``) in radians."""
    out: FloatArray = np.radians(np.asarray(arm.home_deg, dtype=float))
    return out


def check_movel(
    kinematics: Kinematics,
    q_start_rad: FloatArray,
    target: FloatArray,
    speed_m_s: float,
    speeds_deg_s: tuple[float, ...],
    angular_speed_deg_s: float = 180.0,
    accelerations: tuple[float, float] | None = None,
) -> PathResult:
    """Checks a straight TCP line from joint position ``q_start_rad`` to ``target`` (``tcp2world``).

    Args:
        kinematics: The arm.
        q_start_rad: Where the arm is.
        target: The TCP's target pose, 4×4.
        speed_m_s: The TCP speed.
        speeds_deg_s: The joints' speed limits.
        angular_speed_deg_s: The TCP's rotation speed.
        accelerations: The TCP's linear (m/s²) and angular (°/s²) acceleration, if bounded: a short move then
            never reaches its cruise speed (its peak is ``√(a·L)``).

    Returns:
        The joint position at the end and the first problem, if any.
    """
    start = kinematics.tcp(q_start_rad)
    offset = target[:3, 3] - start[:3, 3]
    length = float(np.linalg.norm(offset))
    turn = Rotation.from_matrix(start[:3, :3].T @ target[:3, :3]).as_rotvec()
    angle = float(np.linalg.norm(turn))
    samples = max(1, math.ceil(max(length / STEP_M, angle / STEP_RAD)))
    rate = _path_rate(length, angle, speed_m_s, math.radians(angular_speed_deg_s), accelerations)
    step_s = 1.0 / (samples * rate) if rate > 0 else 0.0
    limits = np.radians(np.asarray(speeds_deg_s, dtype=float))
    q = np.asarray(q_start_rad, dtype=float)
    if not kinematics.inverse(target, q).is_reached:
        return PathResult(q, _unreachable(kinematics, target, 1.0))
    pose = start.copy()
    for i in range(1, samples + 1):
        s = i / samples
        if angle > 0:
            pose[:3, :3] = start[:3, :3] @ Rotation.from_rotvec(s * turn).as_matrix()
        pose[:3, 3] = start[:3, 3] + s * offset
        problem, q_next = _sample(kinematics, pose, q, s)
        if problem is None and step_s > 0:
            problem = _speed(q_next - q, step_s, limits, s, pose)
        if problem is not None:
            return PathResult(q, problem)
        q = q_next
    return PathResult(q, None)


def furthest_along(kinematics: Kinematics, q_start_rad: FloatArray, target: FloatArray) -> PathResult:
    """How far along the straight TCP line to ``target`` the arm goes before its first problem (no speeds).

    The line is sampled as :func:`check_movel` samples it, from the start (the target is not looked at first), each
    sample checked for reach, the joint limits and singularities.

    Args:
        kinematics: The arm.
        q_start_rad: Where the arm is.
        target: The TCP's target pose, 4×4.

    Returns:
        The joint position at the last sample the arm takes (the start, when it cannot take the first) and the
        first problem after it, or the target's joint position and ``None``.
    """
    start = kinematics.tcp(q_start_rad)
    offset = target[:3, 3] - start[:3, 3]
    turn = Rotation.from_matrix(start[:3, :3].T @ target[:3, :3]).as_rotvec()
    samples = max(1, math.ceil(max(float(np.linalg.norm(offset)) / STEP_M, float(np.linalg.norm(turn)) / STEP_RAD)))
    q = np.asarray(q_start_rad, dtype=float)
    pose = start.copy()
    for i in range(1, samples + 1):
        s = i / samples
        pose[:3, :3] = start[:3, :3] @ Rotation.from_rotvec(s * turn).as_matrix()
        pose[:3, 3] = start[:3, 3] + s * offset
        problem, q_next = _sample(kinematics, pose, q, s)
        if problem is not None:
            return PathResult(q, problem)
        q = q_next
    return PathResult(q, None)


def _path_rate(
    length: float, angle: float, speed: float, angular: float, accelerations: tuple[float, float] | None
) -> float:
    """The path parameter's peak rate (1/s): the slowest of the linear and the angular limits.

    Each is the cruise speed over the extent or, for a move too short to reach it, a triangular profile's ``√(a / L)``.
    """
    rates = []
    for extent, top, acc in ((length, speed, 0), (angle, angular, 1)):
        if extent > 0:
            rates.append(top / extent)
            if accelerations is not None:
                limit = accelerations[acc] if acc == 0 else math.radians(accelerations[acc])
                rates.append(math.sqrt(limit / extent))
    return min(rates) if rates else 0.0


def _sample(kinematics: Kinematics, pose: FloatArray, q: FloatArray, s: float) -> tuple[PathProblem | None, FloatArray]:
    """The solution at one sample and its problem (reach, limit, singularity, branch jump), if any."""
    where = (float(pose[0, 3]), float(pose[1, 3]), float(pose[2, 3]))
    result = kinematics.inverse(pose, q)
    if not result.is_reached:
        return _unreachable(kinematics, pose, s), q
    q_next = result.q_rad
    if result.beyond_limit is not None:
        j = result.beyond_limit
        value, limit = math.degrees(q_next[j]), math.degrees(kinematics.limits_rad[j])
        return PathProblem("joint_limit", j + 1, value, limit, s, where), q
    jump = np.abs(q_next - q)
    if float(jump.max()) > JUMP_RAD:
        j = int(jump.argmax())
        return PathProblem("singularity", j + 1, math.degrees(jump[j]), math.degrees(JUMP_RAD), s, where, "branch"), q
    sigma = float(np.linalg.svd(kinematics.jacobian(q_next), compute_uv=False)[-1])
    if sigma < SINGULAR_VALUE_MIN:
        return PathProblem("singularity", None, sigma, SINGULAR_VALUE_MIN, s, where, _which(q_next)), q
    return None, q_next


def _unreachable(kinematics: Kinematics, pose: FloatArray, s: float) -> PathProblem:
    """A ``reach`` problem at ``pose``: its distance from the base; ``wrist`` when within the reach."""
    base = kinematics.world2base @ pose
    distance = float(np.linalg.norm(base[:3, 3]))
    shoulder = float(np.linalg.norm(base[:3, 3] - (0.0, 0.0, SHOULDER_HEIGHT_M)))
    detail = "wrist" if shoulder <= REACH_M else ""
    where = (float(pose[0, 3]), float(pose[1, 3]), float(pose[2, 3]))
    return PathProblem("reach", None, distance, REACH_M, s, where, detail)


def _which(q: FloatArray) -> str:
    """Which singularity is nearest: the wrist's (joint 5 at 0), the elbow's (joint 3 at 0) or the shoulder's."""
    wrist, elbow = abs(math.sin(q[4])), abs(math.sin(q[2]))
    if min(wrist, elbow) > 0.1:
        return "shoulder"
    return "wrist" if wrist <= elbow else "elbow"


def _speed(dq: FloatArray, dt: float, limits: FloatArray, s: float, pose: FloatArray) -> PathProblem | None:
    speeds = np.abs(dq) / dt
    over = np.nonzero(speeds > limits * (1 + 1e-9))[0]
    if not len(over):
        return None
    j = int(over[0])
    where = (float(pose[0, 3]), float(pose[1, 3]), float(pose[2, 3]))
    return PathProblem("joint_speed", j + 1, math.degrees(speeds[j]), math.degrees(limits[j]), s, where)


def check_movej(
    kinematics: Kinematics,
    q_start_rad: FloatArray,
    q_target_rad: FloatArray,
    speed_deg_s: float,
    speeds_deg_s: tuple[float, ...],
) -> PathResult:
    """Checks a joint move: the target's limits and each joint's speed, the leading one at ``speed_deg_s``.

    Joint interpolation moves every joint at a constant share of the leading joint's speed, so the limits hold on
    the whole path when they hold at both ends, and each joint's speed is ``speed · |Δq_i| / max |Δq|``.
    """
    start = np.asarray(q_start_rad, dtype=float)
    target = np.asarray(q_target_rad, dtype=float)
    tcp = kinematics.tcp(target)
    where = (float(tcp[0, 3]), float(tcp[1, 3]), float(tcp[2, 3]))
    beyond = kinematics.beyond_limit(target)
    if beyond is not None:
        value, limit = math.degrees(target[beyond]), math.degrees(kinematics.limits_rad[beyond])
        return PathResult(start, PathProblem("joint_limit", beyond + 1, value, limit, 1.0, where))
    delta = np.abs(target - start)
    lead = float(delta.max())
    if lead > 0:
        speeds = speed_deg_s * delta / lead
        over = np.nonzero(speeds > np.asarray(speeds_deg_s) * (1 + 1e-9))[0]
        if len(over):
            j = int(over[0])
            tcp = kinematics.tcp(start)
            at = (float(tcp[0, 3]), float(tcp[1, 3]), float(tcp[2, 3]))
            return PathResult(start, PathProblem("joint_speed", j + 1, float(speeds[j]), speeds_deg_s[j], 0.0, at))
    return PathResult(target, None)
