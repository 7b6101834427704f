"""The paper's validation campaign in miniature: every ordered pair of 8 arrangements of 3 cubes on 3 spots."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from onedemo.planning.assembly import assemble
from onedemo.planning.grounding import apply, ground, holds
from onedemo.planning.options import PlanOptions
from onedemo.planning.pddl import Domain
from onedemo.planning.problem import build_problem, goal_from_network
from onedemo.planning.session import assembled_domain, plan_task
from onedemo.planning.task import PlanningTask, PlanStatus, Step, make_task
from onedemo.scene.files import scene_network
from onedemo.scene.network import SemanticNetwork
from onedemo.scene.predicates import default_predicates
from planning.tabletop import paper_scenes, teach
from planning.val import val_accepts


@pytest.fixture(scope="module")
def campaign(tmp_path_factory: pytest.TempPathFactory) -> tuple[Domain, list[SemanticNetwork]]:
    skills = teach(tmp_path_factory.mktemp("teach"))
    _, scenes = paper_scenes()
    networks = [scene_network(scene) for scene in scenes]  # ground once, reuse for every pair
    return assembled_domain(assemble(skills), networks[0], default_predicates()), networks


def _tasks(domain: Domain, networks: list[SemanticNetwork]) -> list[PlanningTask]:
    out = []
    for init, goal in itertools.permutations(networks, 2):
        out.append(make_task(domain, build_problem(domain, init, goal_from_network(goal, init, domain))))
    return out


def _simulate(task: PlanningTask, steps: tuple[Step, ...]) -> bool:
    """The reference semantics: apply each grounded step, check every precondition and the goal."""
    actions = {(a.name, a.args): a for a in ground(task.domain, task.problem)}
    state = frozenset(task.problem.init)
    for step in steps:
        action = actions[(step.skill, step.args)]
        if not action.is_applicable(state):
            return False
        state = apply(state, action)
    return all(holds(state, g) for g in task.problem.goal)


def test_the_eight_arrangements_are_distinct_states(campaign: tuple[Domain, list[SemanticNetwork]]) -> None:
    _, networks = campaign
    assert len({n.facts for n in networks}) == 8


@pytest.mark.parametrize("planner", ["fast-downward", "fast-downward-driver", "pyperplan"])
def test_every_ordered_pair_of_arrangements_has_a_valid_plan(
    campaign: tuple[Domain, list[SemanticNetwork]], planner: str, tmp_path: Path
) -> None:
    domain, networks = campaign
    tasks = _tasks(domain, networks)
    assert len(tasks) == 56
    answers = [plan_task(t, PlanOptions(planner, timeout_s=60.0)) for t in tasks]  # unified-planning is not thread-safe
    for i, (task, answer) in enumerate(zip(tasks, answers, strict=True)):
        result, validation, diagnosis = answer.result, answer.validation, answer.diagnosis
        assert result.status == PlanStatus.SOLVED, (i, result.reason)
        assert validation is not None and validation.is_valid, (i, validation)
        assert diagnosis is None
        assert result.steps, "init and goal differ, so the plan is not empty"
        assert _simulate(task, result.steps), i
    sample = [0, 13, 27, 41, 55]  # VAL on a spread of problems keeps the test fast
    for i in sample:
        plan = "".join(s.pddl() + "\n" for s in answers[i].result.steps)
        assert val_accepts(tmp_path / str(i), tasks[i].domain_pddl, tasks[i].problem_pddl, plan), i
