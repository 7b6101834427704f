"""URScript for skills and programs (Universal Robots).

A skill becomes ``def <skill>(<one pose per parameter>): … end``. Each waypoint in the skill's frame A
becomes ``movel(pose_trans(<frame parameter>, p[x, y, z, rx, ry, rz]))`` — ``pose_trans`` composes the
frame's pose with the waypoint, as ``set_user_cart_coord`` does in DRL — or ``movel(p[…])`` for a
world-frame skill; poses are in metres with rotation vectors in radians. Where σ changes between
waypoints ``gripper_close()`` or ``gripper_open()`` follows the move; the helpers drive the gripper with
``set_digital_out`` on the channels of :class:`onedemo.codegen.drl.GripperIO`. A program is one
``def onedemo_program(): … end`` holding the helpers, each needed skill once, then the calls with the
objects' poses as ``p[…]`` literals. Identifiers that URScript reserves get a trailing ``_``.
"""

from __future__ import annotations

from onedemo.codegen.drl import GripperIO
from onedemo.codegen.program import DEFAULT_IO, HEADER, TRANSIT_SPEED_MM_S, Program, step_comment
from onedemo.geometry import Pose, urpose_from_pose
from onedemo.skill.model import Skill

RESERVED = frozenset(
    {
        "def", "end", "if", "elif", "else", "while", "for", "return", "thread", "run", "join", "kill", "halt",
        "global", "local", "True", "False", "and", "or", "not", "xor", "break", "continue", "pass", "p",
        "pose_trans", "movel", "movej", "sleep", "set_digital_out", "gripper_close", "gripper_open",
        "onedemo_program", "textmsg",
    }
)  # fmt: skip
"""URScript keywords and the names our programs use; a parameter or skill of that name gets a ``_``."""

INDENT = "  "


def ur_number(value: float) -> str:
    """A fixed-point number with 4 decimals and no negative zero."""
    text = f"{value:.4f}"
    return "0.0000" if text == "-0.0000" else text


def ur_pose(pose: Pose) -> str:
    """A URScript pose literal ``p[x, y, z, rx, ry, rz]``."""
    return "p[" + ", ".join(ur_number(v) for v in urpose_from_pose(pose)) + "]"


def ur_identifier(name: str) -> str:
    """``name``, or ``name_`` when URScript reserves it."""
    return name + "_" if name in RESERVED else name


def urscript_helpers(io: GripperIO = DEFAULT_IO) -> list[str]:
    """The gripper helper functions, one line per element, unindented."""
    return [
        "def gripper_close():",
        f"{INDENT}set_digital_out({io.open_channel}, False)",
        f"{INDENT}set_digital_out({io.close_channel}, True)",
        f"{INDENT}sleep({io.settle_s})",
        "end",
        "def gripper_open():",
        f"{INDENT}set_digital_out({io.close_channel}, False)",
        f"{INDENT}set_digital_out({io.open_channel}, True)",
        f"{INDENT}sleep({io.settle_s})",
        "end",
    ]


def urscript_function(skill: Skill) -> list[str]:
    """The URScript function of one skill, one line per element, unindented."""
    args = ", ".join(ur_identifier(p.var) for p in skill.parameters)
    lines = [f"def {ur_identifier(skill.name)}({args}):"]
    lines += [f"{INDENT}# pre: {lit.pddl()}" for lit in skill.preconditions]
    lines += [f"{INDENT}# effect: {lit.pddl()}" for lit in skill.effects]
    for i, part in enumerate(skill.frames, start=1):
        label = "" if len(skill.frames) == 1 else f" part {i}:"
        lines.append(f"{INDENT}# frame:{label} {part.branch} ({part.var or 'world'} at {part.instant})")
    frames = [ur_identifier(f.var) if f.var is not None else None for f in skill.frames]
    closed = skill.closed_at_start
    previous = ""
    for waypoint in skill.waypoints:
        frame = frames[waypoint.part]
        target = f"pose_trans({frame}, {ur_pose(waypoint.gripper2frame)})" if frame else ur_pose(waypoint.gripper2frame)
        if target != previous:  # a gripper waypoint where the robot already stands needs no move
            lines.append(f"{INDENT}movel({target})")
        previous = target
        if waypoint.closed and not closed:
            lines.append(f"{INDENT}gripper_close()")
        elif closed and not waypoint.closed:
            lines.append(f"{INDENT}gripper_open()")
        closed = waypoint.closed
    lines.append("end")
    return lines


def format_urscript_program(program: Program, io: GripperIO = DEFAULT_IO) -> str:
    """The URScript program: one ``def`` with the helpers, each needed skill once, then the calls."""
    body = urscript_helpers(io)
    for skill in program.skills:
        body += urscript_function(skill)
    for i, call in enumerate(program.calls, start=1):
        body.append(f"# {step_comment(i, call.step)}")
        body += [f"movel({ur_pose(pose)}, v={TRANSIT_SPEED_MM_S / 1000})" for pose in call.transit]
        body.append(f"{ur_identifier(call.skill.name)}({', '.join(ur_pose(pose) for _, pose in call.poses)})")
    if not program.calls:
        body.append("# the goal holds already: nothing to do")
    lines = [f"# {HEADER}", "def onedemo_program():", *(INDENT + line for line in body), "end"]
    return "\n".join(lines) + "\n"
