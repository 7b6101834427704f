"""Checks of a program's motion that a forgiving cell cannot fool: contact heights and clearances, from its poses.

The physics cell grasps by weld and pushes penetrating bodies apart, so a run can pass while the program
presses a part into its support or sweeps it through a tower. :func:`check_motion` therefore replays the
program kinematically, from its own poses, without physics: the restricted interpreter runs it on a robot that
only records, and the record is followed with the scene's boxes (:class:`onedemo.scene.model.Node` sizes at
their init poses).

- **Grasp.** When the gripper closes, the object whose box holds the TCP (within :data:`GRASP_REACH_M`) is
  carried rigidly from then on.
- **Release.** When it opens, the carried part's bottom (its box's lowest corner) is compared with the top of
  what is under it (the highest object or spot box whose footprint holds the part's centre, else the table): the
  gap must lie within 0 to :data:`MAX_GAP_M`. The part then settles flat on that top (its yaw kept).
- **Clearance.** Every straight move is sampled every :data:`SAMPLE_M`; at each sample the gripper (a cylinder
  of the fingers' reach around the TCP: the jaws' half stroke plus a finger's thickness, from the TCP up the
  fingers' length and a palm) and the carried part's box must keep :data:`CLEARANCE_M` from every object the
  step does not handle (its objects are the skill call's arguments; a move before a call belongs to that call,
  a move after the last to the last). The distance is that between axis-aligned bounds, which never exceeds
  the true one.

Each violation names the step, the object and the number; :func:`check_motion` returns them all, in program
order, and :func:`motion_failed` turns a run's report into a failure (status ``MOTION_FAILED``) when there is
one: ``onedemo simulate`` checks every program so.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

from onedemo.codegen.cell import CellConfig
from onedemo.codegen.contact import upright
from onedemo.geometry import Pose
from onedemo.robot.contract import StepBinding
from onedemo.robot.executor import ExecutionReport, Status
from onedemo.robot.interpreter import Interpreter
from onedemo.robot.program_bounds import Bounds
from onedemo.robot.program_form import Program
from onedemo.robot.program_values import ProgramHaltError, Value
from onedemo.scene.model import OBJECT, SPOT, Header

CLEARANCE_M = 0.03
"""The least distance between the gripper or a carried part and anything the step does not handle."""

MAX_GAP_M = 0.005
"""The largest drop of a released part onto its support."""

SAMPLE_M = 0.005
"""The spacing of the samples along a move."""

GRASP_REACH_M = 0.01
"""How far outside a part's box the TCP may be for the close to grasp it."""

PALM_M = 0.03
"""The palm's height above the fingers."""

Box = tuple[tuple[float, float, float], tuple[float, float, float]]
"""An axis-aligned box: its lowest and its highest corner."""


@dataclass(frozen=True)
class MotionViolation:
    """One check that failed: the step (1-based, its PDDL), the object, what was measured, in words."""

    step: int
    step_pddl: str
    obj: str
    value_m: float
    words: str


@dataclass(frozen=True)
class _Event:
    kind: str  # "move", "close" or "open"
    step: int
    target: Pose | None = None


class _Recorder:
    """The interpreter's robot and call hook: records moves and gripper switches, with the step they belong to."""

    def __init__(self, cell: CellConfig, skills: frozenset[str]) -> None:
        self.cell, self.skills = cell, skills
        self.events: list[_Event] = []
        self.step = 1
        self.calls = 0

    def move_linear(self, target: Pose, speed_m_s: float | None, duration_s: float | None) -> None:
        self.events.append(_Event("move", self.step, target))

    def move_joint(self, target_deg: tuple[float, ...], speed_deg_s: float, acc_deg_s2: float) -> None:
        self.events.append(_Event("home", self.step))

    def select(self, tool: str | None, tcp: str | None) -> None:
        """Nothing to record."""

    def read_input(self, channel: int) -> int:
        return self.cell.jaws.reads(channel, holding=True)

    def set_output(self, channel: int, value: int) -> None:
        io = self.cell.gripper
        if channel in (io.close_channel, io.open_channel) and value == io.level(channel, True):
            self.events.append(_Event("close" if channel == io.close_channel else "open", self.step))

    def wait(self, seconds: float) -> None:
        """Nothing to record."""

    def before(self, name: str, args: tuple[Value, ...], line: int) -> tuple[Value, ...]:
        if name in self.skills:
            self.calls += 1
            self.step = self.calls
        return args

    def after(self, name: str, line: int) -> None:
        if name in self.skills:
            self.step = self.calls + 1


def check_motion(
    program: Program,
    header: Header,
    poses: Mapping[str, Pose],
    steps: Sequence[StepBinding],
    cell: CellConfig,
) -> tuple[MotionViolation, ...]:
    """Replays a program from its poses and checks every release's gap and every move's clearance.

    Args:
        program: The checked DRL program.
        header: The scene's nodes (their sizes) and the table.
        poses: Every object's pose at the start.
        steps: The plan's steps, one per skill call.
        cell: The cell (the gripper's outputs and jaws).

    Returns:
        The violations, in program order (empty when every check passes).
    """
    recorder = _Recorder(cell, frozenset(s.name for s in steps))
    with contextlib.suppress(ProgramHaltError):  # a program that stops itself has moved as far as it will
        Interpreter(program, recorder, recorder, Bounds(cell)).run()
    return _Replay(header, dict(poses), steps, cell).run(recorder.events)


class _Replay:
    def __init__(self, header: Header, poses: dict[str, Pose], steps: Sequence[StepBinding], cell: CellConfig):
        self.header, self.poses, self.steps, self.cell = header, poses, steps, cell
        self.sizes = {n.name: n.size_m for n in header.nodes}
        self.objects = [n.name for n in header.nodes if n.kind == OBJECT and n.name in poses]
        self.spots = {
            n.name: poses.get(n.name) or header.fixed_poses[n.name]
            for n in header.nodes
            if n.kind == SPOT and (n.name in poses or n.name in header.fixed_poses)
        }
        jaws = cell.jaws
        self.radius_m = math.hypot(jaws.finger.width_m / 2, jaws.stroke_m / 2 + jaws.finger.thickness_m)
        self.reach_m = jaws.finger.length_m + PALM_M
        self.held: tuple[str, Pose] | None = None
        self.tcp: Pose | None = None
        self.out: list[MotionViolation] = []
        self.closest: dict[tuple[int, str], float] = {}

    def run(self, events: Sequence[_Event]) -> tuple[MotionViolation, ...]:
        for event in events:
            if event.kind == "move" and event.target is not None:
                self._move(event.step, event.target)
            elif event.kind == "home":
                self.tcp = None
            elif event.kind == "close":
                self._close()
            elif event.kind == "open":
                self._open(event.step)
        for (step, obj), distance in sorted(self.closest.items()):
            self.out.append(
                MotionViolation(
                    step,
                    self._pddl(step),
                    obj,
                    distance,
                    f"step {step} {self._pddl(step)}: the gripper or the part it carries passes "
                    f"{distance * 100:.1f} cm from {obj} (at least {CLEARANCE_M * 100:g} cm)",
                )
            )
        return tuple(sorted(self.out, key=lambda v: (v.step, v.words)))

    def _pddl(self, step: int) -> str:
        return self.steps[min(step, len(self.steps)) - 1].pddl() if self.steps else "(no step)"

    def _handled(self, step: int) -> frozenset[str]:
        return frozenset(self.steps[min(step, len(self.steps)) - 1].objects) if self.steps else frozenset()

    def _move(self, step: int, target: Pose) -> None:
        start = self.tcp or target
        length = start.distance_to(target)
        count = max(1, math.ceil(length / SAMPLE_M))
        handled = self._handled(step)
        for i in range(count + 1):
            s = i / count
            position = tuple(a + s * (b - a) for a, b in zip(start.position, target.position, strict=True))
            tcp = Pose((position[0], position[1], position[2]), target.quaternion)
            carried = self._carried(tcp)
            for obj in self.objects:
                if obj in handled or (self.held is not None and obj == self.held[0]):
                    continue
                box = self._box(obj, self.poses[obj])
                distance = self._gripper_distance(tcp, box)
                if carried is not None:
                    distance = min(distance, _box_distance(carried, box))
                key = (step, obj)
                if distance < CLEARANCE_M - 1e-9 and distance < self.closest.get(key, math.inf):
                    self.closest[key] = distance
        self.tcp = target
        if self.held is not None:
            self.poses[self.held[0]] = target @ self.held[1]

    def _carried(self, tcp: Pose) -> Box | None:
        if self.held is None:
            return None
        return self._box(self.held[0], tcp @ self.held[1])

    def _gripper_distance(self, tcp: Pose, box: Box) -> float:
        x, y, z = tcp.position
        dx = max(box[0][0] - x, 0.0, x - box[1][0])
        dy = max(box[0][1] - y, 0.0, y - box[1][1])
        dz = max(box[0][2] - (z + self.reach_m), 0.0, z - box[1][2])
        return math.hypot(max(math.hypot(dx, dy) - self.radius_m, 0.0), dz)

    def _close(self) -> None:
        if self.tcp is None or self.held is not None:
            return
        for obj in self.objects:
            lo, hi = self._box(obj, self.poses[obj])
            if all(
                a - GRASP_REACH_M <= p <= b + GRASP_REACH_M for a, p, b in zip(lo, self.tcp.position, hi, strict=True)
            ):
                self.held = (obj, self.tcp.inverse() @ self.poses[obj])
                return

    def _open(self, step: int) -> None:
        if self.held is None:
            return
        obj = self.held[0]
        self.held = None
        lo, hi = self._box(obj, self.poses[obj])
        cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
        top, support = self.header.table_z, "the table"
        for other in [*self.objects, *self.spots]:
            if other == obj:
                continue
            pose = self.spots[other] if other in self.spots else self.poses[other]
            olo, ohi = self._box(other, pose)
            if olo[0] <= cx <= ohi[0] and olo[1] <= cy <= ohi[1] and ohi[2] <= lo[2] + 0.02 and ohi[2] > top:
                top, support = ohi[2], other
        gap = lo[2] - top
        if not -1e-4 <= gap <= MAX_GAP_M + 1e-4:
            what = f"{-gap * 1000:.1f} mm into" if gap < 0 else f"{gap * 1000:.1f} mm above"
            self.out.append(
                MotionViolation(
                    step,
                    self._pddl(step),
                    obj,
                    gap,
                    f"step {step} {self._pddl(step)}: {obj} is released {what} {support} "
                    f"(expected 0 to {MAX_GAP_M * 1000:g} mm above)",
                )
            )
        pose = upright(self.poses[obj])  # it settles flat on its support
        half = self._box(obj, pose)[1][2] - pose.position[2]
        self.poses[obj] = Pose((pose.position[0], pose.position[1], top + half), pose.quaternion)

    def _box(self, name: str, pose: Pose) -> Box:
        sx, sy, sz = self.sizes.get(name, (0.0, 0.0, 0.0))
        r = pose.rotation_rows()
        half = [sum(abs(r[3 * row + col]) * extent / 2 for col, extent in enumerate((sx, sy, sz))) for row in range(3)]
        x, y, z = pose.position
        if name in self.spots and name not in self.objects:
            return (x - half[0], y - half[1], z - sz), (x + half[0], y + half[1], z)  # a spot's pose is its top
        return (x - half[0], y - half[1], z - half[2]), (x + half[0], y + half[1], z + half[2])


def _box_distance(a: Box, b: Box) -> float:
    gaps = [max(b[0][i] - a[1][i], 0.0, a[0][i] - b[1][i]) for i in range(3)]
    return math.sqrt(sum(g * g for g in gaps))


def motion_failed(report: ExecutionReport, violations: Sequence[MotionViolation]) -> ExecutionReport:
    """The report of a run whose program failed :func:`check_motion`: status ``MOTION_FAILED``, the first violation.

    A run the physics let pass still fails: its reason names the step, the object and the number.
    """
    if not violations:
        return report
    first = violations[0]
    more = f" (and {len(violations) - 1} more)" if len(violations) > 1 else ""
    return replace(report, status=Status.MOTION_FAILED, reason=first.words + more, failed_step=first.step)
