"""Executing a generated DRL program in the physics cell, checking every skill step against the live scene.

The program is checked and run by :mod:`onedemo.robot.interpreter`; its built-ins drive the cell: ``movel`` is a
straight Cartesian move of the TCP, ``set_digital_output`` switching the cell's close or open output on (at the
level its polarity gives, :class:`onedemo.codegen.cell.GripperIO`) closes or opens the gripper, ``wait`` runs the
physics, ``get_digital_input`` of the cell's grasp-confirming input (``gripper.closed_input``) asks the driver
whether the grasp holds (:meth:`onedemo.robot.protocol.CellDriver.grasp_holds`), ``set_tool`` and ``set_tcp``
select what the program was generated for, and ``movej`` (the home moves) is the driver's joint move
(:meth:`onedemo.robot.protocol.CellDriver.move_joints`). A program that stops itself (the
grasp check's ``exit()``) ends the run with status ``HALTED`` and its message. Before anything moves, the
program is dry-run against the cell's bounds (:func:`onedemo.robot.program_check.dry_run`: user-frame ids,
speeds, workspace, simulated time), so a runaway program is refused at once, without spending its time in
physics.

**Which call is which step.** The planner's ``plan.json`` lists the steps with the original object names; the
program's skill functions carry the skill names. The executor is given the steps as
:class:`onedemo.robot.contract.StepBinding` s; every call of a function named like a step's skill, at any depth,
is the next step. A call of another skill or a step left over is a mismatch, reported like a failed check.

**Checks.** Before a step's body runs, the live semantic network is grounded from the physics state (the real
update function h, with hysteresis against the previous check) and each precondition literal of the skill,
grounded with the step's objects (parameter *i* ↦ argument *i*), must hold — positive ones present, negated ones
absent — and parameters declared different must be bound to different objects. After the body and a short
settling time the effects are checked the same way. The first mismatch stops the run: the
:class:`ExecutionReport` says which step, which fact, what was expected and what was found. An ``on_step``
callback runs between steps (a person moving an object by hand, a study injecting faults).

**Monitored runs.** With ``ExecutorConfig.monitor`` the executor drives the cell through the
:class:`onedemo.robot.protocol.CellDriver` protocol with a watch on every move and wait, and a
:class:`onedemo.robot.monitor.Monitor` keeps the network live: between two steps nothing may change, each step's
objects must be where the program predicts them, a held object must stay held until the program opens the
gripper, and a step must leave the objects it does not touch alone. The first deviation stops the motion at
once; the cell settles, and the report carries the :class:`onedemo.robot.monitor.Deviation` (status
``DEVIATION``) for the caller to recover from (:mod:`onedemo.app.recovery`). A :class:`Disturbance` (the
seeded faults of :mod:`onedemo.sim.faults`) acts on the cell between steps and at every watch during them.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import Protocol

from onedemo.codegen.cell import CellConfig, default_cell
from onedemo.geometry import Pose, posx_from_pose
from onedemo.planning.grounding import facts_of
from onedemo.robot.contract import StepBinding
from onedemo.robot.interpreter import Interpreter
from onedemo.robot.lowering import parse_program
from onedemo.robot.monitor import DEFAULT_TOLERANCE_M, Deviation, FailedFact, Monitor
from onedemo.robot.program_bounds import Bounds
from onedemo.robot.program_check import dry_run
from onedemo.robot.program_form import Program
from onedemo.robot.program_values import Posx, ProgramHaltError, Value
from onedemo.robot.protocol import CellDriver, ProtectiveStop, Stop, Watch
from onedemo.scene.files import Scene
from onedemo.scene.network import SemanticNetwork
from onedemo.scene.predicates import PredicateSet
from onedemo.scene.update import initial_network, update

__all__ = [
    "Disturbance",
    "ExecutionReport",
    "ExecutorConfig",
    "FailedFact",
    "Status",
    "StepCallback",
    "StepReport",
    "execute",
]


class Status(Enum):
    """How a run ended."""

    COMPLETED = "completed"
    PRECONDITION_FAILED = "precondition_failed"
    EFFECT_FAILED = "effect_failed"
    MISMATCH = "mismatch"
    DEVIATION = "deviation"
    STOPPED = "protective_stop"
    HALTED = "halted"
    MOTION_FAILED = "motion_failed"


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
        deviation: What a monitored run saw that stopped it (``None`` otherwise).
        stop: The controller's protective stop that halted the run (``None`` otherwise).
        stop_line: The program line of the motion the stop halted.
    """

    status: Status
    reason: str
    steps: tuple[StepReport, ...]
    failed_step: int | None
    sim_time_s: float
    wall_time_s: float
    final: Scene
    network: SemanticNetwork
    deviation: Deviation | None = None
    stop: Stop | None = None
    stop_line: int | None = None

    @property
    def completed(self) -> int:
        """How many steps ran through every check."""
        return sum(step.status is Status.COMPLETED for step in self.steps)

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
        monitor: Monitor the run (:mod:`onedemo.robot.monitor`) and stop at the first deviation.
        tolerance_m: How far an object may be from where it should be in a monitored run.
        stop_settle_s: Physics time after a monitored run stopped, before the scene is observed.
    """

    speed_m_s: float = 0.25
    settle_s: float = 0.2
    live_frames: bool = False
    cell: CellConfig = field(default_factory=default_cell)
    monitor: bool = False
    tolerance_m: float = DEFAULT_TOLERANCE_M
    stop_settle_s: float = 0.6


StepCallback = Callable[[int], None]
"""``on_step(number)``: runs before step ``number`` (1-based) is checked."""


class Disturbance(Protocol):
    """What acts on the cell while a monitored program runs (a person, a slipping grasp): seeded faults."""

    def between(self, step: int) -> None:
        """Called before step ``step`` (numbered across programs from ``execute``'s ``first_step``) is checked."""

    def during(self, step: int) -> None:
        """Called at every watch while step ``step`` runs."""


class _StopError(Exception):
    def __init__(self, report: StepReport, status: Status, reason: str, deviation: Deviation | None = None) -> None:
        super().__init__(reason)
        self.report, self.status, self.reason, self.deviation = report, status, reason, deviation


class _CellRobot:
    """The interpreter's robot on a :class:`CellDriver`: moves, the gripper's outputs as grips, waits."""

    def __init__(self, driver: CellDriver, config: ExecutorConfig, checker: _Checker) -> None:
        self.driver, self.config, self.checker = driver, config, checker

    def move_linear(self, target: Pose, speed_m_s: float | None, duration_s: float | None) -> None:
        speed = speed_m_s or self.config.speed_m_s
        if duration_s:
            here = self.driver.observe().poses[self.driver.header.gripper.name]
            speed = max(here.distance_to(target) / duration_s, 1e-3)
        self.driver.move(target, speed, self.checker.watch)

    def move_joint(self, target_deg: tuple[float, ...], speed_deg_s: float, acc_deg_s2: float) -> None:
        """The driver's joint move (``movej``), watched like every motion."""
        self.driver.move_joints(target_deg, speed_deg_s, acc_deg_s2, self.checker.watch)

    def select(self, tool: str | None, tcp: str | None) -> None:
        """Nothing: the cell's tool and TCP are those the program was generated for."""

    def read_input(self, channel: int) -> int:
        """The grasp-confirming input (``gripper.closed_input``) from the driver; any other input reads 0."""
        confirm = self.config.cell.jaws.closed_input
        if confirm is None or confirm.input != channel:
            return 0
        return confirm.level(self.driver.grasp_holds())

    def set_output(self, channel: int, value: int) -> None:
        io = self.config.cell.gripper
        if channel in (io.close_channel, io.open_channel) and value != io.level(channel, True):
            return  # switching an output off leaves the fingers where they are
        if channel in (io.close_channel, io.open_channel):
            closed = channel == io.close_channel
            self.driver.grip(closed)
            if self.checker.monitor is not None:
                self.checker.monitor.gripped(closed)

    def wait(self, seconds: float) -> None:
        self.driver.wait(seconds, self.checker.watch)


class _Checker:
    """The interpreter's call hook: maps skill calls to steps and checks their conditions."""

    def __init__(
        self,
        driver: CellDriver,
        steps: Sequence[StepBinding],
        config: ExecutorConfig,
        on_step: StepCallback | None,
        predicates: PredicateSet | None,
        disturbance: Disturbance | None = None,
        network: SemanticNetwork | None = None,
        first_step: int = 1,
    ) -> None:
        self.driver, self.steps, self.config = driver, steps, config
        self.on_step, self.predicates, self.disturbance, self.first_step = on_step, predicates, disturbance, first_step
        self.skill_names = {s.name for s in steps}
        self.done: list[StepReport] = []
        self.monitor = Monitor(driver, predicates, config.tolerance_m, network) if config.monitor else None
        self.network = self.monitor.network if self.monitor is not None else self._ground(network)
        self.watch: Watch | None = self._watch if self.monitor is not None else None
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
            self.on_step(number)
        if self.monitor is not None:
            self._before_monitored(number, step, args)  # it has just looked: nothing moved since
        failed = self._check(step, effects=False, looked=self.monitor is not None)
        if failed:
            if self.monitor is not None:
                self._deviate(number, step, self.monitor.failed("before", failed))
            self._stop(
                number,
                step.pddl(),
                Status.PRECONDITION_FAILED,
                f"step {number} {step.pddl()}: precondition {failed[0]}",
                failed,
            )
        self._current = (number, self.driver.t_s)
        if self.config.live_frames:
            objects = args[: len(step.objects)]
            live = tuple(self._live(o, a) for o, a in zip(step.objects, objects, strict=True))
            return live + tuple(_follow(frame, objects, live) for frame in args[len(step.objects) :])
        return args

    def _before_monitored(self, number: int, step: StepBinding, args: tuple[Value, ...]) -> None:
        assert self.monitor is not None
        self.monitor.step, self.monitor.step_pddl = self.first_step + number - 1, step.pddl()
        if self.disturbance is not None:
            self.disturbance.between(self.first_step + number - 1)
        predicted = {o: a.pose() for o, a in zip(step.objects, args, strict=False) if isinstance(a, Posx)}
        deviation = self.monitor.between(predicted)
        if deviation is not None:
            self._deviate(number, step, deviation)

    def after(self, name: str, line: int) -> None:
        if name not in self.skill_names or self._current is None:
            return
        number, t_start = self._current
        step = self.steps[number - 1]
        self.driver.wait(self.config.settle_s, self.watch)
        failed = self._check(step, effects=True)
        if failed:
            if self.monitor is not None:
                self._deviate(number, step, self.monitor.failed("after", failed), t_start)
            self._stop(
                number,
                step.pddl(),
                Status.EFFECT_FAILED,
                f"step {number} {step.pddl()}: effect {failed[0]}",
                failed,
                t_start,
            )
        if self.monitor is not None:
            deviation = self.monitor.collateral(step.objects)
            if deviation is not None:
                self._deviate(number, step, deviation, t_start)
            self.monitor.mark()
        self.done.append(StepReport(number, step.pddl(), Status.COMPLETED, (), t_start, self.driver.t_s))
        self._current = None

    def _watch(self) -> None:
        """A look during a motion of a monitored run: the disturbance acts, then the hold conditions are checked."""
        assert self.monitor is not None
        if self._current is None:
            return
        number, t_start = self._current
        if self.disturbance is not None:
            self.disturbance.during(self.first_step + number - 1)
        deviation = self.monitor.tick()
        if deviation is not None:
            self._deviate(number, self.steps[number - 1], deviation, t_start)

    def _deviate(self, number: int, step: StepBinding, deviation: Deviation, t_start: float | None = None) -> None:
        self._stop(number, step.pddl(), Status.DEVIATION, deviation.words, deviation.facts, t_start, deviation)

    def _ground(self, previous: SemanticNetwork | None) -> SemanticNetwork:
        start = previous if previous is not None else initial_network(self.driver.header)
        return update(start, self.driver.observe(), self.driver.header, self.predicates)

    def _check(self, step: StepBinding, effects: bool, looked: bool = False) -> tuple[FailedFact, ...]:
        """The step's preconditions (before it) or effects (after it) that the live network does not show.

        Args:
            step: The step.
            effects: Its effects, else its preconditions.
            looked: The monitor has just grounded the scene, and nothing has moved since: its network is taken.
        """
        if looked and self.monitor is not None:
            self.network = self.monitor.network
        else:
            self.network = self.monitor.look() if self.monitor is not None else self._ground(self.network)
        state = facts_of(self.network.facts)
        failed = step.grounded.unmet_effects(state) if effects else step.grounded.missing(state)
        return tuple(FailedFact(f.atom.pddl(), not f.negated, f.negated) for f in failed)

    def _live(self, obj: str, given: Value) -> Value:
        pose = self.driver.observe().poses.get(obj) or self.driver.header.fixed_poses.get(obj)
        return given if pose is None else Posx(posx_from_pose(pose))

    def _stop(
        self,
        number: int,
        step: str,
        status: Status,
        reason: str,
        failed: tuple[FailedFact, ...] = (),
        t_start: float | None = None,
        deviation: Deviation | None = None,
    ) -> None:
        t = self.driver.t_s
        report = StepReport(number, step, status, failed, t if t_start is None else t_start, t)
        raise _StopError(report, status, reason, deviation)


def _follow(frame: Value, given: tuple[Value, ...], live: tuple[Value, ...]) -> Value:
    """A frame argument moved with the object it was computed from (the one at its x, y and orientation).

    The program computes each frame from its object's pose, moved only along z (:mod:`onedemo.codegen.contact`);
    a closed-loop run that passes the objects' live poses moves the frame by the same correction.
    """
    if not isinstance(frame, Posx):
        return frame
    at = frame.pose()
    for object_given, object_live in zip(given, live, strict=True):
        if isinstance(object_given, Posx) and isinstance(object_live, Posx):
            pose = object_given.pose()
            same_xy = abs(pose.position[0] - at.position[0]) < 1e-6 and abs(pose.position[1] - at.position[1]) < 1e-6
            if same_xy and pose.angle_to(at) < 1e-6:
                return Posx(posx_from_pose(object_live.pose() @ pose.inverse() @ at))
    return frame


def execute(
    driver: CellDriver,
    program: Program | str,
    steps: Sequence[StepBinding],
    config: ExecutorConfig | None = None,
    on_step: StepCallback | None = None,
    predicates: PredicateSet | None = None,
    disturbance: Disturbance | None = None,
    network: SemanticNetwork | None = None,
    first_step: int = 1,
) -> ExecutionReport:
    """Runs a DRL program in the cell, checking each step's preconditions before it and its effects after it.

    Args:
        driver: The cell, in the program's initial state (:func:`onedemo.sim.executor.execute` runs the MuJoCo one).
        program: The DRL text or an already checked program.
        steps: The plan steps, one per skill call of the program, in order.
        config: How to drive the cell (``monitor`` for a monitored run).
        on_step: Called before each step is checked, e.g. to move an object by hand (given the step's number).
        predicates: The predicate set; the defaults when omitted.
        disturbance: What acts on the cell during a monitored run (given the step's number).
        network: The live network to continue from (hysteresis), e.g. the last one of an earlier program.
        first_step: The number the disturbance knows this program's first step by.

    Returns:
        The report; a failed check or a deviation is an outcome, not an exception.

    Raises:
        ProgramError: The program is outside the DRL subset, misuses a built-in or exceeds a bound of the cell
            (naming the line); a dry run finds it before anything moves.
    """
    config = config or ExecutorConfig()
    gripper = driver.header.gripper.name
    checked = program if isinstance(program, Program) else parse_program(program)
    bounds = Bounds(config.cell, config.speed_m_s)
    dry_run(checked, bounds, driver.observe().poses[gripper])
    checker = _Checker(driver, steps, config, on_step, predicates, disturbance, network, first_step)
    t0_wall, t0_sim = time.perf_counter(), driver.t_s
    status, reason = Status.COMPLETED, "the step ran" if len(steps) == 1 else f"all {len(steps)} steps ran"
    reason += " and every check passed"
    reports = checker.done
    failed_step: int | None = None
    deviation: Deviation | None = None
    halt: Stop | None = None
    stop_line: int | None = None
    interpreter = Interpreter(
        checked, _CellRobot(driver, config, checker), checker, bounds, driver.observe().poses[gripper]
    )
    try:
        interpreter.run()
        if len(checker.done) < len(steps):
            missing = steps[len(checker.done)]
            status, failed_step = Status.MISMATCH, len(checker.done) + 1
            reason = f"step {failed_step} {missing.pddl()}: the program ended before calling it"
    except ProgramHaltError as exited:
        number = len(checker.done) + 1
        name = steps[number - 1].pddl() if number <= len(steps) else "(after the last step)"
        status, failed_step = Status.HALTED, number
        reason = f"step {number} {name}: line {exited.line}: the program stopped itself: {exited.message}"
        reports = [*checker.done, StepReport(number, name, Status.HALTED, (), driver.t_s, driver.t_s)]
    except _StopError as stop:
        status, reason, failed_step, deviation = stop.status, stop.reason, stop.report.index, stop.deviation
        reports = [*checker.done, stop.report]
        if checker.monitor is not None:
            driver.wait(config.stop_settle_s)  # the arm stands still; what fell comes to rest before the look
    except ProtectiveStop as halted:
        halt, stop_line = halted.stop, interpreter.line
        number = checker._current[0] if checker._current is not None else len(checker.done) + 1
        step = steps[number - 1].pddl() if number <= len(steps) else "(after the last step)"
        status, failed_step = Status.STOPPED, number
        reason = f"step {number} {step}: protective stop at line {stop_line} ({halt.kind}): {halt.words}"
        t = driver.t_s
        start = checker._current[1] if checker._current is not None else t
        reports = [*checker.done, StepReport(number, step, Status.STOPPED, (), start, t)]
        driver.wait(config.stop_settle_s)  # the arm stands where it stopped; what it let go comes to rest
    network = checker.monitor.look() if checker.monitor is not None else checker._ground(checker.network)
    return ExecutionReport(
        status,
        reason,
        tuple(reports),
        failed_step,
        driver.t_s - t0_sim,
        time.perf_counter() - t0_wall,
        Scene("final", driver.header, driver.observe()),
        network,
        deviation,
        halt,
        stop_line,
    )
