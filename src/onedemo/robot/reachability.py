"""Reachability at plan time: can the cell's arm run the whole program of a plan?

The DRL program a plan folder gets is run by the restricted interpreter (:class:`onedemo.robot.interpreter.
Interpreter`) on a robot that only records (:class:`_Recorder`): every ``movel`` target in the world with its
speed, every closing of the gripper with the TCP pose at that moment, and, through the interpreter's call hook,
which top-level skill call (plan step) each belongs to and the poses its arguments carry. A move before a call
(the transit up, across and down) belongs to the call it leads to. Each move keeps the program's TCP rotation speed
(``vel``'s second value, else ``set_velx``'s, else the cell's cap): a move takes as long as its length at the
linear speed or its rotation at the angular one, whichever is longer, as on the controller; a short one peaks
below that at the cell's acceleration caps (``limits.*acceleration*``, the fastest a program may ask).

The arm starts at the inverse kinematics of the init scene's gripper pose from the arm's home (``robot.home_deg``),
or at home when the gripper's pose is out of its reach. The program runs without the cell's workspace box, so
that a target out of the arm's reach is named as such (the box is checked when the programs are written). Then,
in program order:

- each ``movej`` (the programs' way home) by :func:`onedemo.robot.paths.check_movej` (the target's joint limits,
  each joint's speed);
- each ``movel`` is checked by :func:`onedemo.robot.paths.check_movel` from where the previous one left the arm
  (reach, joint limits, singularities, joint speeds at the program's speed); the object it is named by is the
  step's argument (not the gripper) nearest the problem, horizontally;
- each grasp compares the grasped part's width across the jaws with ``gripper.stroke_m``. The jaws close along
  the TCP's y axis, so the width is the part box's extent along that axis at the grasp pose (for a box of size
  ``s`` whose rotation is ``R``, ``Σ_i |(Rᵀ y)_i| s_i``); the grasped part is the step's object argument nearest
  the TCP.

The first problem is the answer: :class:`Unreachable`, with the step, the skill, the object and a sentence such as
``step 3 place_cube_on_spot: spot_far is 1.12 m from the base, beyond the M0609's reach of 0.9 m``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from onedemo.codegen.cell import CellConfig, Workspace
from onedemo.geometry import FloatArray, Pose
from onedemo.robot.interpreter import Interpreter
from onedemo.robot.kinematics import Kinematics
from onedemo.robot.paths import PathProblem, check_movej, check_movel, home
from onedemo.robot.program_bounds import Bounds
from onedemo.robot.program_form import Program
from onedemo.robot.program_values import Posx, Value
from onedemo.scene.model import GRIPPER, Node

_FAR_M = 1e3


@dataclass(frozen=True)
class PlanStep:
    """A plan step as the check names it: the skill and its objects' original names, in parameter order."""

    skill: str
    args: tuple[str, ...]


@dataclass(frozen=True)
class Unreachable:
    """The first thing in a plan's program the arm cannot do.

    Attributes:
        step: The plan step (1-based).
        skill: Its skill.
        obj: The object the problem is at.
        sentence: What, in words.
        problem: The path's problem (``None`` for a part wider than the gripper's stroke).
    """

    step: int
    skill: str
    obj: str
    sentence: str
    problem: PathProblem | None = field(default=None, compare=False)


@dataclass(frozen=True)
class _Move:
    step: int
    target: Pose
    speed_m_s: float
    angular_deg_s: float


@dataclass(frozen=True)
class _Joint:
    step: int
    q_deg: tuple[float, ...]
    speed_deg_s: float


@dataclass(frozen=True)
class _Grasp:
    step: int
    tcp: Pose


class _Recorder:
    """A robot that records the moves and grasps, and a call hook that knows the plan step they belong to."""

    def __init__(self, cell: CellConfig, default_speed_m_s: float) -> None:
        self.cell = cell
        self.default_speed_m_s = default_speed_m_s
        self.angular_deg_s = cell.limits.angular_speed_deg_s
        """The TCP rotation speed of the move being recorded (the interpreter sets it)."""
        self.events: list[_Move | _Joint | _Grasp] = []
        self.calls: list[tuple[Pose | None, ...]] = []
        self._depth = 0
        self._at: Pose | None = None

    @property
    def _step(self) -> int:
        return len(self.calls) if self._depth else len(self.calls) + 1

    def move_linear(self, target: Pose, speed_m_s: float | None, duration_s: float | None) -> None:
        """Records the move; a timed one at the speed its time gives."""
        speed = speed_m_s or self.default_speed_m_s
        if duration_s and self._at is not None:
            speed = max(self._at.distance_to(target) / duration_s, 1e-6)
        self.events.append(_Move(self._step, target, speed, self.angular_deg_s))
        self._at = target

    def move_joint(self, target_deg: tuple[float, ...], speed_deg_s: float, acc_deg_s2: float) -> None:
        """Records the joint move (the way home); the next timed ``movel`` then goes at its speed."""
        self.events.append(_Joint(self._step, target_deg, speed_deg_s))
        self._at = None

    def select(self, tool: str | None, tcp: str | None) -> None:
        """Nothing to record: the tool and the TCP are the cell's."""

    def read_input(self, channel: int) -> int:
        """The grasp-confirming input reads as a grasp that took (the check is the program's, at run time)."""
        return self.cell.jaws.reads(channel, holding=True)

    def set_output(self, channel: int, value: int) -> None:
        """Records a grasp when the close output goes on."""
        io = self.cell.gripper
        if channel == io.close_channel and value == io.level(channel, True) and self._at is not None:
            self.events.append(_Grasp(self._step, self._at))

    def wait(self, seconds: float) -> None:
        """Nothing to record."""

    def before(self, name: str, args: tuple[Value, ...], line: int) -> tuple[Value, ...]:
        """Counts a top-level call as the next plan step and keeps its arguments' poses."""
        if self._depth == 0:
            self.calls.append(tuple(a.pose() if isinstance(a, Posx) else None for a in args))
        self._depth += 1
        return args

    def after(self, name: str, line: int) -> None:
        """Leaves the call."""
        self._depth -= 1


class _Interpreter(Interpreter):
    """The interpreter, telling the recorder each move's rotation speed too.

    The robot protocol carries only the linear speed; a controller's ``movel`` takes ``max(length / vel[0],
    angle / vel[1])``.
    """

    def __init__(self, program: Program, recorder: _Recorder, bounds: Bounds, start: Pose | None) -> None:
        super().__init__(program, recorder, recorder, bounds, start)
        self.recorder = recorder

    def _speed(self, kwargs: Mapping[str, Value], line: int) -> float | None:
        linear = super()._speed(kwargs, line)
        vel = kwargs.get("vel")
        angular = self._pair(vel, "vel (mm/s)", line)[1] if vel is not None else None
        if vel is None and self._velx is not None:
            angular = self._velx[1]
        self.recorder.angular_deg_s = angular or self.bounds.cell.limits.angular_speed_deg_s
        return linear


def check_plan_reach(
    program: Program, steps: Sequence[PlanStep], nodes: Mapping[str, Node], gripper: Pose | None, cell: CellConfig
) -> Unreachable | None:
    """The first move or grasp of ``program`` the cell's arm cannot do, or ``None`` (see the module docstring).

    Args:
        program: The plan's DRL program, parsed.
        steps: The plan's steps, in order (the program's top-level calls).
        nodes: The init scene's nodes by name (the objects' sizes and classes).
        gripper: The gripper's (TCP's) pose in the init scene, if known.
        cell: The robot cell.

    Raises:
        ProgramError: The program exceeds a bound of the cell (a bug of the generator).
    """
    anywhere = Workspace((-_FAR_M, -_FAR_M, -_FAR_M), (_FAR_M, _FAR_M, _FAR_M))  # the arm answers, not the box
    bounds = Bounds(replace(cell, workspace=anywhere), cell.limits.default_speed_m_s)
    recorder = _Recorder(cell, bounds.default_speed_m_s)
    _Interpreter(program, recorder, bounds, gripper).run()
    kinematics = Kinematics.from_arm(cell.arm, cell.tcp2flange)
    q = _start(kinematics, cell, gripper)
    for event in recorder.events:
        if isinstance(event, _Joint):
            moved = check_movej(kinematics, q, np.radians(event.q_deg), event.speed_deg_s, cell.arm.joint_speed_deg_s)
            if moved.problem is not None:
                posj = ", ".join(f"{v:g}" for v in event.q_deg)
                sentence = f"the move to posj({posj}) (movej): {moved.problem.describe()}"
                return Unreachable(event.step, "movej", "", sentence, moved.problem)
            q = moved.q_end_rad
            continue
        if not 0 < event.step <= min(len(steps), len(recorder.calls)):
            continue  # a move after the last call (the way home) belongs to no step
        step = steps[event.step - 1]
        poses = recorder.calls[event.step - 1]
        if isinstance(event, _Grasp):
            problem = _too_wide(event, step, poses, nodes, cell)
            if problem is not None:
                return problem
            continue
        result = check_movel(
            kinematics,
            q,
            event.target.matrix(),
            event.speed_m_s,
            cell.arm.joint_speed_deg_s,
            event.angular_deg_s,
            (cell.limits.linear_acceleration_m_s2, cell.limits.angular_acceleration_deg_s2),
        )
        if result.problem is not None:
            return _named(event.step, step, poses, nodes, result.problem)
        q = result.q_end_rad
    return None


def _start(kinematics: Kinematics, cell: CellConfig, gripper: Pose | None) -> FloatArray:
    """The inverse kinematics of the init scene's gripper pose from home, or home."""
    start = home(cell.arm)
    if gripper is None:
        return start
    result = kinematics.inverse(gripper.matrix(), start)
    return result.q_rad if result.is_reached and result.beyond_limit is None else start


def _objects(step: PlanStep, poses: tuple[Pose | None, ...], nodes: Mapping[str, Node]) -> list[tuple[str, Pose]]:
    """The step's arguments that are not the gripper, with the poses the call passed."""
    out = []
    for name, pose in zip(step.args, poses, strict=False):
        node = nodes.get(name)
        if pose is not None and node is not None and node.kind != GRIPPER:
            out.append((name, pose))
    return out


def _named(
    index: int, step: PlanStep, poses: tuple[Pose | None, ...], nodes: Mapping[str, Node], problem: PathProblem
) -> Unreachable:
    objects = _objects(step, poses, nodes)
    obj = ""
    if objects:
        obj = min(objects, key=lambda o: math.dist(o[1].position[:2], problem.position[:2]))[0]
    where = f"step {index} {step.skill}: "
    if problem.kind == "reach":
        sentence = where + (f"{obj} is " if obj else "the target is ") + problem.describe()
    else:
        sentence = where + (f"at {obj}, " if obj else "") + problem.describe()
    return Unreachable(index, step.skill, obj, sentence, problem)


def _too_wide(
    grasp: _Grasp, step: PlanStep, poses: tuple[Pose | None, ...], nodes: Mapping[str, Node], cell: CellConfig
) -> Unreachable | None:
    objects = _objects(step, poses, nodes)
    if not objects:
        return None
    name, pose = min(objects, key=lambda o: math.dist(o[1].position, grasp.tcp.position))
    across = pose.rotation().T @ grasp.tcp.rotation()[:, 1]
    width = float(np.abs(across) @ np.asarray(nodes[name].size_m))
    stroke = cell.jaws.stroke_m
    if width <= stroke + 1e-9:
        return None
    too_wide = f"{name} is {width:.3f} m wide, wider than the gripper's stroke of {stroke:.3f} m"
    sentence = f"step {grasp.step} {step.skill}: {too_wide}"
    return Unreachable(grasp.step, step.skill, name, sentence)
