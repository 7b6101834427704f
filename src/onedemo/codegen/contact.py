"""Contact-aware frames: where a call's motion runs, from the sizes of the plan's scene and the part in hand.

A skill's motion is stored in the frame of a node (:mod:`onedemo.skill.frames`, the paper's Fig. 5), and its
contacts (:class:`onedemo.skill.model.Contact`) say how the grasp or the release touched, in terms of the sizes
it was taught with. For a call in a plan, each part of the motion that holds a contact is moved straight up or
down (along the world's z: frames are upright) so that the contact happens where the plan's sizes ask:

- **Grasp.** The taught grasp closed at the fraction ``f = (grasp_m + h₀/2) / h₀`` of the part's height. The
  plan's part, ``h`` tall, is grasped at ``f·h − h/2`` above its centre, clamped inside what the fingers can do:
  the fingertips (the TCP) at least :data:`TIP_CLEARANCE_M` above the part's bottom, the palm (the fingers'
  length above the TCP) at least :data:`PALM_CLEARANCE_M` above its top, and the pads at least
  :data:`MIN_GRIP_M` (a quarter of a small part) below its top.
- **Release.** The TCP opens at ``top + gap + h/2 + held`` above the support's pose: the support's top (half an
  object's height, a spot's 0), the taught gap between the part's bottom and that top held within
  [:data:`GAP_MIN_M`, :data:`GAP_MAX_M`], half the part's height, and how far above its centre the TCP holds it
  in this plan (the skill's own grasp, else the poses tracked through the plan). So the part's bottom is
  0–5 mm above the support when the gripper opens, whatever the sizes.

The shift of a part is the wanted contact height minus the contact waypoint's height in the frame as taught; a
part with two contacts takes its first. Without sizes (no nodes given) or contacts every shift is 0 and the
motion replays as taught.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from onedemo.codegen.hardware import Jaws
from onedemo.geometry import Pose
from onedemo.scene.model import GRIPPER, OBJECT, Node
from onedemo.skill.model import Contact, Skill

TIP_CLEARANCE_M = 0.002
"""The fingertips stay at least this far above a grasped part's bottom (and so above its support)."""

PALM_CLEARANCE_M = 0.003
"""The palm stays at least this far above a grasped part's top."""

MIN_GRIP_M = 0.01
"""The pads reach at least this far below a part's top (a quarter of a part smaller than four times it)."""

GAP_MIN_M = 0.001
"""The smallest gap between a released part's bottom and its support's top."""

GAP_MAX_M = 0.004
"""The largest: the part drops at most this far."""


@dataclass(frozen=True)
class ContactFrames:
    """The frames of one call and what a grasp in it leaves in hand.

    Attributes:
        frames: Each part's frame in the world (its node's pose, shifted up or down by its contact).
        shifts_m: Each part's shift along z.
        held_m: For each part grasped in this call: how far above its centre the TCP holds it.
    """

    frames: tuple[Pose, ...]
    shifts_m: tuple[float, ...]
    held_m: Mapping[str, float] = field(default_factory=dict)


def contact_frames(
    skill: Skill,
    binding: Mapping[str, str],
    poses: Mapping[str, Pose],
    nodes: Mapping[str, Node] | None,
    jaws: Jaws,
) -> ContactFrames:
    """The frame of each part of a call, moved so that its contacts fit the plan's sizes.

    Args:
        skill: The skill called.
        binding: Its variables → the step's objects (original names).
        poses: Every object's pose when the step starts.
        nodes: The plan's nodes by name (their sizes), or ``None`` to replay the motion as taught.
        jaws: The gripper (its fingers' length).
    """
    base = [poses[binding[f.var]] if f.var is not None else Pose.identity() for f in skill.frames]
    shifts = [0.0] * len(base)
    held: dict[str, float] = {}
    done: set[int] = set()
    for contact in skill.contacts:
        if nodes is None:
            break
        waypoint = skill.waypoints[contact.waypoint]
        part = waypoint.part
        frame = skill.frames[part]
        obj = binding.get(contact.var, "")
        if part in done or frame.var is None or obj not in nodes or binding[frame.var] not in nodes:
            continue
        height = nodes[obj].size_m[2]
        taught_z = waypoint.gripper2frame.position[2]
        if contact.kind == "grasp":
            wanted = grasp_height_m(contact, height, jaws)
            held[contact.var] = wanted
        else:
            holding = held.get(contact.var, _holding_m(skill, binding, poses, contact))
            gap = min(max(contact.gap_m, GAP_MIN_M), GAP_MAX_M)
            wanted = top_above_pose_m(nodes[binding[frame.var]]) + gap + height / 2 + holding
        shifts[part] = wanted - taught_z
        done.add(part)
    frames = tuple(
        Pose((p.position[0], p.position[1], p.position[2] + dz), p.quaternion)
        for p, dz in zip(base, shifts, strict=True)
    )
    return ContactFrames(frames, tuple(shifts), held)


def grasp_height_m(contact: Contact, height_m: float, jaws: Jaws) -> float:
    """How far above a part's centre the TCP closes on a part ``height_m`` tall: the taught fraction, clamped."""
    fraction = (contact.grasp_m + contact.part_height_m / 2) / contact.part_height_m
    half = height_m / 2
    low = max(-half + TIP_CLEARANCE_M, half - jaws.finger.length_m + PALM_CLEARANCE_M)
    high = half - min(MIN_GRIP_M, height_m / 4)
    return min(max(fraction * height_m - half, low), max(high, low))


def centred_in_jaws(object2gripper: Pose) -> Pose:
    """Where a part sits in the gripper once the jaws have closed on it: centred between them.

    The jaws close along the TCP's y axis, both at once and symmetric about the TCP, so a part grasped off the
    TCP along that axis is pushed until its centre is on it (the other two coordinates and the orientation are
    kept: the pads slide along nothing else).
    """
    x, _, z = object2gripper.position
    return Pose((x, 0.0, z), object2gripper.quaternion)


def upright(pose: Pose) -> Pose:
    """The pose turned only about the world's z: a part set down on a flat support rests flat (its yaw kept)."""
    r = pose.rotation_rows()
    # the yaw of the part's x axis, or of its y axis when x points (almost) straight up or down
    yaw = math.atan2(r[3], r[0]) if math.hypot(r[0], r[3]) > 1e-6 else math.atan2(-r[1], r[4])
    return Pose(pose.position, (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)))


def top_above_pose_m(node: Node) -> float:
    """A support's top above its pose: half an object's height; a spot's pose is its top."""
    return node.size_m[2] / 2 if node.kind == OBJECT else 0.0


def _holding_m(skill: Skill, binding: Mapping[str, str], poses: Mapping[str, Pose], contact: Contact) -> float:
    """How far above a held part's centre the TCP holds it, from the tracked poses (else as taught)."""
    grippers = [p.var for p in skill.parameters if p.cls == GRIPPER]
    obj = binding.get(contact.var, "")
    if not grippers or obj not in poses or binding[grippers[0]] not in poses:
        return contact.grasp_m
    return poses[binding[grippers[0]]].position[2] - poses[obj].position[2]
