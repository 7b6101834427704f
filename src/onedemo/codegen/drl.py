"""Doosan DRL for a skill: the paper's Algorithm 1.

A skill becomes ``def <skill>(<one pose per parameter>):``. When the frame is a node, the function first
makes that node's pose a user coordinate system (``user = set_user_cart_coord(<node>, ref=DR_WORLD)``);
then each waypoint becomes ``movel(posx(x, y, z, a, b, c), ref=user)`` with the waypoint in the frame, in
millimetres and ZYZ degrees (``ref=DR_WORLD`` for a world-frame skill). A skill stored piecewise (the default
method's non-atomic demonstrations) makes one coordinate system per part, ``user_1``, ``user_2``…, and each
waypoint moves relative to the frame of its part. Where σ changes between waypoints
the gripper helper ``gripper_close()`` or ``gripper_open()`` follows the move. The helpers are defined once
on top of a file through ``set_digital_output`` on configurable channels. The text is valid Python syntax
(DRL is Python-based) and uses only literals, names and calls, so onedemo's own restricted interpreter can
execute it.
"""

from __future__ import annotations

from dataclasses import dataclass

from onedemo.geometry import posx_from_pose
from onedemo.skill.model import Skill


@dataclass(frozen=True)
class GripperIO:
    """Digital outputs driving the gripper: a close channel, an open channel, and a settling time."""

    close_channel: int = 1
    open_channel: int = 2
    settle_s: float = 0.5


def format_number(value: float) -> str:
    """A fixed-point number with 3 decimals and no negative zero."""
    text = f"{value:.3f}"
    return "0.000" if text == "-0.000" else text


def drl_helpers(io: GripperIO = GripperIO()) -> str:
    """The gripper helpers, defined once at the top of a DRL file."""
    return (
        "def gripper_close():\n"
        f"    set_digital_output({io.open_channel}, 0)\n"
        f"    set_digital_output({io.close_channel}, 1)\n"
        f"    wait({io.settle_s})\n"
        "\n\n"
        "def gripper_open():\n"
        f"    set_digital_output({io.close_channel}, 0)\n"
        f"    set_digital_output({io.open_channel}, 1)\n"
        f"    wait({io.settle_s})\n"
    )


def drl_function(skill: Skill) -> str:
    """The DRL function of one skill (Algorithm 1)."""
    args = ", ".join(p.var for p in skill.parameters)
    lines = [f"def {skill.name}({args}):"]
    lines += [f"    # pre: {lit.pddl()}" for lit in skill.preconditions]
    lines += [f"    # effect: {lit.pddl()}" for lit in skill.effects]
    refs = []
    for i, frame in enumerate(skill.frames, start=1):
        user = "user" if len(skill.frames) == 1 else f"user_{i}"
        part = "" if len(skill.frames) == 1 else f" part {i}:"
        lines.append(f"    # frame:{part} {frame.branch} ({frame.var or 'world'} at {frame.instant})")
        if frame.var is not None:
            lines.append(f"    {user} = set_user_cart_coord({frame.var}, ref=DR_WORLD)")
        refs.append(user if frame.var is not None else "DR_WORLD")
    closed = skill.closed_at_start
    previous = ""
    for waypoint in skill.waypoints:
        values = ", ".join(format_number(v) for v in posx_from_pose(waypoint.gripper2frame))
        ref = refs[waypoint.part]
        if values + ref != previous:  # a gripper waypoint where the robot already stands needs no move
            lines.append(f"    movel(posx({values}), ref={ref})")
        previous = values + ref
        if waypoint.closed and not closed:
            lines.append("    gripper_close()")
        elif closed and not waypoint.closed:
            lines.append("    gripper_open()")
        closed = waypoint.closed
    if len(lines) == 1:
        lines.append("    pass")
    return "\n".join(lines) + "\n"


def drl_skill_file(skill: Skill, io: GripperIO = GripperIO()) -> str:
    """A self-contained DRL file for one skill: the helpers, then the skill function."""
    head = f"# onedemo skill {skill.name}: generated from one demonstration, do not edit\n\n"
    return head + drl_helpers(io) + "\n\n" + drl_function(skill)
