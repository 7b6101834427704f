"""The arm on the page: its drawing from the joints, and the drag of its TCP that stands in for guiding it by hand.

**The drawing.** :func:`arm_points` puts the M0609 at the cell's measured joint position through the project's
forward kinematics (:class:`onedemo.robot.kinematics.Kinematics`, the one the simulation and the plan-time
check use) and gives six points of the world, in this order: the base (``base_0``), the shoulder (joint 2), the
elbow (joint 3), the wrist centre (joints 4 to 6 meet there), the flange and the TCP. The page draws the links
between them, so a teacher sees where the arm is without the live image.

**The drag** (:func:`plan_drag`) is the paper's kinaesthetic teaching as a page can do it: the teacher drags the
TCP to a point and the arm follows on the straight line, the tool keeping its orientation, as a hand-guided arm
does. Where the arm cannot follow, it goes as far as it can and stops there, with one line saying why, instead of
a protective stop that refuses the motion:

1. the line is first cut where it leaves the workspace (x and y within :data:`onedemo.pendant.motion.WORKSPACE_M`,
   the TCP at most :data:`~onedemo.pendant.motion.MAX_HEIGHT_M` above the table and at least :data:`FLOOR_M`, so
   that the jaws, which reach 1 cm beyond the TCP, stay 3 mm clear of it): the TCP stops at its edge, in the
   direction it was dragged;
2. the line to it is walked as the controller's ``movel`` samples it, by the same inverse kinematics from the
   current joints (:func:`onedemo.robot.paths.furthest_along`); the first sample beyond a joint limit, out of
   reach or at a singularity ends it, and the arm's target is the last sample it can take.

The message names the joint in the arm's own words (joint 1 turns the base, 2 the shoulder, 3 the elbow, 4–6 the
wrist) and its limit, or the reach, and how far short of the dragged point the TCP stays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from onedemo.geometry import FloatArray, Pose
from onedemo.pendant.motion import MAX_HEIGHT_M, MIN_HEIGHT_M, WORKSPACE_M
from onedemo.robot.kinematics import REACH_M, Kinematics, links
from onedemo.robot.paths import PathProblem, furthest_along

POINTS = ("base", "shoulder", "elbow", "wrist", "flange", "tcp")
"""The points of :func:`arm_points`, in order."""
JOINT_WORDS = ("the base", "the shoulder", "the elbow", "the wrist's first joint", "the wrist's second joint",
               "the wrist's last joint")  # fmt: skip
"""What each joint of the M0609 turns, in the teacher's words."""

FLOOR_M = MIN_HEIGHT_M
"""The lowest a dragged TCP goes above the table, as a jog's: the jaws' tips 3 mm clear of it."""

LimitKind = Literal["workspace", "reach", "joint_limit", "singularity"]


def arm_points(kinematics: Kinematics, joints_deg: tuple[float, ...]) -> list[list[float]]:
    """The six points of the arm at ``joints_deg`` (see :data:`POINTS`), world frame, rounded to 0.1 mm.

    In plain floats on :func:`onedemo.robot.kinematics.links` (every live document carries them: less than half
    the time of the 4×4 stack of :meth:`~onedemo.robot.kinematics.Kinematics.forward`).
    """
    chain_links = links([math.radians(v) for v in joints_deg])
    (r00, r01, r02, tx), (r10, r11, r12, ty), (r20, r21, r22, tz) = kinematics.base2world[:3].tolist()
    ox, oy, oz = kinematics.tcp2flange[:3, 3].tolist()
    f = chain_links[5]
    tcp = (
        f[9] + f[0] * ox + f[1] * oy + f[2] * oz,
        f[10] + f[3] * ox + f[4] * oy + f[5] * oz,
        f[11] + f[6] * ox + f[7] * oy + f[8] * oz,
    )
    local = [(0.0, 0.0, 0.0), chain_links[1][9:], chain_links[2][9:], chain_links[3][9:], f[9:], tcp]
    return [
        [
            round(r00 * x + r01 * y + r02 * z + tx, 4),
            round(r10 * x + r11 * y + r12 * z + ty, 4),
            round(r20 * x + r21 * y + r22 * z + tz, 4),
        ]
        for x, y, z in local
    ]


@dataclass(frozen=True)
class Limit:
    """What stopped a drag short of its point.

    Attributes:
        kind: ``workspace``, ``reach``, ``joint_limit`` or ``singularity``.
        joint: The joint (1 to 6) for a joint limit or a jump, else ``None``.
        value: The joint's angle there (°), the point's distance from the base (m), or the smallest singular value.
        limit: The joint's limit (± °), the reach (m), or the smallest singular value allowed.
        detail: For ``reach``, ``wrist`` when the point is within the reach but not with the gripper pointing as
            it does; for a singularity, which (``wrist``, ``elbow``, ``shoulder`` or ``branch``).
    """

    kind: LimitKind
    joint: int | None
    value: float
    limit: float
    detail: str = ""


@dataclass(frozen=True)
class Drag:
    """Where a drag takes the TCP.

    Attributes:
        target: The TCP's target: the dragged point, or as far towards it as the arm goes.
        reached: Whether the target is the dragged point.
        limit: What stopped the arm short of it, if anything.
        message: One line for the teacher ("" when the point is reached).
    """

    target: Pose
    reached: bool
    limit: Limit | None
    message: str


Point = tuple[float, float, float]


def workspace_point(here: Point, point: Point, table_z: float) -> Point:
    """Where the line from ``here`` to ``point`` leaves the drag's workspace (``point`` itself when it does not).

    From a TCP outside the workspace (below the drag's floor after a jog), the nearest point of the box.
    """
    low = (-WORKSPACE_M, -WORKSPACE_M, table_z + FLOOR_M)
    high = (WORKSPACE_M, WORKSPACE_M, table_z + MAX_HEIGHT_M)
    if not all(lo - 1e-9 <= v <= hi + 1e-9 for v, lo, hi in zip(here, low, high, strict=True)):
        x, y, z = (max(lo, min(hi, v)) for v, lo, hi in zip(point, low, high, strict=True))
        return x, y, z
    share = 1.0
    for start, end, lo, hi in zip(here, point, low, high, strict=True):
        if end > hi:
            share = min(share, (hi - start) / (end - start))
        elif end < lo:
            share = min(share, (lo - start) / (end - start))
    share = max(0.0, share)
    x, y, z = (a + share * (b - a) for a, b in zip(here, point, strict=True))
    return x, y, z


def plan_drag(kinematics: Kinematics, joints_deg: tuple[float, ...], here: Pose, point: Point, table_z: float) -> Drag:
    """The TCP's target when the teacher drags it from ``here`` to ``point`` (see the module's description).

    Args:
        kinematics: The arm.
        joints_deg: Its joint position now.
        here: The TCP pose now (its orientation is kept).
        point: The dragged point, world frame.
        table_z: The table's height.
    """
    inside = workspace_point(here.position, point, table_z)
    wanted = Pose(inside, here.quaternion)
    q = np.radians(np.asarray(joints_deg, dtype=float))
    walked = furthest_along(kinematics, q, wanted.matrix())
    if walked.problem is None:
        target = wanted
        limit = None if math.dist(inside, point) < 1e-9 else Limit("workspace", None, 0.0, 0.0)
    else:
        target = Pose(tcp_position(kinematics, walked.q_end_rad), here.quaternion)
        limit = _limit(walked.problem)
    if limit is None:
        return Drag(target, True, None, "")
    short_mm = 1000 * math.dist(target.position, point)
    return Drag(target, False, limit, f"{_words(limit)}: the arm stops there, {short_mm:.0f} mm short of the point")


def _limit(problem: PathProblem) -> Limit:
    if problem.kind == "joint_limit":
        return Limit("joint_limit", problem.joint, problem.value, problem.limit)
    if problem.kind == "reach":
        return Limit("reach", None, problem.value, problem.limit, problem.detail)
    return Limit("singularity", problem.joint, problem.value, problem.limit, problem.detail)


def _words(limit: Limit) -> str:
    if limit.kind == "joint_limit":
        assert limit.joint is not None
        return f"joint {limit.joint} ({JOINT_WORDS[limit.joint - 1]}) is at its limit of ±{limit.limit:.0f}°"
    if limit.kind == "reach" and limit.detail == "wrist":
        return (
            "the arm is stretched as far as it reaches with the gripper pointing as it does, "
            f"{limit.value:.2f} m from its base"
        )
    if limit.kind == "reach":
        return f"the TCP is at the edge of the M0609's reach of {REACH_M:.1f} m"
    if limit.kind == "workspace":
        return (
            f"the TCP is at the edge of the workspace (x and y within ±{WORKSPACE_M:g} m, "
            f"{1000 * FLOOR_M:g} mm to {MAX_HEIGHT_M:g} m above the table)"
        )
    if limit.detail == "branch":
        return f"joint {limit.joint} would swing round at once (a singularity, where two of the arm's axes line up)"
    where = {"wrist": "its wrist", "elbow": "its elbow", "shoulder": "its shoulder"}.get(limit.detail, "it")
    return f"the arm would pass a singularity of {where} (two of its axes lining up), where it cannot move steadily"


def tcp_position(kinematics: Kinematics, q_rad: FloatArray) -> tuple[float, float, float]:
    """The TCP's position at joint position ``q_rad``."""
    x, y, z = (float(v) for v in kinematics.tcp(q_rad)[:3, 3])
    return x, y, z
