"""Execution that notices and recovers: run monitored, and on a deviation replan from what the cell shows.

:func:`run_recovering` runs a program in the physics cell with the monitor of :mod:`onedemo.robot.monitor`
(``ExecutorConfig.monitor``). When the run stops at a deviation — a held object slipped, something moved
between two steps, a step's contract failed — the executor has already stopped the motion and let the cell
settle. Then, at most ``attempts`` times:

1. **Ground the current scene**: the live network the monitor kept, with hysteresis, so a cube nudged towards
   the edge of its spot still stands on it as it did.
2. **Replan to the same goal with the same library**: the library's skills assembled into a domain over this
   scene's objects, the goal literals of the plan (:func:`replan`, the planning use case of ``onedemo plan``:
   a planner of :mod:`onedemo.planning.planners`, the plan validated, a missing plan diagnosed).
3. **Regenerate the rest of the program** from the observed poses (:func:`onedemo.codegen.program.program_from_plan`
   with the transit height, the DRL text, parsed and checked again), an open gripper that holds nothing is
   opened first.
4. **Continue**: the new program runs monitored from here, its steps numbered on from the ones done.

Hysteresis keeps a cube nudged 4.5 cm on its 8 cm spot, but a fresh look at ``final.json`` would not count it
there. So a goal literal that the live network satisfies and a fresh grounding of the same scene does not is
taken up again (:func:`reseat`: a plan that makes it false — picking the cube up, unstacking what is on it —
then one to the goal), as soon as it is seen; when no taught skill can, a person is asked to push it back.

Every recovery is a :class:`Recovery`: the step (numbered across the whole run), the fault the observed facts
show, the facts, a sentence, the new plan and the time. When no plan exists from the observed scene — a cube off
every spot, or off the table, where no taught skill reaches it — the run stops safely where it is and says what
a person must do (:func:`person_must`), with the planning diagnosis in words and in PDDL. The goal counts as
reached only when the final live network satisfies every goal literal and a fresh grounding of the final
scene does too.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from enum import Enum

import numpy as np

from onedemo.app.plan import plan_program
from onedemo.codegen.cell import CellConfig
from onedemo.codegen.program import format_drl_program
from onedemo.jsonfile import JsonObject
from onedemo.planning.assembly import assemble
from onedemo.planning.grounding import apply, ground_step
from onedemo.planning.options import PlanOptions
from onedemo.planning.problem import Fact, build_problem, object_names
from onedemo.planning.session import PlanReport, assembled_domain, plan_task
from onedemo.planning.task import make_task
from onedemo.robot.contract import StepBinding, unmet_goal
from onedemo.robot.executor import ExecutionReport, ExecutorConfig, StepReport
from onedemo.robot.lowering import parse_program
from onedemo.robot.monitor import supported
from onedemo.robot.program_form import Program
from onedemo.scene.files import Scene, scene_network
from onedemo.scene.model import OBJECT
from onedemo.scene.network import SemanticNetwork, Triplet
from onedemo.scene.predicates import (
    GRIPPER_EMPTY,
    PredicateSet,
    default_predicates,
)
from onedemo.sim.cell import Cell
from onedemo.sim.executor import CellDisturbance, execute
from onedemo.skill.model import Skill

DEFAULT_ATTEMPTS = 3
REPLANNING = PlanOptions(optimal=True, timeout_s=30.0)
"""How a recovery replans by default: the default planner, optimal, 30 s per call."""
GoalLiterals = Sequence[tuple[Triplet, bool]]


@dataclass(frozen=True)
class RecoveryConfig:
    """How to recover.

    Attributes:
        attempts: Replans at most (after that the run stops).
        planning: How to replan (by default optimal plans, the fewest steps from the observed scene, within 30 s).
    """

    attempts: int = DEFAULT_ATTEMPTS
    planning: PlanOptions = REPLANNING


@dataclass(frozen=True)
class Recovery:
    """One deviation and what was done about it.

    Attributes:
        step: The step (numbered across the whole run, from 1) before, during or after which it was seen.
        fault: The fault the observed facts show (``slip``, ``nudge``, ``move``, ``topple``, ``drift``, ``deviation``).
        when: ``before``, ``during`` or ``after`` the step.
        facts: The facts that differed from what was expected, in PDDL with what was expected and found.
        words: What was seen and done, in the teacher's words.
        replanned: The new plan's steps as ``(skill, original object names)`` (empty without a plan).
        t_s: When the deviation was seen (simulated time since the run began).
        outcome: ``replanned``, ``no plan`` or ``gave up`` (no attempts left).
        recovery_s: Wall time from the deviation to the regenerated program (grounding, planning, code).
        diagnosis: Why there is no plan, in words and in PDDL (empty with a plan).
        optimal_steps: The length of a plan to the goal from the observed scene, as the planner gives it (optimal
            by default); ``None`` without one. Longer replans take up what holds only by memory first.
    """

    step: int
    fault: str
    when: str
    facts: tuple[str, ...]
    words: str
    replanned: tuple[tuple[str, tuple[str, ...]], ...]
    t_s: float
    outcome: str
    recovery_s: float
    diagnosis: tuple[str, ...] = ()
    optimal_steps: int | None = None

    def to_json(self) -> JsonObject:
        """The entry of ``final.json``'s ``recoveries``."""
        return {
            "step": self.step,
            "fault": self.fault,
            "when": self.when,
            "facts": list(self.facts),
            "words": self.words,
            "replanned": [{"skill": skill, "args": list(args)} for skill, args in self.replanned],
            "t": round(self.t_s, 3),
            "outcome": self.outcome,
            "diagnosis": list(self.diagnosis),
        }


@dataclass(frozen=True)
class RecoveringRun:
    """A monitored run with its recoveries.

    Attributes:
        execution: The whole run as one report: every step of every program, numbered on, the last status.
        recoveries: Every deviation and what was done.
        reached: The final live network satisfies every goal literal (and the last program completed).
        unmet: The goal literals it does not satisfy, in PDDL.
        person: What a person must do when the run stopped without reaching the goal (``None`` otherwise).
        planned_steps: The steps of the program the run started with.
    """

    execution: ExecutionReport
    recoveries: tuple[Recovery, ...]
    reached: bool
    unmet: tuple[str, ...]
    person: str | None
    planned_steps: int

    @property
    def executed_steps(self) -> int:
        """Steps that ran through every check, over every program."""
        return self.execution.completed


class Next(Enum):
    """What recovery does after a program stopped: the loop's vocabulary of decisions."""

    DONE = "done"  # the goal holds by a fresh look, or there is nothing to recover from
    REPLAN = "replan"  # replanned (re-seating what holds only by memory first, when it can): run the new program
    ASK_PERSON = "ask a person"  # no plan, or no attempts left: stop where it is and say what a person must do


@dataclass
class _Loop:
    """The state of one recovering run between two programs."""

    cell: Cell
    skills: Sequence[Skill]
    goal: GoalLiterals
    config: ExecutorConfig
    recovery: RecoveryConfig
    disturbance: CellDisturbance | None
    predicates: PredicateSet | None
    bindings: Sequence[StepBinding]
    current: Program | str
    t0: float
    done: list[StepReport] = field(default_factory=list)
    recoveries: list[Recovery] = field(default_factory=list)
    network: SemanticNetwork | None = None
    first: int = 1
    attempt: int = 0
    person: str | None = None
    wall: float = 0.0
    sim: float = 0.0

    def run(self) -> ExecutionReport:
        """Runs the current program monitored, from the live network, its steps numbered on."""
        config, first = self.config, self.first
        report = execute(
            self.cell, self.current, self.bindings, config, None, self.predicates, self.disturbance, self.network, first
        )
        self.wall, self.sim = self.wall + report.wall_time_s, self.sim + report.sim_time_s
        self.done += [replace(s, index=first + s.index - 1) for s in report.steps]
        self.network = report.network
        return report

    def stop(self, seen: _Seen, words: str, outcome: str, spent_s: float = 0.0, lines: tuple[str, ...] = ()) -> Next:
        """Records why the run stops here, with what a person must do."""
        self.recoveries.append(_entry(seen, seen.t_s - self.t0, words, (), outcome, spent_s, lines))
        return Next.ASK_PERSON


def run_recovering(
    cell: Cell,
    program: Program | str,
    steps: Sequence[StepBinding],
    skills: Sequence[Skill],
    goal: GoalLiterals,
    config: ExecutorConfig | None = None,
    recovery: RecoveryConfig | None = None,
    disturbance: CellDisturbance | None = None,
    predicates: PredicateSet | None = None,
) -> RecoveringRun:
    """Runs a program monitored, replanning and regenerating the rest of it after each deviation.

    The loop is a small state machine: run the program; from what it saw (:func:`_what`) decide the
    :class:`Next` thing to do (:func:`_recover`); replan and run again, or stop and ask a person.

    Args:
        cell: The cell in the program's initial state.
        program: The program (DRL text or checked).
        steps: Its plan steps.
        skills: The library's skills, to replan with (every skill, not only the plan's).
        goal: The goal literals over original names, as ``(fact, must hold)``.
        config: How to drive the cell (``monitor`` is switched on).
        recovery: How to recover.
        disturbance: What acts on the cell (seeded faults), if anything.
        predicates: The predicate set.

    Raises:
        ProgramError: The first program is outside the DRL subset or exceeds a bound of the cell.
    """
    config = replace(config or ExecutorConfig(), monitor=True)
    loop = _Loop(
        cell, skills, goal, config, recovery or RecoveryConfig(), disturbance, predicates, steps, program, cell.t_s
    )
    while True:
        report = loop.run()
        assert loop.network is not None
        unmet = unmet_goal(goal, loop.network)
        remembered = _remembered(goal, loop.network, report.final, predicates)
        if _recover(loop, report, unmet, remembered) is not Next.REPLAN:
            break
    return _summary(loop, report, unmet, remembered, len(steps))


def _recover(loop: _Loop, report: ExecutionReport, unmet: Sequence[str], remembered: GoalLiterals) -> Next:
    """Decides what to do after a program stopped, and does it (replans into ``loop``, or records the stop)."""
    if report.ok and not unmet and not remembered:
        return Next.DONE
    if report.deviation is None and not report.ok:
        return Next.DONE  # a program that disagrees with its plan: nothing to recover from
    assert loop.network is not None
    network, recovery = loop.network, loop.recovery
    started = time.perf_counter()
    seen = _what(report, loop.first, unmet, remembered, loop.cell.t_s)
    if loop.attempt >= recovery.attempts:
        loop.person = f"stopped after {loop.attempt} recoveries: {seen.words}; a person must look at the cell"
        return loop.stop(seen, loop.person, "gave up")
    loop.attempt += 1
    planned = reseat(loop.skills, network, loop.goal, remembered, loop.predicates, recovery) if remembered else None
    if planned is None and report.ok and not unmet:  # the goal holds only by memory, and stays so
        loop.person = _push_back(network, remembered)
        return loop.stop(seen, f"{seen.words}; {loop.person}", "no plan")
    direct = replan(loop.skills, network, loop.goal, loop.predicates, recovery)
    optimal = len(direct.result.steps) if direct.is_solved else None
    planned = planned or direct
    if not planned.is_solved:
        lines = tuple(planned.diagnosis.lines() if planned.diagnosis else [planned.reason])
        loop.person = person_must(network, planned)
        return loop.stop(seen, f"{seen.words}; {loop.person}", "no plan", time.perf_counter() - started, lines)
    if _release_if_empty(loop.cell, network, loop.config.settle_s):
        network = loop.network = loop.cell.network(network, loop.predicates)
    loop.current, bindings = regenerate(planned, network, loop.config.cell)
    loop.bindings, loop.first = bindings, loop.first + report.completed
    told = " ".join(s.pddl() for s in bindings) or "nothing: the goal holds"
    words = f"{seen.words}; replanned from the observed scene: {told}"
    replanned = tuple((s.name, s.objects) for s in bindings)
    spent = time.perf_counter() - started
    loop.recoveries.append(
        _entry(seen, seen.t_s - loop.t0, words, replanned, "replanned", spent, optimal_steps=optimal)
    )
    return Next.REPLAN


def _summary(
    loop: _Loop, last: ExecutionReport, unmet: tuple[str, ...], remembered: GoalLiterals, planned_steps: int
) -> RecoveringRun:
    """The whole run as one report: every step numbered on, the last status, whether the goal was reached."""
    recoveries = loop.recoveries
    told = f"{len(recoveries)} recover{'y' if len(recoveries) == 1 else 'ies'}, then " if recoveries else ""
    first = loop.first
    whole = ExecutionReport(
        last.status,
        told + last.reason,
        tuple(loop.done),
        None if last.failed_step is None else first + last.failed_step - 1,
        loop.sim,
        loop.wall,
        last.final,
        last.network,
        last.deviation,
    )
    if not (last.ok and not unmet):  # the loop left unmet and remembered for the last program's network
        remembered = ()
    reached = last.ok and not unmet and not remembered
    unmet += tuple(f"{fact} (only by memory)" for fact, _ in remembered)
    person = loop.person
    if not reached and person is None:
        person = f"the run ended without the goal: {last.reason}; a person must look at the cell"
    return RecoveringRun(whole, tuple(recoveries), reached, unmet, None if reached else person, planned_steps)


def reseat(
    skills: Sequence[Skill],
    network: SemanticNetwork,
    goal: GoalLiterals,
    remembered: GoalLiterals,
    predicates: PredicateSet | None = None,
    recovery: RecoveryConfig | None = None,
) -> PlanReport | None:
    """A plan that takes up again what holds only by memory and puts it back: undo those facts, then the goal.

    A cube nudged 4.5 cm still stands on its 8 cm spot by hysteresis, but a fresh look at the scene would not
    count it there. The first plan makes those goal facts false (it picks the cube up, unstacking what is on
    it), the second reaches the goal from the state that leaves; both are optimal when asked for. ``None``
    when either has no plan.
    """
    recovery = recovery or RecoveryConfig()
    undo = [(fact, not value) for fact, value in remembered]
    holding = [(f, v) for f, v in goal if (f, v) not in remembered and (f in network.facts) == v]
    for first_goal in (undo + holding, undo):  # keep what already holds, if the undoing can
        planned = _then(skills, network, goal, first_goal, predicates, recovery)
        if planned is not None:
            return planned
    return None


def _then(
    skills: Sequence[Skill],
    network: SemanticNetwork,
    goal: GoalLiterals,
    first_goal: GoalLiterals,
    predicates: PredicateSet | None,
    recovery: RecoveryConfig,
) -> PlanReport | None:
    """A plan to ``first_goal``, then one from where it leaves to ``goal``, as one plan (``None`` without)."""
    first = replan(skills, network, first_goal, predicates, recovery)
    if not first.is_solved:
        return None
    task = first.task
    state = frozenset(task.problem.init)
    for step in first.result.steps:
        state = apply(state, ground_step(task.domain.action(step.skill), step.args))
    names = object_names(network, task.domain)
    facts = tuple(
        sorted(
            Fact(t.label, tuple(names[n] for n in t.nodes), not value)
            for t, value in goal
            if t.label in task.domain.predicates
        )
    )
    problem = replace(task.problem, name="recovery", init=tuple(sorted(state)), goal=facts)
    second = make_task(task.domain, problem)
    then = plan_task(second, recovery.planning)
    if not then.is_solved:
        return None
    whole = replace(then.result, steps=(*first.result.steps, *then.result.steps))
    return PlanReport.of(replace(then, result=whole), second, first.assembly, network)


def replan(
    skills: Sequence[Skill],
    network: SemanticNetwork,
    goal: GoalLiterals,
    predicates: PredicateSet | None = None,
    recovery: RecoveryConfig | None = None,
) -> PlanReport:
    """Plans from a grounded scene to the goal literals with the library's skills (validated, or diagnosed)."""
    recovery = recovery or RecoveryConfig()
    predicates = predicates or default_predicates()
    assembly = assemble(skills)
    domain = assembled_domain(assembly, network, predicates)
    names = object_names(network, domain)
    facts = [
        Fact(t.label, tuple(names[n] for n in t.nodes), not value) for t, value in goal if t.label in domain.predicates
    ]
    task = make_task(domain, build_problem(domain, network, facts, "recovery"))
    return PlanReport.of(plan_task(task, recovery.planning), task, assembly, network)


def regenerate(planned: PlanReport, network: SemanticNetwork, cell: CellConfig) -> tuple[Program, list[StepBinding]]:
    """The rest of the program from the observed poses: DRL text checked by the parser, and its steps' contracts."""
    steps = planned.result.steps
    text = format_drl_program(plan_program(planned, network, cell))
    bindings = [StepBinding(planned.task.domain.action(s.skill), s.original_args) for s in steps]
    return parse_program(text, "<recovery>"), bindings


def person_must(network: SemanticNetwork, planned: PlanReport) -> str:
    """What a person must do when no plan exists: the objects no skill can reach, else the diagnosis."""
    stranded = []
    for name, node in sorted(network.nodes.items()):
        if node.kind != OBJECT or name not in network.poses or supported(network, name):
            continue
        x, y, z = network.poses[name].position
        where = "fell off the table" if z < network.table_z else "stands on no spot and on no other object"
        stranded.append(f"'{name}' {where} (at {x:.2f}, {y:.2f}, {z:.2f} m)")
    reason = planned.diagnosis.reason if planned.diagnosis is not None else planned.reason
    if stranded:
        return (
            "no plan from the observed scene: "
            + "; ".join(stranded)
            + ", where no taught skill can pick it up: a person must put it on a free spot, then run again"
            + f" (diagnosis: {reason})"
        )
    return f"no plan from the observed scene: {reason}; a person must arrange the cell so that the taught skills apply"


@dataclass(frozen=True)
class _Seen:
    step: int
    fault: str
    when: str
    words: str
    facts: tuple[str, ...]
    t_s: float


def _what(report: ExecutionReport, first: int, unmet: Sequence[str], remembered: GoalLiterals, now_s: float) -> _Seen:
    """The step (numbered on), fault kind, when, sentence, facts and time of what stopped a program."""
    deviation = report.deviation
    if deviation is None and remembered:  # the goal holds, but only because it held before
        step = first + max(0, len(report.steps) - 1)
        facts = tuple(f"{fact} holds only by memory: a fresh look does not see it" for fact, _ in remembered)
        words = (
            "the program ended and the goal holds only by memory (hysteresis): "
            + " ".join(str(fact) for fact, _ in remembered)
            + " would not be seen in a fresh look at the scene; taking it up and putting it back"
        )
        return _Seen(step, "drift", "after", words, facts, now_s)
    if deviation is None:  # the program completed but the goal does not hold
        step = first + max(0, len(report.steps) - 1)
        words = "the program ended but the goal does not hold: " + " ".join(unmet)
        return _Seen(step, "deviation", "after", words, tuple(f"{u} expected true, found false" for u in unmet), now_s)
    facts = tuple(str(f) for f in deviation.facts) + tuple(str(d) for d in deviation.displaced)
    return _Seen(deviation.step, deviation.kind, deviation.when, deviation.words, facts, deviation.t_s)


def _entry(
    seen: _Seen,
    t_s: float,
    words: str,
    replanned: tuple[tuple[str, tuple[str, ...]], ...],
    outcome: str,
    recovery_s: float,
    diagnosis: tuple[str, ...] = (),
    optimal_steps: int | None = None,
) -> Recovery:
    return Recovery(
        seen.step,
        seen.fault,
        seen.when,
        seen.facts,
        words,
        replanned,
        t_s,
        outcome,
        recovery_s,
        diagnosis,
        optimal_steps,
    )


def _push_back(network: SemanticNetwork, remembered: GoalLiterals) -> str:
    """What a person must do about goal facts that hold only by memory: push each object back onto its support."""
    told = []
    for fact, _ in remembered:
        obj, support = fact.nodes[0], fact.nodes[-1]
        if obj in network.poses and support in network.poses:
            offset = np.subtract(network.poses[obj].position[:2], network.poses[support].position[:2])
            told.append(f"'{obj}' is {100 * float(np.hypot(*offset)):.1f} cm from the centre of '{support}'")
    where = "; ".join(told) or " ".join(str(fact) for fact, _ in remembered)
    return (
        f"the goal holds only by memory ({where}) and no taught skill can take it up and put it back: "
        "a person must push it back onto the centre of its support"
    )


def _remembered(
    goal: GoalLiterals, network: SemanticNetwork, final: Scene, predicates: PredicateSet | None
) -> tuple[tuple[Triplet, bool], ...]:
    """The goal literals the live network satisfies but a fresh grounding of the scene does not."""
    fresh = scene_network(final, predicates)
    return tuple(
        (fact, value) for fact, value in goal if (fact in network.facts) == value and (fact in fresh.facts) != value
    )


def _release_if_empty(cell: Cell, network: SemanticNetwork, settle_s: float) -> bool:
    """Opens a closed gripper that holds nothing before the new program (its skills start open): whether it did."""
    if not (network.gripper_closed and network.holds(GRIPPER_EMPTY, cell.header.gripper.name)):
        return False
    cell.open_gripper()
    cell.wait(settle_s)
    return True
