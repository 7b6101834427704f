"""Where the page's motions take the gripper: jogs, moves above a node, and the workspace they must stay in.

The pendant's simulated stand-in for kinaesthetic guidance. A jog is a world offset of the TCP and a turn about
the world's vertical axis (the tool keeps pointing where it pointed). "Move above" takes the TCP 10 cm
(:data:`HOVER_M`) above a node with its orientation kept: above an object's centre when the gripper is empty (two
5 cm steps down put the fingertips at the centre, where a grasp holds it), and, with an object held, 10 cm plus
5 mm (:data:`CLEARANCE_M`) above the target's top for the held object's bottom (two steps down leave it 5 mm
above, where opening lets it settle), the target's top being the table for a spot. Every target is checked
against the workspace before anything moves: x and y within :data:`WORKSPACE_M` of the origin, the TCP between
:data:`MIN_HEIGHT_M` and :data:`MAX_HEIGHT_M` above the table, and at most :data:`MAX_STEP_M` for a jog.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from scipy.spatial.transform import Rotation

from onedemo.geometry import Pose
from onedemo.pendant.refused import PendantError
from onedemo.scene.model import GRIPPER, OBJECT, Header
from onedemo.sim.arm import PAD_BEYOND_TCP_M

HOVER_M = 0.10
CLEARANCE_M = 0.005
WORKSPACE_M = 1.0
MIN_HEIGHT_M = PAD_BEYOND_TCP_M + 0.003
"""The TCP's lowest height above the table: the jaws, which reach 1 cm beyond it, stay 3 mm clear of the table
(a jaw on the table is a protective stop of the arm)."""
MAX_HEIGHT_M = 0.8
MAX_STEP_M = 0.5


def jog_target(here: Pose, dx: float, dy: float, dz: float, dyaw: float) -> Pose:
    """The TCP pose a jog leads to: ``here`` moved by ``(dx, dy, dz)`` and turned by ``dyaw`` about world z.

    Raises:
        PendantError: The jog is longer than :data:`MAX_STEP_M` or turns more than π (422).
    """
    length = math.hypot(dx, dy, dz)
    if length > MAX_STEP_M or abs(dyaw) > math.pi:
        raise PendantError(
            f"jog: expected at most {MAX_STEP_M} m and π rad in one step, found {length:.3f} m and {abs(dyaw):.3f} rad",
            422,
        )
    turned = Rotation.from_euler("z", dyaw) * Rotation.from_quat(here.quaternion)
    x, y, z, w = (float(v) for v in turned.as_quat())
    px, py, pz = here.position
    return Pose((px + dx, py + dy, pz + dz), (x, y, z, w))


def above_target(
    header: Header,
    here: Pose,
    held: str | None,
    node: str,
    pose_of: Callable[[str], Pose],
    x: float | None,
    y: float | None,
) -> Pose:
    """The TCP pose above ``node`` (see the module's description), or above the table point ``(x, y)``.

    Raises:
        PendantError: An unknown node, the gripper or the held object itself, or neither a node nor a point (422).
    """
    if not node:
        if x is None or y is None:
            raise PendantError("move_above: expected a node or a point x, y, found neither", 422)
        return Pose((x, y, header.table_z + HOVER_M), here.quaternion)
    try:
        target = header.node(node)
    except KeyError:
        raise PendantError(f"move_above: expected a node of the cell, found {node!r}", 422) from None
    if target.kind == GRIPPER or node == held:
        raise PendantError(f"move_above: expected an object or a spot the gripper does not hold, found {node!r}", 422)
    tx, ty, tz = pose_of(node).position
    if target.kind == OBJECT and held is None:
        return Pose((tx, ty, tz + HOVER_M), here.quaternion)
    top = tz + target.size_m[2] / 2 if target.kind == OBJECT else tz
    lift = header.node(held).size_m[2] / 2 + CLEARANCE_M if held is not None else 0.0
    return Pose((tx, ty, top + lift + HOVER_M), here.quaternion)


def check_reach(header: Header, here: Pose, target: Pose, what: str, long: bool = False) -> None:
    """Refuses a target outside the workspace, or (unless ``long``) farther than :data:`MAX_STEP_M` from ``here``.

    Raises:
        PendantError: The target is out of reach (422).
    """
    x, y, z = target.position
    table = header.table_z
    if abs(x) > WORKSPACE_M or abs(y) > WORKSPACE_M or not table + MIN_HEIGHT_M <= z <= table + MAX_HEIGHT_M:
        raise PendantError(
            f"{what}: expected the gripper inside the workspace (x and y within ±{WORKSPACE_M:g} m, z from "
            f"{1000 * MIN_HEIGHT_M:g} mm to {MAX_HEIGHT_M:g} m above the table), found ({x:.3f}, {y:.3f}, {z:.3f})",
            422,
        )
    distance = here.distance_to(target)
    if not long and distance > MAX_STEP_M + 1e-9:
        raise PendantError(f"{what}: expected a move of at most {MAX_STEP_M} m, found {distance:.3f} m", 422)
