"""What a running DRL program computes with and what it drives: its values, the robot and the call hook.

An expression evaluates to a :data:`Value`: a number, a string, a bool, ``None``, a ``vel``/``acc`` pair, a
:class:`Posx` (millimetres and ZYZ degrees, turned into a :class:`onedemo.geometry.Pose` by
:func:`onedemo.geometry.pose_from_posx` only when a built-in needs one) or a DRL :class:`Constant` such as
``DR_WORLD``, or a :class:`Posj` (joint degrees). The built-ins drive a :class:`Robot` (straight-line and joint
moves, the tool and TCP by name, digital outputs and inputs, waits); a program that stops itself (``exit()``)
raises :class:`ProgramHaltError` with what its last ``tp_popup`` told the operator; and a
:class:`CallHook` sees every call of a user function before and after its body — where the executor checks a
skill's conditions. Both are protocols, so a simulated cell, a recorder in a test or a dry run that does nothing
can stand behind them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from onedemo.geometry import Pose, pose_from_posx


@dataclass(frozen=True)
class Posx:
    """A DRL ``posx``: millimetres and ZYZ degrees.

    Attributes:
        values: ``x, y, z`` (mm) and ``a, b, c`` (ZYZ degrees).
    """

    values: tuple[float, float, float, float, float, float]

    def pose(self) -> Pose:
        """The pose in metres and a quaternion."""
        return pose_from_posx(self.values)


@dataclass(frozen=True)
class Posj:
    """A DRL ``posj``: six joint angles in degrees.

    Attributes:
        values: Joints 1 to 6, degrees.
    """

    values: tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class Constant:
    """A DRL constant such as ``DR_WORLD``.

    Attributes:
        name: The constant's name.
    """

    name: str


Value = float | int | str | bool | None | tuple[float, ...] | Posx | Posj | Constant
"""What an expression evaluates to."""


class Robot(Protocol):
    """What the built-ins drive."""

    def move_linear(self, target: Pose, speed_m_s: float | None, duration_s: float | None) -> None:
        """Moves the TCP along a straight line.

        Args:
            target: Where to (gripper2world).
            speed_m_s: The speed, or ``None`` for the robot's default.
            duration_s: The duration, or ``None`` to follow from the speed.
        """

    def move_joint(self, target_deg: tuple[float, ...], speed_deg_s: float, acc_deg_s2: float) -> None:
        """Moves the joints to a position (``movej``).

        Args:
            target_deg: Joints 1 to 6, degrees.
            speed_deg_s: The leading joint's top speed.
            acc_deg_s2: The leading joint's top acceleration.
        """

    def select(self, tool: str | None, tcp: str | None) -> None:
        """Selects the tool (``set_tool``) or the TCP (``set_tcp``) by its name on the controller.

        Args:
            tool: The tool's name, or ``None`` to leave it.
            tcp: The TCP's name, or ``None`` to leave it.
        """

    def read_input(self, channel: int) -> int:
        """Reads a digital input (``get_digital_input``).

        Args:
            channel: The input.

        Returns:
            Its level, 0 or 1.
        """

    def set_output(self, channel: int, value: int) -> None:
        """Sets a digital output.

        Args:
            channel: The output channel.
            value: 0 or 1.
        """

    def wait(self, seconds: float) -> None:
        """Waits.

        Args:
            seconds: How long.
        """


class ProgramHaltError(Exception):
    """The program stopped itself (``exit()``), after telling the operator why (``tp_popup``).

    Args:
        line: The ``exit()``'s line.
        message: What the last ``tp_popup`` said, or a sentence that none did.
    """

    def __init__(self, line: int, message: str) -> None:
        super().__init__(message)
        self.line, self.message = line, message


class CallHook(Protocol):
    """Sees every call of a function defined in the program."""

    def before(self, name: str, args: tuple[Value, ...], line: int) -> tuple[Value, ...]:
        """Called before the body runs; it may raise to stop the run.

        Args:
            name: The function called.
            args: The evaluated arguments.
            line: The call's line.

        Returns:
            The arguments to run the body with.
        """

    def after(self, name: str, line: int) -> None:
        """Called after the body ran; it may raise to stop the run.

        Args:
            name: The function called.
            line: The call's line.
        """
