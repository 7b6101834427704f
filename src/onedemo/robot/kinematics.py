"""Forward and inverse kinematics of the Doosan M0609 (pure numpy).

**The chain as data.** :data:`M0609_JOINTS` holds the six joint origins of Doosan's own URDF
(``dsr_description2/urdf/m0609.white.urdf`` of ``doosan-robotics/doosan-robot2``, commit f8c6dc6, copied as
``robots/m0609.urdf`` beside the project's design notes), number for number: each joint ``i`` places its child
link at ``Trans(xyz) · RPY(roll, pitch, yaw)`` in its parent and rotates it about its own z axis, so
``link_i2base = Π_j≤i Trans(xyz_j) · Rz(yaw_j) · Ry(pitch_j) · Rx(roll_j) · Rz(q_j)``. The URDF's angles are
1.571, not π/2, exactly as Doosan wrote them; the numbers are kept as they are so that forward kinematics agree
with every tool that reads the same URDF (the tests check 42 reference positions to 0.1 mm and an independent
product parsed from the XML).

**Forward kinematics** (:meth:`Kinematics.forward`) is that product for all six joints at once: the six local
transforms are built in one vectorised step from ``cos q`` and ``sin q`` (``Rz(q)`` mixes only the first two
columns of the fixed origin), then chained by five 4×4 products. The world pose of ``base_0`` (``robot.base``
of ``cell.yaml``) goes in front and the TCP offset (``tcp.offset``, ``tcp2flange``) behind.

**Inverse kinematics** (:meth:`Kinematics.inverse`) answers a TCP pose in the world with the joint position
nearest a seed:

1. *From a near seed* (the simulation's every control step, a path sampled every few millimetres): Newton's
   method on the exact chain, ``J(q) Δq = e`` with ``e`` the flange's position error and its rotation error
   (``vee(R_t Rᵀ − R R_tᵀ) / 2``) and ``J`` the analytic geometric Jacobian (columns ``z_i × (p − o_i)``,
   ``z_i``). From a seed within a few millimetres one or two steps reach 1e-9 m; Newton stays on the seed's
   branch, which is what continuity along a path needs.
2. *From anywhere*: the closed form of the ideal arm (the same lengths with exact right angles). Joints 4, 5
   and 6 meet at one point, the wrist centre, 0.121 m behind the flange along its z axis; joint 1 turns the
   arm's plane so that the wrist centre lies on the shoulder's 0.006 m lateral offset (two shoulder branches),
   joints 2 and 3 form a triangle with the upper arm (0.411 m) and the forearm (0.368 m) (two elbow branches),
   and the wrist's ``R_3_6 = Rx(π/2) Rz(q4) Rx(−π/2) Rz(q5) Rx(π/2) Rz(q6)`` gives joints 4–6 (two wrist
   branches; at ``q5 = 0`` joint 4 keeps the seed's value). Each of the eight candidates is moved by whole turns
   to the representative nearest the seed within the joint limits; the nearest one is refined by Newton on the
   exact chain (the 1.571 angles move the ideal answer by about 0.2 mm).
3. *Out of reach*: no candidate (the wrist centre farther than 0.779 m from the shoulder, or inside the
   shoulder's offset cylinder) or no convergence; damped least squares from the seed then gives the closest
   configuration the arm can take, reported as not reached.

**Why no dependency.** ``mink`` (differential IK as a quadratic program) reads its model from MuJoCo, so it
cannot serve a layer that must not import MuJoCo, and it is iterative where a closed form exists. ``ruckig``
(jerk-limited online trajectories) and ``toppra`` (time-optimal path parameterisation) answer how fast a path
may be run; the controller runs a ``movel`` at the program's speed, so the check only needs the joint speeds
that speed implies (:mod:`onedemo.robot.paths`), which the Jacobian gives directly. Neither solves IK. ``ruckig``
does time the simulation's ``movej`` (:mod:`onedemo.sim.motion`): a point-to-point move from rest to rest under
the program's ``vel`` and ``acc`` is exactly its problem, and ``toppra``'s path-following adds nothing there.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from onedemo.codegen.hardware import Arm
from onedemo.geometry import FloatArray, Pose

JOINT_COUNT = 6

JointValues = Sequence[float] | FloatArray
"""Six joint values (radians), as floats or an array."""


@dataclass(frozen=True)
class JointOrigin:
    """One revolute joint of the URDF: its child link's origin in the parent link, the joint rotating about z.

    Attributes:
        name: The URDF joint's name.
        parent: The parent link.
        child: The child link.
        xyz_m: The origin's translation.
        rpy_rad: The origin's roll, pitch and yaw (URDF: ``Rz(yaw) · Ry(pitch) · Rx(roll)``).
    """

    name: str
    parent: str
    child: str
    xyz_m: tuple[float, float, float]
    rpy_rad: tuple[float, float, float]


M0609_JOINTS = (
    JointOrigin("joint1", "base_0", "link1", (0.0, 0.0, 0.1525), (0.0, 0.0, 0.0)),
    JointOrigin("joint2", "link1", "link2", (0.0, 0.006, 0.0), (0.0, -1.571, -1.571)),
    JointOrigin("joint3", "link2", "link3", (0.411, 0.0, 0.0), (0.0, 0.0, 1.571)),
    JointOrigin("joint4", "link3", "link4", (0.0, -0.368, 0.0), (1.571, 0.0, 0.0)),
    JointOrigin("joint5", "link4", "link5", (0.0, 0.0, 0.0), (-1.571, 0.0, 0.0)),
    JointOrigin("joint6", "link5", "link6", (0.0, -0.121, 0.0), (1.571, 0.0, 0.0)),
)
"""The M0609's joint origins, copied from Doosan's URDF (see the module docstring)."""

SHOULDER_HEIGHT_M = 0.1525
SHOULDER_OFFSET_M = 0.006
UPPER_ARM_M = 0.411
FOREARM_M = 0.368
WRIST_M = 0.121
REACH_M = UPPER_ARM_M + FOREARM_M + WRIST_M
"""The flange's farthest distance from the shoulder (joint 2), 0.9 m: the M0609's documented reach."""

NEWTON_STEPS = 8
TOLERANCE = 1e-9
"""Newton stops when the flange's position error (m) and rotation error (rad) are both below this."""

MAX_STEP_RAD = 0.3
"""The longest Newton step on any joint; a longer one (near a singularity) is shortened to it."""

FAR_NEWTON_STEPS = 30
"""Newton's steps from a closed-form candidate, which may lie near a singularity."""

NEAR_SEED_M = 0.03
"""A seed whose flange is closer than this to the target is refined by Newton directly."""

_TWO_PI = 2.0 * math.pi


def rpy_matrix(roll: float, pitch: float, yaw: float) -> FloatArray:
    """The URDF rotation ``Rz(yaw) · Ry(pitch) · Rx(roll)``."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


Link = tuple[float, float, float, float, float, float, float, float, float, float, float, float]
"""A link's pose as twelve floats: the rotation row by row, then the position."""


def _origin_rows(joints: tuple[JointOrigin, ...]) -> tuple[Link, ...]:
    rows: list[Link] = []
    for joint in joints:
        r = rpy_matrix(*joint.rpy_rad)
        rows.append((*(float(v) for v in r.ravel()), *joint.xyz_m))  # type: ignore[arg-type]
    return tuple(rows)


_EXACT = _origin_rows(M0609_JOINTS)


def links(q_rad: JointValues, origins: tuple[Link, ...] = _EXACT) -> list[Link]:
    """The six links' poses in the base frame (``base_0``) at joint position ``q_rad``, as twelve floats each.

    Written out in plain floats: for six small transforms this is several times faster than numpy's calls.
    """
    out: list[Link] = []
    a00, a01, a02, a10, a11, a12, a20, a21, a22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    x = y = z = 0.0
    for (f00, f01, f02, f10, f11, f12, f20, f21, f22, fx, fy, fz), q in zip(origins, q_rad, strict=True):
        x, y, z = (
            x + a00 * fx + a01 * fy + a02 * fz,
            y + a10 * fx + a11 * fy + a12 * fz,
            z + a20 * fx + a21 * fy + a22 * fz,
        )
        b00 = a00 * f00 + a01 * f10 + a02 * f20
        b01 = a00 * f01 + a01 * f11 + a02 * f21
        b02 = a00 * f02 + a01 * f12 + a02 * f22
        b10 = a10 * f00 + a11 * f10 + a12 * f20
        b11 = a10 * f01 + a11 * f11 + a12 * f21
        b12 = a10 * f02 + a11 * f12 + a12 * f22
        b20 = a20 * f00 + a21 * f10 + a22 * f20
        b21 = a20 * f01 + a21 * f11 + a22 * f21
        b22 = a20 * f02 + a21 * f12 + a22 * f22
        c, s = math.cos(q), math.sin(q)
        a00, a01, a02 = b00 * c + b01 * s, b01 * c - b00 * s, b02
        a10, a11, a12 = b10 * c + b11 * s, b11 * c - b10 * s, b12
        a20, a21, a22 = b20 * c + b21 * s, b21 * c - b20 * s, b22
        out.append((a00, a01, a02, a10, a11, a12, a20, a21, a22, x, y, z))
    return out


def link_matrix(link: Link) -> FloatArray:
    """A link's pose as a 4×4 matrix."""
    out = np.eye(4)
    out[:3, :3] = np.reshape(link[:9], (3, 3))
    out[:3, 3] = link[9:]
    return out


def chain(q_rad: JointValues) -> FloatArray:
    """The six links' poses in the base frame (``base_0``), a ``(6, 4, 4)`` stack, at joint position ``q_rad``."""
    out = np.zeros((JOINT_COUNT, 4, 4))
    flat = np.asarray(links(q_rad))
    out[:, :3, :3] = flat[:, :9].reshape(JOINT_COUNT, 3, 3)
    out[:, :3, 3] = flat[:, 9:]
    out[:, 3, 3] = 1.0
    return out


def jacobian_rows(chain_links: list[Link], px: float, py: float, pz: float) -> list[list[float]]:
    """The geometric Jacobian at point ``p`` (rows: ``v_x, v_y, v_z, ω_x, ω_y, ω_z``; a column per joint)."""
    rows: list[list[float]] = [[], [], [], [], [], []]
    for link in chain_links:
        zx, zy, zz = link[2], link[5], link[8]
        dx, dy, dz = px - link[9], py - link[10], pz - link[11]
        rows[0].append(zy * dz - zz * dy)
        rows[1].append(zz * dx - zx * dz)
        rows[2].append(zx * dy - zy * dx)
        rows[3].append(zx)
        rows[4].append(zy)
        rows[5].append(zz)
    return rows


def _error(target: Link, pose: Link) -> list[float]:
    """The position error and the rotation error (``sin θ`` times the axis) from ``pose`` to ``target``.

    The rotation error is ``vee(R_t Rᵀ − R R_tᵀ) / 2``; only the off-diagonal entries of ``R_t Rᵀ`` are needed.
    """
    t00, t01, t02, t10, t11, t12, t20, t21, t22 = target[:9]
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = pose[:9]
    m21 = t20 * r10 + t21 * r11 + t22 * r12
    m12 = t10 * r20 + t11 * r21 + t12 * r22
    m02 = t00 * r20 + t01 * r21 + t02 * r22
    m20 = t20 * r00 + t21 * r01 + t22 * r02
    m10 = t10 * r00 + t11 * r01 + t12 * r02
    m01 = t00 * r10 + t01 * r11 + t02 * r12
    e = [
        target[9] - pose[9],
        target[10] - pose[10],
        target[11] - pose[11],
        0.5 * (m21 - m12),
        0.5 * (m02 - m20),
        0.5 * (m10 - m01),
    ]
    trace = t00 * r00 + t01 * r01 + t02 * r02 + t10 * r10 + t11 * r11 + t12 * r12 + t20 * r20 + t21 * r21 + t22 * r22
    if trace < -0.999:  # rotated by nearly π: the vee vanishes, so take a finite step about any axis
        e[3] += 0.1
    return e


def _step(chain_links: list[Link], e: list[float]) -> list[float] | None:
    """A Newton step for the error ``e``, solved blockwise at the wrist centre; ``None`` at a singularity.

    At the wrist centre ``w`` (``WRIST_M`` behind the flange) joints 4–6 barely move the point (exactly not, on
    the ideal arm), so ``J_w = [[A, ε], [B, C]]`` is nearly block-triangular: ``A Δq₁₂₃ = Δw`` and then
    ``C Δq₄₅₆ = Δω − B Δq₁₂₃``, two 3×3 systems by Cramer's rule. Dropping ``ε`` (about 1e-5 m/rad from the
    1.571 angles) keeps the iteration contracting at a rate near 1e-4 on top of Newton's.
    """
    last = chain_links[-1]
    wx, wy, wz = last[9] - WRIST_M * last[2], last[10] - WRIST_M * last[5], last[11] - WRIST_M * last[8]
    ex, ey, ez = e[3], e[4], e[5]
    # the wrist centre's error: the flange's, less the rotation error's lever on the offset (ω × (w − p))
    lx, ly, lz = -WRIST_M * last[2], -WRIST_M * last[5], -WRIST_M * last[8]
    vx = e[0] + ey * lz - ez * ly
    vy = e[1] + ez * lx - ex * lz
    vz = e[2] + ex * ly - ey * lx
    a = jacobian_rows(chain_links[:3], wx, wy, wz)
    first = _solve3(a[0], a[1], a[2], (vx, vy, vz))
    if first is None:
        return None
    wrist = jacobian_rows(chain_links[3:], wx, wy, wz)
    rx = ex - a[3][0] * first[0] - a[3][1] * first[1] - a[3][2] * first[2]
    ry = ey - a[4][0] * first[0] - a[4][1] * first[1] - a[4][2] * first[2]
    rz = ez - a[5][0] * first[0] - a[5][1] * first[1] - a[5][2] * first[2]
    second = _solve3(wrist[3], wrist[4], wrist[5], (rx, ry, rz))
    if second is None:
        return None
    return [*first, *second]


def _solve3(r0: list[float], r1: list[float], r2: list[float], b: tuple[float, float, float]) -> list[float] | None:
    """The 3×3 system with rows ``r0, r1, r2`` by Cramer's rule; ``None`` when (nearly) singular."""
    a, b_, c = r0
    d, e, f = r1
    g, h, i = r2
    co0, co1, co2 = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * co0 + b_ * co1 + c * co2
    if abs(det) < 1e-12:
        return None
    x, y, z = b
    inv = 1.0 / det
    return [
        (x * co0 + y * (c * h - b_ * i) + z * (b_ * f - c * e)) * inv,
        (x * co1 + y * (a * i - c * g) + z * (c * d - a * f)) * inv,
        (x * co2 + y * (b_ * g - a * h) + z * (a * e - b_ * d)) * inv,
    ]


@dataclass(frozen=True)
class IKResult:
    """An answer of the inverse kinematics.

    Attributes:
        q_rad: The joint position: the solution, or the closest the arm comes when not reached.
        is_reached: Whether the flange reaches the target to the solver's tolerance.
        beyond_limit: The joint (0-based) outside its limit in the nearest solution, if any.
        error_m: The remaining position error of the flange.
        radial_m: The wrist's distance (``link5``'s origin) from joint 1's axis at ``q_rad`` (0: the shoulder
            singularity).
    """

    q_rad: FloatArray = field(compare=False)
    is_reached: bool
    beyond_limit: int | None
    error_m: float
    radial_m: float = field(default=math.inf, compare=False)


@dataclass(frozen=True)
class Forward:
    """The arm at one joint position, in the world frame.

    Attributes:
        links: ``link1`` … ``link6`` as a ``(6, 4, 4)`` stack of ``link2world`` matrices.
        flange: ``flange2world`` (``link6``).
        tcp: ``tcp2world``.
    """

    links: FloatArray = field(compare=False)
    flange: FloatArray = field(compare=False)
    tcp: FloatArray = field(compare=False)


class Kinematics:
    """The M0609 standing at a base in the world with a TCP offset on its flange, and its joint limits."""

    def __init__(self, base2world: Pose, tcp2flange: Pose, limits_deg: Sequence[float]) -> None:
        """Builds the arm's kinematics.

        Args:
            base2world: The pose of ``base_0`` in the world (``robot.base``).
            tcp2flange: The TCP offset (``tcp.offset``).
            limits_deg: Symmetric position limits of joints 1 to 6 (± degrees).
        """
        self.base2world = base2world.matrix()
        self.world2base = base2world.inverse().matrix()
        self.tcp2flange = tcp2flange.matrix()
        self.flange2tcp = tcp2flange.inverse().matrix()
        self.limits_rad = np.radians(np.asarray(limits_deg, dtype=float))
        self._limits = [float(v) + 1e-9 for v in self.limits_rad]

    @classmethod
    def from_arm(cls, arm: Arm, tcp2flange: Pose) -> Kinematics:
        """The kinematics of a cell's arm (``CellConfig.arm``) with its TCP offset (``CellConfig.tcp2flange``)."""
        return cls(arm.base, tcp2flange, arm.joint_limits_deg)

    def forward(self, q_rad: JointValues) -> Forward:
        """Every link, the flange and the TCP in the world at joint position ``q_rad``."""
        stack = self.base2world[None] @ chain(q_rad)
        return Forward(stack, stack[-1], stack[-1] @ self.tcp2flange)

    def tcp(self, q_rad: JointValues) -> FloatArray:
        """``tcp2world`` at joint position ``q_rad``."""
        flange = link_matrix(links(q_rad)[-1])
        out: FloatArray = self.base2world @ flange @ self.tcp2flange
        return out

    def jacobian(self, q_rad: JointValues) -> FloatArray:
        """The TCP's geometric Jacobian in the base frame: rows ``v_x, v_y, v_z, ω_x, ω_y, ω_z``."""
        stack = links(q_rad)
        tcp = link_matrix(stack[-1]) @ self.tcp2flange
        return np.array(jacobian_rows(stack, *(float(v) for v in tcp[:3, 3])))

    def beyond_limit(self, q_rad: JointValues) -> int | None:
        """The first joint (0-based) outside its limit, or ``None``."""
        for i, (q, limit) in enumerate(zip(q_rad, self._limits, strict=True)):
            if abs(q) > limit:
                return i
        return None

    def inverse(self, tcp2world: FloatArray, seed_rad: JointValues) -> IKResult:
        """The joint position nearest ``seed_rad`` that puts the TCP at ``tcp2world`` (see the module docstring).

        Args:
            tcp2world: The target, a 4×4 matrix.
            seed_rad: The joint position to stay near (the current one).

        Returns:
            The solution; when not reached, the closest configuration damped least squares finds.
        """
        flange = self.world2base @ tcp2world @ self.flange2tcp
        target: Link = (*flange[:3, :3].ravel().tolist(), *flange[:3, 3].tolist())
        seed = [float(v) for v in seed_rad]
        chain_links = links(seed)
        last = chain_links[-1]
        gap = math.dist(target[9:], last[9:])
        if gap < NEAR_SEED_M:
            q, size, error, wrist = _newton(target, seed, chain_links)
            if size < TOLERANCE and max(abs(a - b) for a, b in zip(q, seed, strict=True)) < 0.5:
                return IKResult(np.array(q), True, self.beyond_limit(q), error, math.hypot(wrist[9], wrist[10]))
        starts = sorted(
            (self._wrapped(c, seed) for c in _closed_form(target, seed)), key=lambda c: self._distance(c, seed)
        )
        for start in starts:
            q, size, error, wrist = _newton(target, start, links(start), FAR_NEWTON_STEPS)
            if size < TOLERANCE:
                return IKResult(np.array(q), True, self.beyond_limit(q), error, math.hypot(wrist[9], wrist[10]))
        q = _damped(target, seed)
        final = links(q)
        error = math.dist(target[9:], final[-1][9:])
        return IKResult(np.array(q), False, self.beyond_limit(q), error, math.hypot(final[4][9], final[4][10]))

    def _wrapped(self, q: list[float], seed: list[float]) -> list[float]:
        """Each joint moved by whole turns to the value nearest the seed, preferring values within the limits."""
        out = [a + _TWO_PI * round((b - a) / _TWO_PI) for a, b in zip(q, seed, strict=True)]
        for i, limit in enumerate(self._limits):
            if abs(out[i]) > limit:
                alternative = out[i] - math.copysign(_TWO_PI, out[i])
                if abs(alternative) <= limit:
                    out[i] = alternative
        return out

    def _distance(self, q: list[float], seed: list[float]) -> float:
        penalty = 1e3 if self.beyond_limit(q) is not None else 0.0
        return sum(abs(a - b) for a, b in zip(q, seed, strict=True)) + penalty


def _newton(
    target: Link, q: list[float], chain_links: list[Link], steps: int = NEWTON_STEPS
) -> tuple[list[float], float, float, Link]:
    """Newton's method on the exact chain from ``q`` (whose links are ``chain_links``).

    A step longer than ``MAX_STEP_RAD`` on some joint (near a singularity) is shortened to it.

    Returns:
        The joint position, the final error's largest component, the flange's position error and ``link5`` there.
    """
    for _ in range(steps):
        last = chain_links[-1]
        e = _error(target, last)
        size = max(abs(v) for v in e)
        if size < TOLERANCE:
            return q, size, math.dist(target[9:], last[9:]), chain_links[4]
        step = _step(chain_links, e)
        if step is None:
            return q, math.inf, math.dist(target[9:], last[9:]), chain_links[4]
        longest = max(abs(v) for v in step)
        scale = MAX_STEP_RAD / longest if longest > MAX_STEP_RAD else 1.0
        q = [a + scale * b for a, b in zip(q, step, strict=True)]
        chain_links = links(q)
    last = chain_links[-1]
    return q, max(abs(v) for v in _error(target, last)), math.dist(target[9:], last[9:]), chain_links[4]


def _damped(target: Link, q: list[float], steps: int = 300, damping: float = 0.05) -> list[float]:
    """Damped least squares from ``q``: the configuration closest to an unreachable target."""
    x = np.array(q)
    for _ in range(steps):
        chain_links = links(x.tolist())
        last = chain_links[-1]
        e = np.array(_error(target, last))
        if float(np.max(np.abs(e))) < TOLERANCE:
            break
        j = np.array(jacobian_rows(chain_links, last[9], last[10], last[11]))
        x = x + j.T @ np.linalg.solve(j @ j.T + damping**2 * np.eye(6), e)
    return [float(v) for v in x]


def _closed_form(target: Link, seed: list[float]) -> list[list[float]]:
    """The ideal arm's (exact right angles) solutions for the flange pose ``target`` in the base frame.

    A wrist centre slightly beyond the ideal triangle's reach is clamped to it: the exact chain differs by a
    fraction of a millimetre, and Newton decides.
    """
    x = target[9] - WRIST_M * target[2]
    y = target[10] - WRIST_M * target[5]
    z = target[11] - WRIST_M * target[8]
    r2 = x * x + y * y - SHOULDER_OFFSET_M**2
    if r2 < -1e-5:
        return []
    r = math.sqrt(max(r2, 0.0))
    h = z - SHOULDER_HEIGHT_M
    c3 = (r * r + h * h - UPPER_ARM_M**2 - FOREARM_M**2) / (2 * UPPER_ARM_M * FOREARM_M)
    if abs(c3) > 1.0 + 2e-3:
        return []
    c3 = max(-1.0, min(1.0, c3))
    rotation = np.reshape(target[:9], (3, 3))
    out: list[list[float]] = []
    for u in (r, -r):
        q1 = math.atan2(y, x) - math.atan2(SHOULDER_OFFSET_M, u)
        for q3 in (math.acos(c3), -math.acos(c3)):
            q2 = math.atan2(u, h) - math.atan2(FOREARM_M * math.sin(q3), UPPER_ARM_M + FOREARM_M * math.cos(q3))
            link3 = links([q1, q2, q3], _IDEAL[:3])[2]
            m = np.reshape(link3[:9], (3, 3)).T @ rotation
            out.extend([q1, q2, q3, *wrist] for wrist in _wrist(m, seed[3]))
    return out


def _wrist(m: FloatArray, seed4: float) -> list[tuple[float, float, float]]:
    """Joints 4–6 from ``R_3_6 = Rx(π/2) Rz(q4) Rx(−π/2) Rz(q5) Rx(π/2) Rz(q6)``.

    Its z column is ``(sin q5 cos q4, −cos q5, sin q5 sin q4)``, which gives q5 (two signs) and q4; the rest,
    ``(Ry(−q4) Rz(q5) Rx(π/2))ᵀ R_3_6 = Rz(q6)``, gives q6. At ``sin q5 = 0`` only q4 + q6 is fixed, and joint 4
    keeps the seed's value.
    """
    s5 = math.hypot(float(m[0, 2]), float(m[2, 2]))
    out: list[tuple[float, float, float]] = []
    for sign in (1.0, -1.0):
        q5 = math.atan2(sign * s5, -float(m[1, 2]))
        q4 = math.atan2(sign * float(m[2, 2]), sign * float(m[0, 2])) if s5 > 1e-9 else seed4
        rest = (_rot_y(-q4) @ _rot_z(q5) @ _RX90).T @ m
        out.append((q4, q5, math.atan2(float(rest[1, 0]), float(rest[0, 0]))))
    return out


def _right_angles(rpy: tuple[float, float, float]) -> tuple[float, float, float]:
    """The URDF's 1.571 read as the right angle it stands for: the ideal arm of the closed form."""
    roll, pitch, yaw = (round(a / 1.571) * math.pi / 2 for a in rpy)
    return (roll, pitch, yaw)


_IDEAL = _origin_rows(
    tuple(JointOrigin(j.name, j.parent, j.child, j.xyz_m, _right_angles(j.rpy_rad)) for j in M0609_JOINTS)
)
_RX90 = rpy_matrix(math.pi / 2, 0.0, 0.0)


def _rot_y(angle: float) -> FloatArray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rot_z(angle: float) -> FloatArray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
