"""The one protocol the executor drives a robot cell through — move, grip, wait, observe — and the MuJoCo cell's side.

A :class:`CellDriver` is what stands between the generated program and a robot. The restricted interpreter
(:mod:`onedemo.sim.interpreter`) steps the program's skill functions one built-in call at a time and the
executor turns each ``movel`` into :meth:`CellDriver.move`, each switch of the gripper's close or open output
into :meth:`CellDriver.grip`, each ``wait`` into :meth:`CellDriver.wait`; before and after every skill, and
periodically while a move or a wait runs, it asks :meth:`CellDriver.observe` what the cell looks like (every
object's pose, the TCP, the gripper state: what a camera and the controller report) and grounds the semantic
network from it.

**Watching a motion.** :meth:`CellDriver.move` and :meth:`CellDriver.wait` take a ``watch``: a callable the
driver calls about every ``watch_period_s`` of the motion with nothing to return. When the watch raises, the
driver stops the arm at once, where it is, and lets the exception propagate: this is how a held object that
slips is noticed during transport and not at the end of the skill.

:class:`MujocoDriver` implements the protocol on :class:`onedemo.sim.cell.Cell`: a move is the cell's
minimum-jerk straight line of the mocap gripper, a watch is an observer of the physics steps called every
``watch_period_s`` of simulated time, and raising from it leaves the gripper where the last physics step put
it (the motion stops mid-way). ``docs/architecture.md`` describes a controller adapter for a Doosan or a UR
arm against the same protocol.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

from onedemo.geometry import Pose
from onedemo.scene.model import Header, Observation
from onedemo.sim.cell import Cell

Watch = Callable[[], None]
"""Called periodically during a motion; raising stops the motion at once (and propagates)."""

WATCH_PERIOD_S = 1.0 / 30.0
"""How often a motion is watched: a 30 Hz camera."""


class CellDriver(Protocol):
    """A robot cell as the executor drives it: move, grip, wait, observe."""

    @property
    def header(self) -> Header:
        """The nodes of the cell (objects, spots, the gripper)."""

    @property
    def t_s(self) -> float:
        """The cell's clock in seconds (simulated or the controller's)."""

    def move(self, target: Pose, speed_m_s: float, watch: Watch | None = None) -> None:
        """Moves the TCP in a straight line to ``target`` at a mean speed; stops at once when ``watch`` raises."""

    def grip(self, closed: bool) -> None:
        """Closes (grasping what the TCP is in) or opens the gripper."""

    def wait(self, seconds: float, watch: Watch | None = None) -> None:
        """Lets time pass with the arm standing still; stops waiting at once when ``watch`` raises."""

    def observe(self) -> Observation:
        """Every object's pose, the TCP and the gripper state, now."""


class MujocoDriver:
    """The MuJoCo cell behind the protocol.

    Args:
        cell: The cell.
        watch_period_s: Simulated time between two calls of a motion's watch.
    """

    def __init__(self, cell: Cell, watch_period_s: float = WATCH_PERIOD_S) -> None:
        self.cell = cell
        self.watch_period_s = watch_period_s

    @property
    def header(self) -> Header:
        """The cell's nodes."""
        return self.cell.header

    @property
    def t_s(self) -> float:
        """Simulated time."""
        return self.cell.t_s

    def move(self, target: Pose, speed_m_s: float, watch: Watch | None = None) -> None:
        """The cell's straight-line move, watched every ``watch_period_s``."""
        self._watched(lambda: self.cell.move_gripper(target, speed_m_s), watch)

    def grip(self, closed: bool) -> None:
        """Closes or opens the fingers."""
        if closed:
            self.cell.close_gripper()
        else:
            self.cell.open_gripper()

    def wait(self, seconds: float, watch: Watch | None = None) -> None:
        """Runs the physics, watched every ``watch_period_s``."""
        self._watched(lambda: self.cell.wait(seconds), watch)

    def observe(self) -> Observation:
        """What a perfect camera sees."""
        return self.cell.observation()

    def _watched(self, motion: Callable[[], None], watch: Watch | None) -> None:
        if watch is None:
            motion()
            return
        every = max(1, round(self.watch_period_s / self.cell.model.opt.timestep))
        count = [0]

        def observer(_: Cell) -> None:
            count[0] += 1
            if count[0] % every == 0:
                watch()

        self.cell.observers.append(observer)
        try:
            motion()
        finally:
            self.cell.observers.remove(observer)
