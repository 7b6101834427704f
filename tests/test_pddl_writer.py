"""The domain text: deterministic, sorted, and accepted by three independent PDDL readers."""

import dataclasses
from pathlib import Path

import pddl
import pytest
import unified_planning.shortcuts as up
from unified_planning.engines import PlanGenerationResultStatus
from unified_planning.io import PDDLReader

from onedemo.demo.log import read_log
from onedemo.demo.segment import segments
from onedemo.names import type_name
from onedemo.planning.pddl import format_domain
from onedemo.scene.predicates import default_predicates
from onedemo.skill.extract import extract
from onedemo.skill.model import Parameter, Skill

up.get_environment().credits_stream = None


@pytest.fixture
def skills(paper_log: Path) -> list[Skill]:
    return [extract(s) for s in segments(read_log(paper_log))]


def renamed_classes(skill: Skill, mapping: dict[str, str]) -> Skill:
    params = tuple(Parameter(p.var, mapping.get(p.cls, p.cls), p.node) for p in skill.parameters)
    classes = tuple(sorted(mapping.get(c, c) for c in skill.classes))
    return dataclasses.replace(skill, parameters=params, classes=classes)


AWKWARD = {"cube": "big box"}


def test_domain_text_is_deterministic_and_sorted(skills: list[Skill]) -> None:
    text = format_domain(skills, default_predicates())
    assert text == format_domain(list(reversed(skills)), default_predicates())
    actions = [line.split()[1] for line in text.splitlines() if line.strip().startswith("(:action")]
    assert actions == sorted(actions)


def test_requirements_follow_the_content(skills: list[Skill]) -> None:
    text = format_domain(skills, default_predicates())
    assert "(:requirements :strips :typing :equality)" in text
    pick = [s for s in skills if s.name == "pick_cube_from_spot"]
    assert "(:requirements :strips :typing)" in format_domain(pick, default_predicates())


@pytest.mark.parametrize("mapping", [{}, {"cube": "big box"}, {"cube": "and"}, {"cube": 'Würfel "3"'}])
def test_the_domain_parses_with_the_pddl_library(skills: list[Skill], tmp_path: Path, mapping: dict[str, str]) -> None:
    text = format_domain([renamed_classes(s, mapping) for s in skills], default_predicates())
    path = tmp_path / "domain.pddl"
    path.write_text(text)
    domain = pddl.parse_domain(path)
    assert sorted(a.name for a in domain.actions) == sorted(s.name for s in skills)
    assert type_name(mapping.get("cube", "cube")) in {str(t) for t in domain.types}


@pytest.mark.parametrize("mapping", [{}, {"cube": "big box"}, {"cube": "gripper2"}])
def test_the_domain_and_a_problem_solve_with_fast_downward(
    skills: list[Skill], tmp_path: Path, mapping: dict[str, str]
) -> None:
    cube = type_name(mapping.get("cube", "cube"))
    (tmp_path / "domain.pddl").write_text(
        format_domain([renamed_classes(s, mapping) for s in skills], default_predicates())
    )
    # an object named like its class ("gripper") must not collide with the type: it is o-gripper
    (tmp_path / "problem.pddl").write_text(f"""(define (problem p) (:domain onedemo)
  (:objects o-gripper - gripper a b - {cube} s1 s2 - spot)
  (:init (is_gripper_empty o-gripper) (is_occupying_spot a s1) (is_occupying_spot b s2)
         (is_clear_from_top a) (is_clear_from_top b))
  (:goal (and (is_stacked_on a b) (is_spot_empty s1))))
""")
    problem = PDDLReader().parse_problem(str(tmp_path / "domain.pddl"), str(tmp_path / "problem.pddl"))
    with up.OneshotPlanner(name="fast-downward") as planner:
        result = planner.solve(problem)
    assert result.status in (PlanGenerationResultStatus.SOLVED_SATISFICING, PlanGenerationResultStatus.SOLVED_OPTIMALLY)
    steps = [a.action.name for a in result.plan.actions]
    assert steps == ["pick_cube_from_spot", "stack_cube_on_cube"]
