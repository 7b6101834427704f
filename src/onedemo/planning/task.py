"""A planning task: the domain and problem models with their PDDL text, and what planning it ends in.

A :class:`PlanningTask` is what every planner receives: the models (for planners that compile the task
first) and the exact PDDL text that is written to the output folder and validated. A :class:`SearchResult`
is what one planner search returns: a :class:`PlanStatus` — solved, proven unsolvable, timeout or error (or a
goal proven impossible before any planner ran, or a valid plan whose program the arm cannot run:
``unreachable``) — with the plan's steps over PDDL names, a reason in words, the planner's log and the time it
took. Outcomes are data: a planner never raises for "no plan". A search is not yet an answer: the answer to a
plan request, its plan validated or its absence diagnosed, is :class:`onedemo.planning.session.PlanAnswer`.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from onedemo.names import original_name
from onedemo.planning.pddl import Domain, format_domain_model
from onedemo.planning.problem import Problem, format_problem


class PlanStatus(enum.Enum):
    """How a planner call ended."""

    SOLVED = "solved"
    UNSOLVABLE_PROVEN = "unsolvable_proven"
    TIMEOUT = "timeout"
    INVALID_GOAL = "invalid_goal"
    UNREACHABLE = "unreachable"
    ERROR = "error"


@dataclass(frozen=True)
class Step:
    """One plan step: a skill applied to objects given by their PDDL names."""

    skill: str
    args: tuple[str, ...]

    def pddl(self) -> str:
        """The step in PDDL form, ``(skill obj1 obj2 …)``."""
        return "(" + " ".join((self.skill, *self.args)) + ")"

    @property
    def original_args(self) -> tuple[str, ...]:
        """The arguments by their original names."""
        return tuple(original_name(a) for a in self.args)


@dataclass(frozen=True)
class SearchResult:
    """What one planner search returned.

    Attributes:
        status: How the call ended.
        steps: The plan (empty unless solved).
        planner: The planner's registry name.
        reason: Why, in words (empty for a plain success).
        log: The planner's output.
        time_s: Wall-clock time of the call in seconds.
        optimal: The plan came from an optimal search (it has the fewest steps any plan can have).
        note: What the reader should know about how the plan was found (empty when nothing).
    """

    status: PlanStatus
    steps: tuple[Step, ...]
    planner: str
    reason: str = ""
    log: str = ""
    time_s: float = 0.0
    optimal: bool = False
    note: str = ""


@dataclass(frozen=True)
class PlanningTask:
    """A domain and a problem, as models and as the PDDL text planners and validators read."""

    domain: Domain
    problem: Problem
    domain_pddl: str
    problem_pddl: str


def make_task(domain: Domain, problem: Problem) -> PlanningTask:
    """The task with its PDDL text rendered."""
    return PlanningTask(domain, problem, format_domain_model(domain), format_problem(problem))
