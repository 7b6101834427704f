"""Executing a generated DRL program in the physics cell, checking every skill step against the live scene.

The program is checked and run by :mod:`onedemo.sim.interpreter`; its built-ins drive the cell: ``movel`` is a
straight Cartesian move of the TCP, ``set_digital_output`` switching the cell's close or open output on (at the
level its polarity gives, :class:`onedemo.codegen.cell.GripperIO`) closes or opens the gripper, ``wait`` runs the
physics. Before anything moves, the program is dry-run against the cell's bounds
(:func:`onedemo.sim.program_check.dry_run`: user-frame ids, speeds, workspace, simulated time), so a runaway
program is refused at once, without spending its time in physics.

**Which call is which step.** The planner's ``plan.json`` lists the steps with the original object names; the
program's skill functions carry the skill names. The executor is given the steps as
:class:`onedemo.sim.contract.StepBinding` s; every call of a function named like a step's skill, at any depth,
is the next step. A call of another skill or a step left over is a mismatch, reported like a failed check.

**Checks.** Before a step's body runs, the live semantic network is grounded from the physics state (the real
update function h, with hysteresis against the previous check) and each precondition literal of the skill,
grounded with the step's objects (parameter *i* ↦ argument *i*), must hold — positive ones present, negated ones
absent — and parameters declared different must be bound to different objects. After the body and a short
settling time the effects are checked the same way. The first mismatch stops the run: the
:class:`ExecutionReport` says which step, which fact, what was expected and what was found. An ``on_step``
callback runs between steps (a person moving an object by hand, a study injecting faults).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import Enum

from onedemo.codegen.cell import CellConfig, default_cell
from onedemo.geometry import Pose, posx_from_pose
from onedemo.planning.grounding import facts_of
from onedemo.scene.files import Scene
from onedemo.scene.network import SemanticNetwork
from onedemo.scene.predicates import PredicateSet
from onedemo.sim.cell import Cell
from onedemo.sim.contract import StepBinding
from onedemo.sim.interpreter import Interpreter
from onedemo.sim.lowering import parse_program
from onedemo.sim.program_bounds import Bounds
from onedemo.sim.program_check import dry_run
from onedemo.sim.program_form import Program
from onedemo.sim.program_values import Posx, Value


class Status(Enum):
    """How a run ended."""

    COMPLETED = "completed"
    PRECONDITION_FAILED = "precondition_failed"
    EFFECT_FAILED = "effect_failed"
    MISMATCH = "mismatch"


@dataclass(frozen=True)
class FailedFact:
    """A fact that did not have the value a skill requires."""

    fact: str
    expected: bool
    found: bool

    def __str__(self) -> str:
        words = {True: "true", False: "false"}
        return f"{self.fact} expected {words[self.expected]}, found {words[self.found]}"


@dataclass(frozen=True)
class StepReport:
    """One executed (or attempted) step."""

    index: int
    step: str
    status: Status
    failed: tuple[FailedFact, ...] = ()
    t_start_s: float = 0.0
    t_end_s: float = 0.0


@dataclass(frozen=True)
class ExecutionReport:
    """The outcome of a run.

    Attributes:
        status: ``COMPLETED`` or the kind of the first failure.
        reason: One line saying what happened.
        steps: Every step reached, the failed one last.
        failed_step: 1-based number of the failed step, or ``None``.
        sim_time_s: Simulated time of the run.
        wall_time_s: Wall-clock time of the run.
        final: The scene at the end (also after a failure).
        network: Its semantic network.
    """

    status: Status
    reason: str
    steps: tuple[StepReport, ...]
    failed_step: int | None
    sim_time_s: float
    wall_time_s: float
    final: Scene
    network: SemanticNetwork

    @property
    def ok(self) -> bool:
        """Whether every step ran and every check passed."""
        return self.status is Status.COMPLETED


@dataclass(frozen=True)
class ExecutorConfig:
    """How the executor drives the cell.

    Attributes:
        speed_m_s: TCP speed of a ``movel`` without ``vel``.
        settle_s: Physics time after a step before its effects are checked.
        live_frames: Pass each step the objects' live poses instead of the program's posx values.
        cell: The robot cell the program was generated for: the gripper's outputs, the caps, the workspace.
    """

    speed_m_s: float = 0.25
    settle_s: float = 0.2
    live_frames: bool = False
    cell: CellConfig = field(default_factory=default_cell)


StepCallback = Callable[[Cell, int], None]
"""``on_step(cell, number)``: runs before step ``number`` (1-based) is checked."""


class _StopError(Exception):
    def __init__(self, report: StepReport, status: Status, reason: str) -> None:
        super().__init__(reason)
        self.report, self.status, self.reason = report, status, reason


class _CellRobot:
    def __init__(self, cell: Cell, config: ExecutorConfig) -> None:
        self.cell, self.config = cell, config

    def move_linear(self, target: Pose, speed_m_s: float | None, duration_s: float | None) -> None:
        speed = speed_m_s or self.config.speed_m_s
        if duration_s:
            speed = max(self.cell.gripper_pose().distance_to(target) / duration_s, 1e-3)
        self.cell.move_gripper(target, speed)

    def set_output(self, channel: int, value: int) -> None:
        io = self.config.cell.gripper
        if channel in (io.close_channel, io.open_channel) and value != io.level(channel, True):
            return  # switching an output off leaves the fingers where they are
        if channel == io.close_channel:
            self.cell.close_gripper()
        elif channel == io.open_channel:
            self.cell.open_gripper()

    def wait(self, seconds: float) -> None:
        self.cell.wait(seconds)


class _Checker:
    """The interpreter's call hook: maps skill calls to steps and checks their conditions."""

    def __init__(
        self,
        cell: Cell,
        steps: Sequence[StepBinding],
        config: ExecutorConfig,
        on_step: StepCallback | None,
        predicates: PredicateSet | None,
    ) -> None:
        self.cell, self.steps, self.config, self.on_step, self.predicates = cell, steps, config, on_step, predicates
        self.skill_names = {s.name for s in steps}
        self.done: list[StepReport] = []
        self.network = cell.network(None, predicates)
        self._current: tuple[int, float] | None = None

    def before(self, name: str, args: tuple[Value, ...], line: int) -> tuple[Value, ...]:
        if name not in self.skill_names:
            return args
        number = len(self.done) + 1
        if number > len(self.steps):
            self._stop(
                number,
                f"({name} …)",
                Status.MISMATCH,
                f"line {line}: the program calls {name} after the last plan step",
            )
        step = self.steps[number - 1]
        if step.name != name:
            self._stop(
                number,
                step.pddl(),
                Status.MISMATCH,
                f"line {line}: the program calls {name}, the plan says {step.pddl()}",
            )
        if self.on_step is not None:
            self.on_step(self.cell, number)
        failed = self._check(step, effects=False)
        if failed:
            self._stop(
                number,
                step.pddl(),
                Status.PRECONDITION_FAILED,
                f"step {number} {step.pddl()}: precondition {failed[0]}",
                failed,
            )
        self._current = (number, self.cell.t_s)
        if self.config.live_frames:
            return tuple(self._live(o, a) for o, a in zip(step.objects, args, strict=False))
        return args

    def after(self, name: str, line: int) -> None:
        if name not in self.skill_names or self._current is None:
            return
        number, t_start = self._current
        step = self.steps[number - 1]
        self.cell.wait(self.config.settle_s)
        failed = self._check(step, effects=True)
        if failed:
            self._stop(
                number,
                step.pddl(),
                Status.EFFECT_FAILED,
                f"step {number} {step.pddl()}: effect {failed[0]}",
                failed,
                t_start,
            )
        self.done.append(StepReport(number, step.pddl(), Status.COMPLETED, (), t_start, self.cell.t_s))
        self._current = None

    def _check(self, step: StepBinding, effects: bool) -> tuple[FailedFact, ...]:
        """The step's preconditions (before it) or effects (after it) that the live network does not show."""
        self.network = self.cell.network(self.network, self.predicates)
        state = facts_of(self.network.facts)
        failed = step.grounded.unmet_effects(state) if effects else step.grounded.missing(state)
        return tuple(FailedFact(f.atom.pddl(), not f.negated, f.negated) for f in failed)

    def _live(self, obj: str, given: Value) -> Value:
        pose = self.cell.observation().poses.get(obj) or self.cell.header.fixed_poses.get(obj)
        return given if pose is None else Posx(posx_from_pose(pose))

    def _stop(
        self,
        number: int,
        step: str,
        status: Status,
        reason: str,
        failed: tuple[FailedFact, ...] = (),
        t_start: float | None = None,
    ) -> None:
        t = self.cell.t_s
        raise _StopError(StepReport(number, step, status, failed, t if t_start is None else t_start, t), status, reason)


def execute(
    cell: Cell,
    program: Program | str,
    steps: Sequence[StepBinding],
    config: ExecutorConfig | None = None,
    on_step: StepCallback | None = None,
    predicates: PredicateSet | None = None,
) -> ExecutionReport:
    """Runs a DRL program in the cell, checking each step's preconditions before it and its effects after it.

    Args:
        cell: The cell, in the program's initial state.
        program: The DRL text or an already checked program.
        steps: The plan steps, one per skill call of the program, in order.
        config: How to drive the cell.
        on_step: Called before each step is checked, e.g. to move an object by hand.
        predicates: The predicate set; the defaults when omitted.

    Returns:
        The report; a failed check is an outcome, not an exception.

    Raises:
        ProgramError: The program is outside the DRL subset, misuses a built-in or exceeds a bound of the cell
            (naming the line); a dry run finds it before anything moves.
    """
    config = config or ExecutorConfig()
    checked = program if isinstance(program, Program) else parse_program(program)
    bounds = Bounds(config.cell, config.speed_m_s)
    dry_run(checked, bounds, cell.gripper_pose())
    checker = _Checker(cell, steps, config, on_step, predicates)
    t0_wall, t0_sim = time.perf_counter(), cell.t_s
    status, reason = Status.COMPLETED, f"all {len(steps)} steps ran and every check passed"
    reports = checker.done
    failed_step: int | None = None
    try:
        Interpreter(checked, _CellRobot(cell, config), checker, bounds, cell.gripper_pose()).run()
        if len(checker.done) < len(steps):
            missing = steps[len(checker.done)]
            status, failed_step = Status.MISMATCH, len(checker.done) + 1
            reason = f"step {failed_step} {missing.pddl()}: the program ended before calling it"
    except _StopError as stop:
        status, reason, failed_step = stop.status, stop.reason, stop.report.index
        reports = [*checker.done, stop.report]
    network = cell.network(checker.network, predicates)
    return ExecutionReport(
        status,
        reason,
        tuple(reports),
        failed_step,
        cell.t_s - t0_sim,
        time.perf_counter() - t0_wall,
        cell.scene("final"),
        network,
    )
