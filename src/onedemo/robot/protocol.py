"""The one protocol the executor drives a robot cell through: move, grip, wait, observe (pure, for any controller).

A :class:`CellDriver` is what stands between the generated program and a robot. The restricted interpreter
(:mod:`onedemo.robot.interpreter`) steps the program's skill functions one built-in call at a time and the
executor turns each ``movel`` into :meth:`CellDriver.move`, each switch of the gripper's close or open output
into :meth:`CellDriver.grip`, each ``wait`` into :meth:`CellDriver.wait`; before and after every skill, and
periodically while a move or a wait runs, it asks :meth:`CellDriver.observe` what the cell looks like (every
object's pose, the TCP, the gripper state: what a camera and the controller report) and grounds the semantic
network from it.

**Watching a motion.** :meth:`CellDriver.move` and :meth:`CellDriver.wait` take a ``watch``: a callable the
driver calls about every ``watch_period_s`` of the motion with nothing to return. When the watch raises, the
driver stops the arm at once, where it is, and lets the exception propagate: this is how a held object that
slips is noticed during transport and not at the end of the skill.

This module is pure: it imports no simulator. :class:`onedemo.sim.driver.MujocoDriver` implements the
protocol on the MuJoCo cell, and ``docs/architecture.md`` describes a controller adapter for a Doosan or a UR
arm against the same protocol.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from onedemo.geometry import Pose
from onedemo.jsonfile import JsonObject
from onedemo.scene.model import Header, Observation

Watch = Callable[[], None]
"""Called periodically during a motion; raising stops the motion at once (and propagates)."""

WATCH_PERIOD_S = 1.0 / 30.0
"""How often a motion is watched: a 30 Hz camera."""


STOP_KINDS = ("reach", "joint_limit", "joint_speed", "singularity", "contact")
"""Why a controller halts a program: a pose out of reach, a joint limit, a joint's speed, a singularity, a contact."""


@dataclass(frozen=True)
class Stop:
    """A protective stop of the arm: the controller halted the motion where it was.

    Attributes:
        kind: One of :data:`STOP_KINDS`.
        bodies: What it concerns: the joint, the TCP, or the two bodies in contact.
        force_n: The contact force (0 for a stop that is not a contact).
        words: One sentence saying what happened.
    """

    kind: str
    bodies: tuple[str, ...]
    force_n: float
    words: str

    def to_json(self, step: int | None, line: int | None) -> JsonObject:
        """``final.json``'s ``stop``: the step and program line it happened at, the kind, bodies and force."""
        return {
            "step": step,
            "line": line,
            "kind": self.kind,
            "bodies": list(self.bodies),
            "force_n": round(self.force_n, 1),
            "words": self.words,
        }


class ProtectiveStop(Exception):  # noqa: N818 (the controller's own name for it)
    """Raised by a driver's motion when the controller halts the arm (the arm stands where the stop left it)."""

    def __init__(self, stop: Stop) -> None:
        super().__init__(stop.words)
        self.stop = stop


class CellDriver(Protocol):
    """A robot cell as the executor drives it: move, grip, wait, observe."""

    @property
    def header(self) -> Header:
        """The nodes of the cell (objects, spots, the gripper)."""

    @property
    def t_s(self) -> float:
        """The cell's clock in seconds (simulated or the controller's)."""

    def move(self, target: Pose, speed_m_s: float, watch: Watch | None = None) -> None:
        """Moves the TCP in a straight line to ``target`` at a mean speed; stops at once when ``watch`` raises.

        Raises:
            ProtectiveStop: The controller halted the arm (out of reach, a joint limit or speed, a singularity,
                a contact).
        """

    def move_joints(
        self, target_deg: tuple[float, ...], speed_deg_s: float, acc_deg_s2: float, watch: Watch | None = None
    ) -> None:
        """Moves the joints to ``target_deg`` (``movej``), the leading joint at most ``speed_deg_s`` and ``acc_deg_s2``.

        Raises:
            ProtectiveStop: The controller halted the arm (a joint limit, a contact).
        """

    def grip(self, closed: bool) -> None:
        """Closes (grasping what the TCP is in) or opens the gripper."""

    def grasp_holds(self) -> bool:
        """Whether the closed fingers hold a part (what a grasp-confirming input reports).

        That is: the fingers are not fully closed and a part is between them.
        """

    def wait(self, seconds: float, watch: Watch | None = None) -> None:
        """Lets time pass with the arm standing still; stops waiting at once when ``watch`` raises."""

    def observe(self) -> Observation:
        """Every object's pose, the TCP and the gripper state, now."""
