"""The MuJoCo cell behind :class:`onedemo.robot.protocol.CellDriver`.

A move is the arm's ``movel`` (:meth:`onedemo.sim.cell.Cell.move_gripper`: the TCP on a straight line at the
program's speed, the inverse kinematics every control step), a watch is an observer of the physics steps called
every ``watch_period_s`` of simulated time, and raising from it leaves the arm where the last physics step put
it (the motion stops mid-way). The cell's contacts are watched during every move and wait; a protective stop
(:class:`onedemo.robot.protocol.ProtectiveStop`) propagates to the executor.
"""

from __future__ import annotations

from collections.abc import Callable

from onedemo.geometry import Pose
from onedemo.robot.protocol import WATCH_PERIOD_S, Watch
from onedemo.scene.model import Header, Observation
from onedemo.sim.cell import Cell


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
        self.cell.watching = True
        self._watched(lambda: self.cell.move_gripper(target, speed_m_s), watch)

    def move_joints(
        self, target_deg: tuple[float, ...], speed_deg_s: float, acc_deg_s2: float, watch: Watch | None = None
    ) -> None:
        """The cell's ``movej``, no joint faster than ``speed_deg_s`` (nor its own limit) or ``acc_deg_s2``, watched."""
        self.cell.watching = True
        self._watched(lambda: self.cell.move_joints(target_deg, speed_deg_s, acc_deg_s2), watch)

    def grip(self, closed: bool) -> None:
        """Closes or opens the fingers."""
        if closed:
            self.cell.close_gripper()
        else:
            self.cell.open_gripper()

    def grasp_holds(self) -> bool:
        """Whether the closed fingers hold a part: the cell grasped one and has not let it go."""
        return self.cell.closed and self.cell.held is not None

    def wait(self, seconds: float, watch: Watch | None = None) -> None:
        """Runs the physics, watched every ``watch_period_s``."""
        self.cell.watching = self.cell.stop is None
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
