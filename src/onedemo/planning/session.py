"""Planning with taught skills from two scenes: the whole of ``onedemo plan`` as a library function.

:func:`build_task` assembles the domain (skills merged up to parameter renaming,
:mod:`onedemo.planning.assembly`; a skill without effects, which no plan needs and Fast Downward refuses, is left
out), declares the init scene's classes as types, grounds the init scene and
the goal scene with :func:`onedemo.scene.files.scene_network` and conjoins the goal facts given as PDDL.
:func:`plan_task` runs a registered planner, validates a found plan with unified-planning against the very
text it will emit, and when there is no plan diagnoses why by relaxed reachability. A goal that holds
already is solved by the empty plan without calling a planner. :func:`plan_scenes` does both.

What planning answers, data whatever the outcome: :func:`plan_task` a :class:`PlanAnswer` (the planner's
:class:`~onedemo.planning.task.SearchResult`, the validation of its plan or the diagnosis of its absence, and
from them the ``status`` and ``reason`` every caller reports), :func:`plan_scenes` a :class:`PlanReport`: the
same answer with what it was planned from (the task, the assembled skills, the grounded init scene), which the
plan folder, the command line, the campaign, the recovery and the pendant all take. How to plan is one
:class:`~onedemo.planning.options.PlanOptions`.

Which search: asked for neither an optimal nor a satisficing plan (``optimal=None``, the default), the planner
first searches for a shortest plan (A* with LM-cut) within :data:`OPTIMAL_BUDGET_S`, or half the time limit when
that is shorter. On the small tasks of a taught cell it costs next to nothing beyond starting the planner (a
three-cube tower: about 1.5 s either way, most of it Fast Downward's start), and the robot then makes no move it
need not make. When the budget runs out, the rest of the time limit goes to the satisficing search
(``lama-first`` for Fast Downward) and the result carries a note saying its plan may be longer than needed. A
task the optimal search proves unsolvable is unsolvable: there is no second search. ``optimal=True`` or
``False`` runs that one search with the whole time limit.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from onedemo.errors import GoalError
from onedemo.planning.assembly import Assembly, assemble
from onedemo.planning.diagnose import Diagnosis, diagnose
from onedemo.planning.goal import parse_goal_facts
from onedemo.planning.goal_check import impossible_goal
from onedemo.planning.grounding import holds
from onedemo.planning.options import PlanOptions
from onedemo.planning.pddl import Domain, domain_from_skills
from onedemo.planning.planners import get_planner
from onedemo.planning.problem import Fact, build_problem, goal_from_network
from onedemo.planning.task import PlanningTask, PlanStatus, SearchResult, make_task
from onedemo.planning.validate import ValidationReport, replay_plan, validate_plan
from onedemo.scene.files import Scene, scene_network
from onedemo.scene.network import SemanticNetwork
from onedemo.scene.predicates import PredicateSet, default_predicates
from onedemo.skill.model import Skill

OPTIMAL_BUDGET_S = 10.0
"""How long the default search looks for a shortest plan before it settles for the first plan it finds."""


@dataclass(frozen=True)
class PlanAnswer:
    """What planning a task answered: the search, the validation of its plan, or the diagnosis of its absence.

    Attributes:
        result: The planner's search (its status, steps, log and time).
        validation: The validator's verdict on a found plan (``None`` when there is no plan).
        diagnosis: Why there is no plan (``None`` when there is one).
    """

    result: SearchResult
    validation: ValidationReport | None
    diagnosis: Diagnosis | None

    @property
    def is_solved(self) -> bool:
        """A plan was found and it validates."""
        return self.result.status == PlanStatus.SOLVED and self.validation is not None and self.validation.is_valid

    @property
    def status(self) -> str:
        """``solved``, ``unsolvable``, ``timeout``, ``invalid_goal``, ``unreachable`` or ``error``, as the API says."""
        if self.is_solved:
            return "solved"
        if self.result.status == PlanStatus.SOLVED:
            return "error"
        if self.result.status == PlanStatus.UNSOLVABLE_PROVEN:
            return "unsolvable"
        return str(self.result.status.value)

    @property
    def reason(self) -> str:
        """Why there is no (valid) plan, in words; empty when solved."""
        if self.is_solved:
            return ""
        if self.result.status == PlanStatus.SOLVED and self.validation is not None:
            return f"the planner's plan failed validation: {self.validation.reason}"
        parts = [self.result.reason] if self.result.reason else []
        if self.diagnosis is not None:
            parts.append(self.diagnosis.reason)
        return "; ".join(parts) or self.result.status.value


@dataclass(frozen=True)
class PlanReport(PlanAnswer):
    """A plan request's answer with what it was planned from: what the plan folder and every caller take.

    Attributes:
        task: The domain and problem, models and text.
        assembly: The assembled skills (merged, with subsumption notes).
        init: The grounded init scene.
    """

    task: PlanningTask
    assembly: Assembly
    init: SemanticNetwork

    @classmethod
    def of(cls, answer: PlanAnswer, task: PlanningTask, assembly: Assembly, init: SemanticNetwork) -> PlanReport:
        """The report of ``answer`` to ``task``, planned with ``assembly``'s skills from ``init``."""
        return cls(answer.result, answer.validation, answer.diagnosis, task, assembly, init)


def assembled_domain(assembly: Assembly, init: SemanticNetwork, predicates: PredicateSet) -> Domain:
    """The domain of the assembled skills, declaring every class of the init scene as a type."""
    return domain_from_skills(assembly.skills, predicates, classes=sorted({n.cls for n in init.nodes.values()}))


def task_between(
    domain: Domain, init: SemanticNetwork, goal: SemanticNetwork, goal_source: str, include_all: bool = False
) -> PlanningTask:
    """The task of reaching the grounded ``goal`` scene from the grounded ``init`` one in ``domain``.

    Raises:
        GoalError: The goal names objects the init scene does not have.
    """
    facts = goal_from_network(goal, init, domain, include_all, goal_source)
    return make_task(domain, build_problem(domain, init, facts))


def build_task(
    skills: Sequence[Skill],
    init: Scene,
    goal: Scene | None = None,
    goal_facts: str | None = None,
    include_all: bool = False,
    predicates: PredicateSet | None = None,
) -> tuple[PlanningTask, Assembly, SemanticNetwork]:
    """The planning task of reaching ``goal`` (a scene, PDDL facts, or both) from ``init``.

    Raises:
        GoalError: No goal is given, or the goal names unknown objects or predicates.
    """
    predicates = predicates or default_predicates()
    assembly = assemble([s for s in skills if s.effects])  # a skill that changes nothing plans nothing: left out
    init_network = scene_network(init, predicates)
    domain = assembled_domain(assembly, init_network, predicates)
    if goal is None and goal_facts is None:
        raise GoalError("--goal", 0, "expected a goal scene or goal facts, found neither")
    facts: list[Fact] = []
    if goal is not None:
        facts += goal_from_network(scene_network(goal, predicates), init_network, domain, include_all, goal.source)
    problem = build_problem(domain, init_network, facts)
    if goal_facts is not None:
        facts += parse_goal_facts(goal_facts, domain, problem.object_types)
        problem = build_problem(domain, init_network, facts)
    return make_task(domain, problem), assembly, init_network


def plan_task(task: PlanningTask, options: PlanOptions = PlanOptions()) -> PlanAnswer:
    """Plans, validates a found plan, diagnoses a missing one.

    Args:
        task: The task.
        options: The planner, the search (``optimal``: see :func:`search`), the time limit and the validator
            (``unified-planning``: the emitted text, read back; ``replay``: onedemo's own semantics).
    """
    state = frozenset(task.problem.init)
    if all(holds(state, g) for g in task.problem.goal):
        result = SearchResult(PlanStatus.SOLVED, (), options.planner, "the goal holds already", optimal=True)
    else:
        result = search(task, options.planner, options.timeout_s, options.optimal)
    if result.status == PlanStatus.SOLVED:
        if options.validator == "replay":
            return PlanAnswer(result, replay_plan(task.domain, task.problem, result.steps), None)
        return PlanAnswer(result, validate_plan(task.domain_pddl, task.problem_pddl, result.steps), None)
    diagnosis: Diagnosis | None = diagnose(task.domain, task.problem)
    if result.status != PlanStatus.UNSOLVABLE_PROVEN and diagnosis is not None and not diagnosis.unreachable:
        diagnosis = None  # nothing proven out of reach: do not call a timeout or a crash a conflict
    if result.status == PlanStatus.TIMEOUT:
        result = replace(
            result,
            reason=f"no plan found within the time limit of {options.timeout_s:g} s; the task was not proven "
            "impossible (give the planner more time with --timeout-s)",
        )
    return PlanAnswer(result, None, diagnosis)


def search(task: PlanningTask, planner: str, timeout_s: float, optimal: bool | None) -> SearchResult:
    """One planner's result for ``task``: the search asked for, or the shortest plan when it is cheap.

    With ``optimal=None`` the optimal search gets :data:`OPTIMAL_BUDGET_S` (at most half of ``timeout_s``); when
    it runs out, the satisficing search gets the rest, and its result says so in ``note``.
    """
    engine = get_planner(planner)
    if optimal is not None:
        return replace(engine.solve(task, timeout_s, optimal), optimal=optimal)
    budget_s = min(OPTIMAL_BUDGET_S, timeout_s / 2)
    first = engine.solve(task, budget_s, True)
    if first.status != PlanStatus.TIMEOUT:
        return replace(first, optimal=True)
    second = engine.solve(task, max(timeout_s - first.time_s, budget_s), False)
    note = (
        f"the search for a shortest plan ran out of its {budget_s:g} s budget, so this is the first plan a "
        "satisficing search found: it may have more steps than needed"
    )
    return replace(second, log=first.log + second.log, time_s=first.time_s + second.time_s, note=note)


def plan_scenes(
    skills: Sequence[Skill],
    init: Scene,
    goal: Scene | None = None,
    goal_facts: str | None = None,
    options: PlanOptions = PlanOptions(),
    include_all: bool = False,
    predicates: PredicateSet | None = None,
) -> PlanReport:
    """From a library's skills and two scenes to a validated plan, or the reason there is none.

    A goal that can never hold (:func:`onedemo.planning.goal_check.impossible_goal`) is answered before any
    planner runs, with status ``invalid_goal``. ``options`` are as for :func:`plan_task` (by default the shortest
    plan when its search ends within :data:`OPTIMAL_BUDGET_S`).
    """
    task, assembly, init_network = build_task(skills, init, goal, goal_facts, include_all, predicates)
    words = (predicates or default_predicates()).words()
    impossible = impossible_goal(task, words)
    if impossible is not None:
        refused = PlanAnswer(SearchResult(PlanStatus.INVALID_GOAL, (), options.planner, impossible), None, None)
        return PlanReport.of(refused, task, assembly, init_network)
    return PlanReport.of(plan_task(task, options), task, assembly, init_network)
