"""What the validation campaign measures: its variants, one outcome per (domain, problem), and the whole result.

A :class:`Variant` is one way of learning skills from the same logs (the paper's method, the split, the
ablations of the paper's Table 2). An :class:`Outcome` records what happened to one problem posed to one
volunteer's domain: planned, valid in the reference model, executed open and closed loop, and why not.
:class:`CampaignResult` gathers everything the report is made of. These records are frozen data: the campaign of
:mod:`onedemo.app.campaign` builds each outcome once, :mod:`onedemo.study.report_data` reads them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TypedDict

from onedemo.frozen import FrozenMap
from onedemo.planning.options import PlanOptions
from onedemo.scene.predicates import PredicateSet, default_predicates
from onedemo.skill.conditions import DEFAULT, PAPER, Method
from onedemo.skill.model import Skill
from onedemo.study.volunteers import Volunteer


@dataclass(frozen=True)
class Variant:
    """One way of learning skills from the same logs."""

    name: str
    words: str
    method: Method = PAPER
    split: bool = False
    hysteresis: bool = True
    closed_loop: bool = False


VARIANTS = (
    Variant(
        "default",
        "onedemo's default: the paper's rules, the gripper always a node of interest, a pick-and-place stored "
        "piecewise, further demonstrations refining a skill",
        DEFAULT,
        closed_loop=True,
    ),
    Variant(
        "paper",
        "the paper's method: effects Π+ and Π−, preconditions Π− ∪ ε_NoI(Π=), the Fig. 5 tree",
        closed_loop=True,
    ),
    Variant(
        "split", "the paper's method, non-atomic segments split at the gripper events", split=True, closed_loop=True
    ),
    Variant("effects_plus_only", "effects from Π+ only (Alexandrova et al.)", Method(effects="plus_only")),
    Variant("pre_minus_only", "preconditions from Π− only (Liang et al.)", Method(preconditions="minus_only")),
    Variant("pre_all", "preconditions from all of Π_k", Method(preconditions="all")),
    Variant("frame_nearest", "frame = nearest object within 0.4 m, else the world (PR2 PbD)", Method(frame="nearest")),
    Variant("no_hysteresis", "no hysteresis: exit thresholds equal to enter thresholds", hysteresis=False),
)
QUICK_VARIANTS = ("default", "paper", "split", "frame_nearest")
STUDY_PLANNER = "fast-downward-driver"
"""Fast Downward by its own driver: the campaign's 1000+ small tasks would spend most of their time in
unified-planning's PDDL reader otherwise (every found plan is still validated by unified-planning)."""
STUDY_PLANNING = PlanOptions(STUDY_PLANNER, optimal=True, validator="replay")
"""How the campaign plans: optimal plans by :data:`STUDY_PLANNER`, each replayed in onedemo's semantics (and checked
in the reference model later)."""


@dataclass(frozen=True)
class Demonstration:
    """What one volunteer did: the log and the total time of the demonstrated segments."""

    volunteer: Volunteer
    log: str
    duration_s: float


class OutcomeJson(TypedDict):
    """An :class:`Outcome` as JSON (a failure of ``report.json``)."""

    variant: str
    volunteer: int
    init: int
    goal: int
    planned: bool
    valid: bool
    executed: bool
    steps: int
    move_steps: int
    reason: str
    missing: list[str]
    failed_step: int | None
    plan: list[str]
    executed_closed_loop: bool | None
    closed_loop_reason: str


@dataclass(frozen=True)
class Outcome:
    """One (domain, problem) pair of one variant.

    Attributes:
        variant: The variant's name.
        volunteer: The index of the volunteer who taught the domain.
        init: The number of the init arrangement (from 1).
        goal: The number of the goal arrangement (from 1).
        planned: A valid plan was found.
        valid: The reference model accepts the plan.
        executed: The program reached the goal in physics, open loop.
        steps: The plan's length.
        move_steps: Its steps that are non-atomic moves.
        reason: Why the problem failed (empty when it did not).
        missing: The diagnosed missing skills, when there is no plan.
        failed_step: The step at which execution failed open loop.
        plan: The plan's steps in PDDL.
        executed_closed_loop: The program reached the goal closed loop (``None`` when not measured).
        closed_loop_reason: Why it did not.
    """

    variant: str
    volunteer: int
    init: int
    goal: int
    planned: bool = False
    valid: bool = False
    executed: bool = False
    steps: int = 0
    move_steps: int = 0
    reason: str = ""
    missing: tuple[str, ...] = ()
    failed_step: int | None = None
    plan: tuple[str, ...] = ()
    executed_closed_loop: bool | None = None
    closed_loop_reason: str = ""

    def to_json(self) -> OutcomeJson:
        """The outcome as JSON."""
        return {
            "variant": self.variant,
            "volunteer": self.volunteer,
            "init": self.init,
            "goal": self.goal,
            "planned": self.planned,
            "valid": self.valid,
            "executed": self.executed,
            "steps": self.steps,
            "move_steps": self.move_steps,
            "reason": self.reason,
            "missing": list(self.missing),
            "failed_step": self.failed_step,
            "plan": list(self.plan),
            "executed_closed_loop": self.executed_closed_loop,
            "closed_loop_reason": self.closed_loop_reason,
        }


@dataclass(frozen=True)
class FaultOutcome:
    """One run of a valid plan of the default method with one seeded fault (``onedemo study --faults``).

    Attributes:
        kind: The fault's kind (``slip``, ``nudge``, ``move``, ``topple``).
        seed: The fault's seed.
        planned_steps: The plan's length.
        injected: The fault fired (the scene offered a chance: a tower to topple, a grasp to slip).
        reached: ``final.json`` says the goal was reached.
        false_success: It says so, but the final scene grounded afresh does not satisfy the goal.
        executed_steps: Steps that ran through every check, over every program of the run.
        replanned_steps: Steps of the replans.
        over_optimal: Steps run from the first deviation on beyond an optimal plan from the scene observed there
            (``None`` unless the goal was reached after a replan).
        recoveries: Deviations seen.
        no_plan: The run stopped because no plan exists from the observed scene (a person must act).
        detected: The fault kind the first deviation's facts showed.
        recovery_sim_s: Simulated time from the first deviation to the end of the run.
        replan_wall_s: Wall time spent grounding, replanning and regenerating (not in the report: not a seed's).
        reason: Why the goal was not reached.
        injected_step: The step at which the fault fired.
    """

    kind: str
    seed: int
    planned_steps: int
    injected: bool = False
    reached: bool = False
    false_success: bool = False
    executed_steps: int = 0
    replanned_steps: int = 0
    over_optimal: int | None = None
    recoveries: int = 0
    no_plan: bool = False
    detected: str = ""
    recovery_sim_s: float = 0.0
    replan_wall_s: float = 0.0
    reason: str = ""
    injected_step: int | None = None


@dataclass(frozen=True)
class CampaignResult:
    """Everything the report needs.

    Attributes:
        volunteers: The volunteers, in order.
        demonstrations: What each did, in the same order.
        skills: (variant name, volunteer index) → the skills the variant learned from the volunteer.
        outcomes: One per problem of each variant's domain of each volunteer, in a fixed order.
        flips: ``with_hysteresis`` and ``without_hysteresis`` → spurious flips over all logs.
        variants: The variants run.
        counts: The distinct work done (planner calls, reference checks, executions).
        seconds: Wall time per stage.
        planning: How the campaign planned (the planner, optimal or satisficing).
        faults: The faulted runs of the default method's valid plans (``--faults``; empty otherwise).
        engine: What ran the jobs (not in the report: the report is the same whatever runs them).
        retried: Stage → jobs run again after a worker died or the job raised (not in the report either).
    """

    volunteers: tuple[Volunteer, ...]
    demonstrations: tuple[Demonstration, ...]
    skills: FrozenMap[tuple[str, int], tuple[Skill, ...]]
    outcomes: tuple[Outcome, ...]
    flips: FrozenMap[str, int]
    variants: tuple[Variant, ...]
    counts: FrozenMap[str, int] = field(default_factory=FrozenMap)
    seconds: FrozenMap[str, float] = field(default_factory=FrozenMap)
    planning: PlanOptions = STUDY_PLANNING
    faults: tuple[FaultOutcome, ...] = ()
    engine: str = ""
    retried: FrozenMap[str, int] = field(default_factory=FrozenMap)


def predicates_of(variant: Variant) -> PredicateSet:
    """The predicate set a variant grounds with."""
    return default_predicates() if variant.hysteresis else default_predicates().without_hysteresis()
