"""The evaluator of the restricted Doosan DRL subset: it walks the typed program form, never ``ast`` nodes.

:class:`Interpreter` runs a :class:`onedemo.robot.program_form.Program` (from
:func:`onedemo.robot.lowering.parse_program`): module statements in order, user functions in a fresh scope of their
parameters that reads the module's names too, built-ins mapped onto a :class:`onedemo.robot.program_values.Robot`
(straight-line moves with an optional blending ``radius`` the robot may round a waypoint by, joint moves
``movej(posj(…), vel, acc)`` to joint positions within the arm's limits, ``set_tool``/``set_tcp`` by name,
digital outputs and inputs, waits), with ``posx`` in millimetres and ZYZ degrees
(:func:`onedemo.geometry.pose_from_posx`). The one branch, ``if get_digital_input(n) != level:``, runs its
calls when the input reads otherwise: the check after a grasp, whose ``tp_popup(message, DR_PM_ALARM)`` keeps
the message and whose ``exit()`` stops the run with a :class:`onedemo.robot.program_values.ProgramHaltError`
carrying it. User coordinate systems are ids on the controller, as in DRL:
``set_user_cart_coord`` allocates the next id from 101 to 200 and refuses a 101st, and
``overwrite_user_cart_coord(id, pos, ref)`` moves an allocated one (Doosan DRL API; doosan-robot2
``dsr_msgs2/srv/force/SetUserCartCoord1.srv`` and ``OverwriteUserCartCoord.srv``); ``ref=id`` moves are
composed as ``user2world · target_in_user``. ``set_velx(vel1, vel2)`` and ``set_accx(acc1, acc2)`` set the
linear (mm/s, mm/s²) and angular (°/s, °/s²) defaults of later moves. A
:class:`onedemo.robot.program_values.CallHook` sees every call of a user function before and after its body, which
is where the executor checks a skill's conditions. Every call, move and wait is checked against the bounds of
:mod:`onedemo.robot.program_bounds` before the robot is asked to do it, and simulated time is summed as the run
goes (a move's duration is its ``time``, else its length over its speed); a bound exceeded, an undefined name or
a built-in given the wrong kinds of arguments is a :class:`onedemo.errors.ProgramError` naming the line.
:func:`onedemo.robot.program_check.dry_run` runs it without a robot, before anything moves.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from onedemo.codegen.cell import default_cell
from onedemo.errors import ProgramError
from onedemo.geometry import Pose
from onedemo.robot.program_bounds import (
    FIRST_USER_FRAME,
    LAST_USER_FRAME,
    MAX_CALL_DEPTH,
    MAX_CALLS,
    MAX_MOVE_S,
    MAX_PROGRAM_S,
    MAX_WAIT_S,
    MIN_SPEED_MM_S,
    Bounds,
)
from onedemo.robot.program_form import (
    BUILTINS,
    CONSTANTS,
    Assign,
    Call,
    Const,
    Docstring,
    Expr,
    ExprStmt,
    InputCheck,
    Name,
    Pass,
    Program,
    Stmt,
)
from onedemo.robot.program_values import CallHook, Constant, Posj, Posx, ProgramHaltError, Robot, Value

MAX_RADIUS_MM = 100.0
"""The largest blending radius of a ``movel``."""

DEFAULT_JOINT_ACC_PER_S = 2.0
"""A ``movej`` without ``acc`` accelerates at twice its ``vel`` per second (its top speed in half a second, as the
generated home moves do)."""

UNKNOWN_JOINT_TRAVEL_DEG = 180.0
"""The travel a ``movej`` is timed with when the joints' position before it is not known."""


class Interpreter:
    """Runs a checked :class:`Program` on a robot.

    Module-level names are global: a function reads them when its own scope lacks a name (as in Python), and
    assigns only in its own scope. ``set_user_cart_coord`` allocates the next user coordinate id (101 to 200)
    and ``overwrite_user_cart_coord(id, pos, ref)`` moves an allocated one; ``movel(…, ref=id)`` composes the
    target with that frame. ``set_velx``/``set_accx`` set the defaults of later moves. Every run is bounded:
    numbers are finite, speeds between :data:`MIN_SPEED_MM_S` and the cell's caps, accelerations positive and
    within the caps, targets inside the cell's workspace, one wait at most :data:`MAX_WAIT_S`, one move at most
    :data:`MAX_MOVE_S`, the whole program at most :data:`MAX_PROGRAM_S` of simulated time. Anything else is a
    :class:`onedemo.errors.ProgramError` naming the line, raised before the robot is asked to do it.

    Args:
        program: The checked program.
        robot: What ``movel``, ``set_digital_output`` and ``wait`` drive.
        hook: Sees every user function call (optional).
        bounds: The cell and default speed; the built-in cell when omitted.
        start: The TCP pose when the program starts (to bound the first move), if known.
    """

    def __init__(
        self,
        program: Program,
        robot: Robot,
        hook: CallHook | None = None,
        bounds: Bounds | None = None,
        start: Pose | None = None,
    ) -> None:
        self.program = program
        self.robot = robot
        self.hook = hook
        self.bounds = bounds or Bounds(default_cell())
        self.elapsed_s = 0.0
        self.line = 0
        """The line of the built-in running now (a protective stop names it)."""
        self._calls = 0
        self._globals: dict[str, Value] = {}
        self._frames: dict[int, Pose] = {}
        self._at = start
        self._velx: tuple[float, float | None] | None = None
        self._joints: tuple[float, ...] | None = None
        self._popup: str | None = None

    def run(self) -> None:
        """Runs the module body.

        Raises:
            ProgramError: A runtime type error (wrong argument kinds), an undefined name, or a bound exceeded.
        """
        for stmt in self.program.body:
            self._statement(stmt, self._globals, 0)

    def _fail(self, line: int, message: str) -> ProgramError:
        return ProgramError(self.program.source, line, message)

    def _statement(self, stmt: Stmt, scope: dict[str, Value], depth: int) -> None:
        match stmt:
            case Assign(target=target, value=value):
                scope[target] = self._value(value, scope, depth)
            case ExprStmt(call=call):
                self._call(call, scope, depth)
            case InputCheck(channel=channel, level=level, body=body, line=line):
                if self._input(channel, line) != level:
                    for inner in body:
                        self._call(inner.call, scope, depth)
            case Pass() | Docstring():
                pass

    def _value(self, expr: Expr, scope: Mapping[str, Value], depth: int) -> Value:
        match expr:
            case Const(value=value):
                return value
            case Name(id=name, line=line):
                if name in scope:
                    return scope[name]
                if name in self._globals:
                    return self._globals[name]
                if name in CONSTANTS:
                    return Constant(name)
                raise self._fail(line, f"expected a defined name, found {name!r} undefined")
            case Call():
                return self._call(expr, scope, depth)

    def _call(self, call: Call, scope: Mapping[str, Value], depth: int) -> Value:
        args = tuple(self._value(a, scope, depth) for a in call.args)
        kwargs = {k.name: self._value(k.value, scope, depth) for k in call.keywords}
        self._calls += 1
        if self._calls > MAX_CALLS:
            raise self._fail(call.line, f"expected at most {MAX_CALLS} calls, found more")
        if call.func in BUILTINS:
            self.line = call.line
            return self._builtin(call.func, args, kwargs, call.line)
        return self._user(call.func, args, call.line, depth)

    def _user(self, name: str, args: tuple[Value, ...], line: int, depth: int) -> Value:
        function = self.program.functions[name]
        params = function.params
        if len(args) != len(params):
            raise self._fail(line, f"expected {len(params)} arguments for {name}, found {len(args)}")
        if depth >= MAX_CALL_DEPTH:
            raise self._fail(line, f"expected calls nested at most {MAX_CALL_DEPTH} deep")
        if self.hook is not None:
            args = self.hook.before(name, args, line)
        local: dict[str, Value] = dict(zip(params, args, strict=True))
        for stmt in function.body:
            self._statement(stmt, local, depth + 1)
        if self.hook is not None:
            self.hook.after(name, line)
        return None

    def _builtin(self, name: str, args: tuple[Value, ...], kwargs: Mapping[str, Value], line: int) -> Value:
        if name == "posx":
            numbers = tuple(n for n in (_real(a) for a in args) if n is not None)
            if len(args) != 6 or len(numbers) != 6:
                raise self._fail(line, f"expected posx of 6 numbers, found {len(args)} arguments")
            x, y, z, a, b, c = numbers
            return Posx((x, y, z, a, b, c))
        if name == "posj":
            joints = tuple(n for n in (_real(a) for a in args) if n is not None)
            if len(args) != 6 or len(joints) != 6:
                raise self._fail(line, f"expected posj of 6 numbers, found {len(args)} arguments")
            j1, j2, j3, j4, j5, j6 = joints
            return Posj((j1, j2, j3, j4, j5, j6))
        if name in ("set_user_cart_coord", "overwrite_user_cart_coord"):
            return self._user_frame(name, args, kwargs, line)
        if name == "get_digital_input":
            if len(args) != 1 or not isinstance(args[0], int) or isinstance(args[0], bool):
                raise self._fail(line, "expected get_digital_input(channel)")
            return self._input(args[0], line)
        if name == "movel":
            self._movel(args, kwargs, line)
        elif name == "movej":
            self._movej(args, kwargs, line)
        elif name in ("set_tool", "set_tcp"):
            if len(args) != 1 or not isinstance(args[0], str) or not args[0]:
                raise self._fail(line, f"expected {name}(name) with the name it has on the controller")
            self.robot.select(args[0] if name == "set_tool" else None, args[0] if name == "set_tcp" else None)
        elif name == "tp_popup":
            if not 1 <= len(args) <= 2 or not isinstance(args[0], str):
                raise self._fail(line, "expected tp_popup(message, DR_PM_ALARM)")
            self._popup = args[0]
        elif name == "exit":
            if args:
                raise self._fail(line, "expected exit() without arguments")
            raise ProgramHaltError(line, self._popup or "the program stopped without a message")
        elif name == "set_digital_output":
            if len(args) != 2 or not isinstance(args[0], int) or isinstance(args[0], bool) or not _bit(args[1]):
                raise self._fail(line, "expected set_digital_output(channel, 0 or 1)")
            if not 1 <= args[0] <= 16:
                raise self._fail(line, f"expected an output index from 1 to 16, found {args[0]}")
            self.robot.set_output(args[0], _bit_value(args[1]))
        elif name in ("set_velx", "set_accx"):
            self._defaults(name, args, line)
        elif name == "wait":
            self._wait(args, line)
        return None

    def _input(self, channel: int, line: int) -> int:
        if not 1 <= channel <= 16:
            raise self._fail(line, f"expected an input index from 1 to 16, found {channel}")
        return self.robot.read_input(channel)

    def _movej(self, args: tuple[Value, ...], kwargs: Mapping[str, Value], line: int) -> None:
        """``movej(posj(…), vel=°/s, acc=°/s²)``: joints within the arm's limits, speed within its slowest joint's."""
        if len(args) != 1 or not isinstance(args[0], Posj):
            raise self._fail(line, "expected movej(posj(...), vel=..., acc=...)")
        arm = self.bounds.cell.arm
        target = args[0].values
        for i, (angle, limit) in enumerate(zip(target, arm.joint_limits_deg, strict=True)):
            if abs(angle) > limit:
                raise self._fail(line, f"expected joint {i + 1} within ±{limit:g}°, found {angle:g}°")
        cap = min(arm.joint_speed_deg_s)
        speed = _real(kwargs.get("vel", cap))
        acc = _real(kwargs.get("acc", DEFAULT_JOINT_ACC_PER_S * speed)) if speed is not None else None
        if speed is None or not 0 < speed <= cap + 1e-9 or acc is None or not 0 < acc < math.inf:
            raise self._fail(
                line,
                f"expected movej vel above 0 and at most {cap:g} deg/s, acc finite and above 0, found {_brief(kwargs)}",
            )
        travel = (
            UNKNOWN_JOINT_TRAVEL_DEG
            if self._joints is None
            else max(abs(a - b) for a, b in zip(target, self._joints, strict=True))
        )
        self._spend(travel / speed, line)
        self._joints, self._at = target, None  # where the TCP ends is the arm's kinematics, not the program's
        self.robot.move_joint(target, speed, acc)

    def _wait(self, args: tuple[Value, ...], line: int) -> None:
        seconds = _real(args[0]) if len(args) == 1 else None
        if seconds is None or not 0 <= seconds <= MAX_WAIT_S:
            raise self._fail(line, f"expected wait(seconds) with 0 <= seconds <= {MAX_WAIT_S:g}, found {_brief(args)}")
        self._spend(seconds, line)
        self.robot.wait(seconds)

    def _spend(self, seconds: float, line: int) -> None:
        if self.elapsed_s + seconds > MAX_PROGRAM_S:
            raise self._fail(
                line, f"expected a program of at most {MAX_PROGRAM_S:g} s of simulated time, found more at this line"
            )
        self.elapsed_s += seconds

    def _user_frame(self, name: str, args: tuple[Value, ...], kwargs: Mapping[str, Value], line: int) -> int:
        ref = kwargs.get("ref", Constant("DR_BASE"))
        if name == "set_user_cart_coord":
            if len(args) != 1 or not isinstance(args[0], Posx) or not _is_world(ref):
                raise self._fail(line, "expected set_user_cart_coord(posx, ref=DR_WORLD)")
            frame_id = FIRST_USER_FRAME + len(self._frames)
            if frame_id > LAST_USER_FRAME:
                raise self._fail(
                    line,
                    f"expected at most {LAST_USER_FRAME - FIRST_USER_FRAME + 1} user coordinate systems (ids "
                    f"{FIRST_USER_FRAME} to {LAST_USER_FRAME}), found more: allocate once, then overwrite",
                )
            self._frames[frame_id] = args[0].pose()
            return frame_id
        if len(args) != 2 or not isinstance(args[1], Posx) or not _is_world(ref):
            raise self._fail(line, "expected overwrite_user_cart_coord(id, posx, ref=DR_WORLD)")
        frame_id = self._frame_id(args[0], line)
        self._frames[frame_id] = args[1].pose()
        return frame_id

    def _frame_id(self, value: Value, line: int) -> int:
        if not isinstance(value, int) or isinstance(value, bool) or value not in self._frames:
            raise self._fail(line, f"expected the id of a user coordinate system set before, found {_brief(value)}")
        return value

    def _defaults(self, name: str, args: tuple[Value, ...], line: int) -> None:
        numbers = [_real(a) for a in args]
        if not 1 <= len(args) <= 2 or any(n is None or n <= 0 for n in numbers):
            raise self._fail(line, f"expected {name}(linear, angular) with positive numbers, found {_brief(args)}")
        linear = numbers[0] or 0.0
        angular = numbers[1] if len(numbers) == 2 else None
        if name == "set_velx":
            self._check_speed(linear, angular, line)
            self._velx = (linear, angular)
        else:
            self._check_acc(linear, angular, line)

    def _check_speed(self, linear_mm_s: float, angular_deg_s: float | None, line: int) -> None:
        caps = self.bounds.cell.limits
        cap = caps.linear_speed_m_s * 1000
        if not MIN_SPEED_MM_S <= linear_mm_s <= cap + 1e-9:
            raise self._fail(line, f"expected a speed from {MIN_SPEED_MM_S:g} to {cap:g} mm/s, found {linear_mm_s:g}")
        if angular_deg_s is not None and not 0 < angular_deg_s <= caps.angular_speed_deg_s + 1e-9:
            raise self._fail(
                line, f"expected an angular speed up to {caps.angular_speed_deg_s:g} deg/s, found {angular_deg_s:g}"
            )

    def _check_acc(self, linear_mm_s2: float, angular_deg_s2: float | None, line: int) -> None:
        caps = self.bounds.cell.limits
        cap = caps.linear_acceleration_m_s2 * 1000
        if not 0 < linear_mm_s2 <= cap + 1e-9:
            raise self._fail(line, f"expected an acceleration above 0 and up to {cap:g} mm/s2, found {linear_mm_s2:g}")
        if angular_deg_s2 is not None and not 0 < angular_deg_s2 <= caps.angular_acceleration_deg_s2 + 1e-9:
            raise self._fail(
                line,
                f"expected an angular acceleration up to {caps.angular_acceleration_deg_s2:g} deg/s2, "
                f"found {angular_deg_s2:g}",
            )

    def _pair(self, value: Value, what: str, line: int) -> tuple[float, float | None]:
        if isinstance(value, tuple):
            return value[0], value[1]
        number = _real(value)
        if number is None:
            raise self._fail(line, f"expected {what} to be a number or a list of two numbers, found {_brief(value)}")
        return number, None

    def _movel(self, args: tuple[Value, ...], kwargs: Mapping[str, Value], line: int) -> None:
        if len(args) != 1 or not isinstance(args[0], Posx):
            raise self._fail(line, "expected movel(posx(...), ref=...)")
        ref = kwargs.get("ref", Constant("DR_BASE"))
        target = args[0].pose()
        if not _is_world(ref):
            if not isinstance(ref, int) or isinstance(ref, bool):
                raise self._fail(line, f"expected ref to be a user frame or DR_WORLD, found {_brief(ref)}")
            target = self._frames[self._frame_id(ref, line)] @ target
        workspace = self.bounds.cell.workspace
        if not workspace.contains(target.position):
            where = ", ".join(f"{v:.3f}" for v in target.position)
            raise self._fail(line, f"expected a target inside the workspace ({workspace.describe()}), found ({where})")
        speed = self._speed(kwargs, line)
        radius = _real(kwargs.get("radius", 0.0))
        if radius is None or not 0 <= radius <= MAX_RADIUS_MM:
            raise self._fail(line, f"expected radius (mm) from 0 to {MAX_RADIUS_MM:g}, found {_brief(radius)}")
        duration = kwargs.get("time")
        duration_s = None if duration is None else _real(duration)
        if duration is not None and (duration_s is None or not 0 < duration_s <= MAX_MOVE_S):
            raise self._fail(line, f"expected time (s) above 0 and at most {MAX_MOVE_S:g}, found {_brief(duration)}")
        length = 0.0 if self._at is None else self._at.distance_to(target)
        estimate = duration_s or length / (speed or self.bounds.default_speed_m_s)
        if estimate > MAX_MOVE_S:
            raise self._fail(line, f"expected a move of at most {MAX_MOVE_S:g} s, found {estimate:.3g} s")
        self._spend(estimate, line)
        self._at, self._joints = target, None
        self.robot.move_linear(target, speed, duration_s)

    def _speed(self, kwargs: Mapping[str, Value], line: int) -> float | None:
        """The move's speed in m/s (from ``vel``, else ``set_velx``, else ``None``), checked against the caps."""
        vel, acc = kwargs.get("vel"), kwargs.get("acc")
        if acc is not None:
            self._check_acc(*self._pair(acc, "acc (mm/s2)", line), line)
        if vel is None:
            return self._velx[0] / 1000.0 if self._velx is not None else None
        linear, angular = self._pair(vel, "vel (mm/s)", line)
        self._check_speed(linear, angular, line)
        return linear / 1000.0


def _brief(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _real(value: Value) -> float | None:
    """``value`` as a float when it is a number (not a bool), else ``None``."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    return None


def _bit(value: Value) -> bool:
    return (value in (0, 1) and not isinstance(value, bool)) or (
        isinstance(value, Constant) and value.name in ("ON", "OFF")
    )


def _bit_value(value: Value) -> int:
    if isinstance(value, Constant):
        return 1 if value.name == "ON" else 0
    return 1 if value == 1 else 0


def _is_world(ref: Value) -> bool:
    return isinstance(ref, Constant) and ref.name in ("DR_WORLD", "DR_BASE")
