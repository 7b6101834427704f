"""The arm's motion as the controller makes it: straight moves, joint moves and their protective stops.

The kinematics are the project's one model of the M0609 (:class:`onedemo.robot.kinematics.Kinematics`, the same
that checks a plan before it runs, :mod:`onedemo.robot.paths`), so the simulation and the plan-time check agree
on what the arm can do.

**A straight move** (:meth:`ArmMotion.linear`) is planned as the controller plans a ``movel``: the TCP on the
straight line (positions on the line, the rotation about one axis at a constant rate) with a minimum-jerk time
law at the program's mean speed. The line is sampled every :data:`onedemo.robot.paths.STEP_M` of its length and
:data:`onedemo.robot.paths.STEP_RAD` of its rotation, each sample solved by the inverse kinematics from the
previous samples' solutions carried on at the joints' pace (seeded by the quadratic through the last three, which
usually leaves Newton one step to take; Newton converges to the same solution on the same branch), the target
itself first (so that a target out of reach stops the move before it starts and is named as such). At every
control step the joints are read off the Catmull-Rom spline through the samples (:func:`_catmull_rom`), which
reproduces a quadratic joint path exactly: with samples 1 cm apart the TCP leaves the line by a few hundredths of
a micrometre mid-move and by at most about 3 µm in the last centimetre near a singularity, where straight joint
interpolation between samples 5 mm apart left it by 3–6 µm everywhere and up to 14 µm (40 random moves over the
paper table, measured on the exact chain). Each sample is checked as
the plan-time check does: not reached (``reach``), a joint beyond its limit (``joint_limit``), the Jacobian's
smallest singular value below :data:`onedemo.robot.paths.SINGULAR_VALUE_MIN` or a jump of the solution
(``singularity``), and, at the move's actual timing, a joint faster than its limit (``joint_speed``). The first
problem ends the plan there with a :class:`onedemo.robot.protocol.Stop`: the arm runs the path up to that
sample and halts, as a real controller's protective stop.

**A joint move** (:meth:`ArmMotion.joint`) is timed as the controller times a ``movej(posj, vel, acc)``: every
joint on the straight line in joint space from start to target (all of them start and arrive together), the
leading joint accelerating at most at ``acc`` to at most ``vel`` (and no joint beyond its own speed limit), with
the acceleration itself ramped in :data:`JERK_RAMP_S` (a jerk limit), so that the servos are never handed a step.
The time law is ``ruckig``'s (time-optimal jerk-limited trajectories, phase-synchronised so that the joints keep
to the straight line). It replaces a minimum-jerk law whose peak was the program's ``vel``: that law's mean speed is
``vel / 1.875``, so a 90° home move at 30°/s took 5.6 s where the controller takes 3.6 s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from ruckig import InputParameter, Result, Ruckig, Synchronization, Trajectory
from scipy.spatial.transform import Rotation

from onedemo.codegen.cell import CellConfig as RobotCell
from onedemo.geometry import FloatArray, Pose
from onedemo.robot.kinematics import REACH_M, IKResult, Kinematics
from onedemo.robot.paths import JUMP_RAD, SINGULAR_VALUE_MIN, STEP_M, STEP_RAD, PathProblem
from onedemo.robot.protocol import Stop

CLEAR_SIN = math.sin(math.radians(20.0))
CLEAR_RADIAL_M = 0.15
"""Joints 3 and 5 at least 20° from 0 and the wrist centre 15 cm from the first axis: no singularity is near, so
the Jacobian's singular values need not be computed (they are near their bound only within a few degrees)."""

JERK_RAMP_S = 0.1
"""How long a joint move's acceleration takes to build up to ``acc`` (its jerk limit is ``acc / JERK_RAMP_S``)."""


@dataclass(frozen=True)
class JointPath:
    """A planned motion: joint targets and velocities at every control point, and how it ends.

    Attributes:
        q: ``(n, 6)`` joint positions (rad), one row every ``dt_s``.
        qdot: ``(n, 6)`` joint velocities (rad/s) at the same points.
        dt_s: Time between two rows.
        stop: Why the path ends early (``None``: it reaches its target).
    """

    q: FloatArray
    qdot: FloatArray
    dt_s: float
    stop: Stop | None = None


def minimum_jerk(tau: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The minimum-jerk time law ``s(τ)`` and its derivative ``ds/dτ`` for ``τ`` in [0, 1]."""
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    ds = 30 * tau**2 - 60 * tau**3 + 30 * tau**4
    return s, ds


def stop_of(problem: PathProblem) -> Stop:
    """The protective stop of a path problem: its kind, the joint or the TCP, and the sentence."""
    bodies = (f"joint{problem.joint}",) if problem.joint is not None else ("tcp",)
    where = ", ".join(f"{v:.3f}" for v in problem.position)
    if problem.kind == "reach":
        return Stop("reach", bodies, 0.0, f"the TCP pose at ({where}) m is {problem.describe()}")
    return Stop(problem.kind, bodies, 0.0, f"at ({where}) m {problem.describe()}")


class ArmMotion:
    """Straight and joint moves of the cell's arm, with the controller's checks.

    Args:
        robot: The robot cell: base, TCP offset, joint limits, joint speeds, home.
    """

    def __init__(self, robot: RobotCell) -> None:
        self.kinematics = Kinematics.from_arm(robot.arm, robot.tcp2flange)
        self.speeds = np.radians(np.asarray(robot.arm.joint_speed_deg_s, dtype=float))
        self.home = np.radians(np.asarray(robot.arm.home_deg, dtype=float))

    def tcp(self, q: FloatArray) -> Pose:
        """The TCP pose at joint position ``q``."""
        return Pose.from_matrix(self.kinematics.tcp(q))

    def reach(self, target: Pose, seed: FloatArray) -> tuple[FloatArray, Stop | None]:
        """The joint position nearest ``seed`` for a TCP pose, and why the arm cannot take it, if it cannot."""
        matrix = target.matrix()
        result = self.kinematics.inverse(matrix, seed)
        q = np.asarray(result.q_rad, dtype=float)
        problem = self._problem(result, q, seed, matrix, 1.0, jumps=False)
        return q, None if problem is None else stop_of(problem)

    def linear(self, q0: FloatArray, target: Pose, duration_s: float, dt_s: float) -> JointPath:
        """The joint path of a straight TCP move (see the module docstring), ending early at a protective stop.

        Args:
            q0: The arm's commanded joint position now.
            target: The TCP pose to reach.
            duration_s: The move's duration.
            dt_s: Time between two control points.
        """
        start = self.kinematics.tcp(q0)
        goal = target.matrix()
        offset = goal[:3, 3] - start[:3, 3]
        turn = Rotation.from_matrix(start[:3, :3].T @ goal[:3, :3]).as_rotvec()
        samples = max(1, math.ceil(max(float(np.linalg.norm(offset)) / STEP_M, float(np.linalg.norm(turn)) / STEP_RAD)))
        qs = [np.asarray(q0, dtype=float)]
        stop: Stop | None = None
        first = self.kinematics.inverse(goal, qs[0])
        if not first.is_reached:  # the target first, so that it is named as such
            problem = self._problem(first, qs[0], qs[0], goal, 1.0, jumps=False)
            assert problem is not None
            return JointPath(np.zeros((0, 6)), np.zeros((0, 6)), dt_s, stop_of(problem))
        pose = start.copy()
        rotations = Rotation.from_rotvec(np.outer(np.arange(1, samples + 1) / samples, turn)).as_matrix()
        for i in range(1, samples + 1):
            s = i / samples
            pose[:3, :3] = start[:3, :3] @ rotations[i - 1]
            pose[:3, 3] = start[:3, 3] + s * offset
            result = self.kinematics.inverse(pose, _carried_on(qs))
            q = np.asarray(result.q_rad, dtype=float)
            problem = self._problem(result, q, qs[-1], pose, s, jumps=True)
            if problem is not None:
                stop = stop_of(problem)
                break
            qs.append(q)
        table = np.array(qs)
        reached = (len(qs) - 1) / samples  # the fraction of the line the samples cover
        n = max(1, math.ceil(duration_s / dt_s))
        dt = duration_s / n
        s_t, ds_t = minimum_jerk(np.arange(1, n + 1) / n)
        rows = n if stop is None else int(np.searchsorted(s_t, reached, side="right"))
        u = np.minimum(s_t[:rows] * samples, len(qs) - 1)
        low = np.minimum(np.floor(u).astype(int), len(qs) - 2) if len(qs) > 1 else np.zeros(rows, dtype=int)
        if len(qs) > 1:
            q_t, dq_du = _catmull_rom(table, low, u - low)
            qdot = dq_du * (samples * ds_t[:rows] / duration_s)[:, None]
        else:
            q_t = np.repeat(table[:1], rows, axis=0)
            qdot = np.zeros_like(q_t)
        fast = np.abs(qdot) > self.speeds * (1 + 1e-9)
        if fast.any():
            row, joint = (int(v) for v in np.argwhere(fast)[0])
            here = self.kinematics.tcp(q_t[row])[:3, 3]
            value, limit = math.degrees(abs(qdot[row, joint])), math.degrees(self.speeds[joint])
            where = (float(here[0]), float(here[1]), float(here[2]))
            stop = stop_of(PathProblem("joint_speed", joint + 1, value, limit, float(s_t[row]), where))
            q_t, qdot = q_t[:row], qdot[:row]
        if stop is not None and len(q_t):
            qdot[-1] = 0.0
        return JointPath(q_t, qdot, dt, stop)

    def joint(self, q0: FloatArray, q1: FloatArray, speed_rad_s: float, acc_rad_s2: float, dt_s: float) -> JointPath:
        """A ``movej`` from ``q0`` to ``q1`` (see the module docstring).

        Args:
            q0: The joint position now (the arm at rest).
            q1: The target joint position.
            speed_rad_s: The leading joint's top speed (``vel``); no joint exceeds its own limit either.
            acc_rad_s2: The leading joint's top acceleration (``acc``).
            dt_s: Time between two control points.

        Raises:
            ValueError: A speed or an acceleration that is not positive.
        """
        beyond = self.kinematics.beyond_limit(q1)
        if beyond is not None:
            here = self.kinematics.tcp(q1)[:3, 3]
            value, limit = math.degrees(q1[beyond]), math.degrees(self.kinematics.limits_rad[beyond])
            where = (float(here[0]), float(here[1]), float(here[2]))
            problem = PathProblem("joint_limit", beyond + 1, value, limit, 1.0, where)
            return JointPath(np.zeros((0, 6)), np.zeros((0, 6)), dt_s, stop_of(problem))
        if not (speed_rad_s > 0 and acc_rad_s2 > 0):
            raise ValueError(f"expected a movej speed and acceleration above 0, found {speed_rad_s}, {acc_rad_s2}")
        trajectory = _joint_trajectory(q0, q1, np.minimum(speed_rad_s, self.speeds), acc_rad_s2)
        duration = max(trajectory.duration, dt_s)
        n = max(1, math.ceil(duration / dt_s))
        q, qdot = np.empty((n, 6)), np.empty((n, 6))
        for i in range(n):
            q[i], qdot[i], _ = trajectory.at_time((i + 1) * duration / n)
        q[-1], qdot[-1] = q1, 0.0
        return JointPath(q, qdot, duration / n)

    def _problem(
        self,
        result: IKResult,
        q: FloatArray,
        previous: FloatArray,
        pose: FloatArray,
        s: float,
        jumps: bool,
    ) -> PathProblem | None:
        """The first problem of one solved sample (``result``, its joints ``q``), in the plan-time check's order."""
        where = (float(pose[0, 3]), float(pose[1, 3]), float(pose[2, 3]))
        beyond = result.beyond_limit
        if not result.is_reached:
            base = self.kinematics.world2base @ pose
            return PathProblem("reach", None, float(np.linalg.norm(base[:3, 3])), REACH_M, s, where)
        if beyond is not None:
            value, limit = math.degrees(q[beyond]), math.degrees(self.kinematics.limits_rad[beyond])
            return PathProblem("joint_limit", beyond + 1, value, limit, s, where)
        jump = np.abs(q - previous)
        if jumps and float(jump.max()) > JUMP_RAD:
            j = int(jump.argmax())
            return PathProblem("singularity", j + 1, math.degrees(jump[j]), math.degrees(JUMP_RAD), s, where, "branch")
        wrist, elbow = abs(math.sin(q[4])), abs(math.sin(q[2]))
        if min(wrist, elbow) > CLEAR_SIN and result.radial_m > CLEAR_RADIAL_M:
            return None  # far from every singularity: the Jacobian's smallest singular value is well above its bound
        sigma = float(np.linalg.svd(self.kinematics.jacobian(q), compute_uv=False)[-1])
        if sigma < SINGULAR_VALUE_MIN:
            which = "shoulder" if min(wrist, elbow) > 0.1 else ("wrist" if wrist <= elbow else "elbow")
            return PathProblem("singularity", None, sigma, SINGULAR_VALUE_MIN, s, where, which)
        return None


def _catmull_rom(table: FloatArray, low: np.ndarray, frac: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The joints between samples ``low`` and ``low + 1`` of ``table`` at ``frac``, and their derivative in samples.

    The uniform Catmull-Rom spline through the samples: it passes through every sample and reproduces any quadratic
    joint path exactly, so between two samples the TCP leaves the line by the third-order term only. The line is
    extended past its ends by the quadratic through the last three samples (by the chord, with only two).
    """
    if len(table) >= 3:
        before = 3.0 * (table[:1] - table[1:2]) + table[2:3]
        after = 3.0 * (table[-1:] - table[-2:-1]) + table[-3:-2]
    else:
        before, after = 2.0 * table[:1] - table[1:2], 2.0 * table[-1:] - table[-2:-1]
    padded = np.vstack([before, table, after])
    p0, p1, p2, p3 = padded[low], padded[low + 1], padded[low + 2], padded[low + 3]
    f = frac[:, None]
    b = p0 - 2.5 * p1 + 2.0 * p2 - 0.5 * p3
    c = 1.5 * (p1 - p2) + 0.5 * (p3 - p0)
    a = 0.5 * (p2 - p0)
    return p1 + f * (a + f * (b + f * c)), a + f * (2.0 * b + 3.0 * f * c)


def _carried_on(qs: list[FloatArray]) -> FloatArray:
    """The next sample's seed: the joints carried on at their pace (a quadratic through the last three samples).

    The samples are evenly spaced along the line, so the extrapolation's error is of the third order in the
    spacing, and Newton usually converges in one step where a linear seed needs two.
    """
    if len(qs) >= 3:
        return 3.0 * (qs[-1] - qs[-2]) + qs[-3]
    return qs[-1] if len(qs) < 2 else 2.0 * qs[-1] - qs[-2]


def _joint_trajectory(q0: FloatArray, q1: FloatArray, speeds: FloatArray, acc_rad_s2: float) -> Trajectory:
    """``ruckig``'s phase-synchronised, jerk-limited trajectory from rest at ``q0`` to rest at ``q1``."""
    request = InputParameter(6)
    request.current_position = [float(v) for v in q0]
    request.target_position = [float(v) for v in q1]
    request.max_velocity = [float(v) for v in speeds]
    request.max_acceleration = [acc_rad_s2] * 6
    request.max_jerk = [acc_rad_s2 / JERK_RAMP_S] * 6
    request.synchronization = Synchronization.Phase
    trajectory = Trajectory(6)
    result = Ruckig(6).calculate(request, trajectory)
    if result not in (Result.Working, Result.Finished):
        raise ValueError(f"expected a joint move ruckig can time, found {result} from {list(q0)} to {list(q1)}")
    return trajectory
