"""The planner registry: statuses (solved, proven unsolvable, timeout), STRIPS compilation, validation."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pddl
import pytest

from onedemo.frozen import FrozenMap
from onedemo.planning.pddl import Action, Domain
from onedemo.planning.planners import PLANNERS, get_planner
from onedemo.planning.planners.strips import compile_strips
from onedemo.planning.problem import Fact, Problem
from onedemo.planning.task import PlanStatus, Step, make_task
from onedemo.planning.validate import validate_plan
from onedemo.skill.model import Literal

DOMAIN = Domain(
    "switches",
    FrozenMap({"item": "object", "lamp": "item"}),
    FrozenMap({"on": ("item",), "linked": ("item", "item")}),
    (
        Action("switch_on", (("a", "lamp"),), (Literal("on", ("a",), True),), (), (Literal("on", ("a",)),)),
        Action(
            "swap",
            (("a", "lamp"), ("b", "lamp")),
            (Literal("on", ("a",)), Literal("on", ("b",), True), Literal("linked", ("a", "b"))),
            (("a", "b"),),
            (Literal("on", ("b",)), Literal("on", ("a",), True)),
        ),
    ),
)
PROBLEM = Problem(
    "p",
    "switches",
    (("l1", "lamp"), ("l2", "lamp")),
    (Fact("linked", ("l1", "l2")), Fact("on", ("l1",))),
    (Fact("on", ("l1",), True), Fact("on", ("l2",))),
)


def test_the_registry_offers_fast_downward_its_driver_and_pyperplan() -> None:
    assert sorted(PLANNERS) == ["fast-downward", "fast-downward-driver", "pyperplan"]


@pytest.mark.parametrize("planner", sorted(PLANNERS))
@pytest.mark.parametrize("optimal", [False, True])
def test_negative_preconditions_goals_and_inequalities_are_planned(planner: str, optimal: bool) -> None:
    task = make_task(DOMAIN, PROBLEM)
    result = get_planner(planner).solve(task, timeout_s=30.0, optimal=optimal)
    assert result.status == PlanStatus.SOLVED, result.reason
    assert result.steps == (Step("swap", ("l1", "l2")),)
    assert validate_plan(task.domain_pddl, task.problem_pddl, result.steps).is_valid


def test_compiled_task_has_no_negation_and_parses(tmp_path: Path) -> None:
    domain, problem = compile_strips(DOMAIN, PROBLEM)
    task = make_task(domain, problem)
    assert ":negative-preconditions" not in task.domain_pddl and ":equality" not in task.domain_pddl
    assert all(not lit.negated for a in domain.actions for lit in a.preconditions)
    assert Fact("not-on", ("l2",)) in problem.init and Fact("not-on", ("l1",)) not in problem.init
    assert Fact("neq-objects", ("l1", "l2")) in problem.init
    assert Fact("not-on", ("l1",)) in problem.goal
    original = make_task(DOMAIN, PROBLEM)
    parsed = pddl.parse_domain(_write(tmp_path, "d.pddl", original.domain_pddl))
    assert {a.name for a in parsed.actions} == {"switch_on", "swap"}
    assert pddl.parse_problem(_write(tmp_path, "p.pddl", original.problem_pddl)).name == "p"


def _write(folder: Path, name: str, text: str) -> Path:
    (folder / name).write_text(text)
    return folder / name


@pytest.mark.parametrize("planner", sorted(PLANNERS))
def test_an_impossible_goal_is_proven_unsolvable(planner: str) -> None:
    problem = replace(PROBLEM, init=(Fact("on", ("l1",)),))  # not linked: l1 can never be switched off
    result = get_planner(planner).solve(make_task(DOMAIN, problem), timeout_s=30.0)
    assert result.status == PlanStatus.UNSOLVABLE_PROVEN
    assert result.reason and result.log


@pytest.mark.parametrize("planner", sorted(PLANNERS))
def test_a_planner_out_of_time_reports_timeout(planner: str) -> None:
    result = get_planner(planner).solve(make_task(DOMAIN, PROBLEM), timeout_s=0.001)
    assert result.status == PlanStatus.TIMEOUT
    assert result.reason == "no plan within 0.001 s"


def test_validation_names_the_failing_step() -> None:
    task = make_task(DOMAIN, PROBLEM)
    report = validate_plan(task.domain_pddl, task.problem_pddl, (Step("switch_on", ("l1",)),))
    assert not report.is_valid and report.reason == "step 1 (switch_on l1): a precondition does not hold"
    short = validate_plan(task.domain_pddl, task.problem_pddl, ())
    assert not short.is_valid and "goal" in short.reason
    unknown = validate_plan(task.domain_pddl, task.problem_pddl, (Step("fly", ("l1",)),))
    assert unknown.reason == "step 1 (fly l1): no skill called 'fly'"


def test_replaying_a_plan_agrees_with_unified_planning() -> None:
    from onedemo.planning.validate import replay_plan

    task = make_task(DOMAIN, PROBLEM)
    good = (Step("swap", ("l1", "l2")),)
    assert replay_plan(task.domain, task.problem, good).is_valid
    bad = (Step("switch_on", ("l1",)),)
    assert replay_plan(task.domain, task.problem, bad).reason == "step 1 (switch_on l1): a precondition does not hold"
    assert not replay_plan(task.domain, task.problem, ()).is_valid
    assert (
        replay_plan(task.domain, task.problem, (Step("fly", ("l1",)),)).reason
        == "step 1 (fly l1): no skill called 'fly'"
    )


def test_the_driver_reports_a_translator_error_instead_of_raising() -> None:
    task = make_task(DOMAIN, PROBLEM)
    broken = replace(task, domain_pddl=task.domain_pddl.replace("(:action", "(:action (", 1))
    result = get_planner("fast-downward-driver").solve(broken, timeout_s=30.0)
    assert result.status == PlanStatus.ERROR
    assert result.reason.startswith("Fast Downward's translator failed")
