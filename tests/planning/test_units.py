"""Unit tests of the planning pieces the command line composes: the goal rule, the diagnosis, the plan folder,
and golden files of the domain and problem text."""

from __future__ import annotations

import json
from pathlib import Path

from golden_files import check_golden
from onedemo.app.plan import PLAN_FILES, render_plan_folder, write_plan_folder
from onedemo.planning.diagnose import diagnose
from onedemo.planning.grounding import ground, ground_step
from onedemo.planning.problem import Fact, goal_triplets
from onedemo.planning.session import build_task, plan_scenes
from onedemo.scene.files import scene_network
from planning.tabletop import paper_scenes, teach


def test_the_goal_rule_keeps_relations_and_drops_types_and_the_gripper() -> None:
    _, scenes = paper_scenes()
    goal = scene_network(scenes[3])  # all three cubes on spot_2
    labels = {t.label for t in goal_triplets(goal)}
    assert labels == {"is_clear_from_top", "is_occupying_spot", "is_spot_empty", "is_stacked_on"}
    assert not any("gripper" in t.nodes for t in goal_triplets(goal))
    assert any(t.label == "is_gripper_empty" for t in goal_triplets(goal, include_all=True))
    assert goal_triplets(goal) == sorted(goal_triplets(goal))


def test_the_domain_and_problem_text_are_golden(tmp_path: Path) -> None:
    skills = teach(tmp_path)
    _, scenes = paper_scenes()
    task, _, _ = build_task(skills, scenes[0], scenes[4])
    check_golden("planning/domain.pddl", task.domain_pddl)
    check_golden("planning/problem.pddl", task.problem_pddl)


def test_without_unstack_the_diagnosis_names_the_stacked_cube_that_cannot_be_freed(tmp_path: Path) -> None:
    skills = teach(tmp_path, unstack=False)
    _, scenes = paper_scenes()
    task, _, _ = build_task(skills, scenes[0], scenes[3])  # green starts on yellow; the goal needs yellow at the bottom
    diagnosis = diagnose(task.domain, task.problem)
    assert "clear from the top" in diagnosis.reason
    assert diagnosis.lines()[0] == diagnosis.reason
    assert any(m.label == "is_clear_from_top" and m.want for m in diagnosis.missing)


def test_grounding_skips_bindings_that_break_an_inequality_and_names_them_when_asked(tmp_path: Path) -> None:
    skills = teach(tmp_path)
    _, scenes = paper_scenes()
    task, _, _ = build_task(skills, scenes[0], scenes[4])
    grounded = ground(task.domain, task.problem)
    assert grounded and not any(g.clashes for g in grounded)
    stack = task.domain.action("stack_cube_on_cube")
    same = ground_step(stack, ("o-gripper", "red", "red"))
    assert same.clashes == (("red", "red"),)
    assert Fact("=", ("red", "red"), True) in same.missing(frozenset(task.problem.init))


def test_the_plan_folder_holds_one_run_and_a_failed_plan_removes_the_old_program(tmp_path: Path) -> None:
    skills = teach(tmp_path)
    _, scenes = paper_scenes()
    solved = plan_scenes(skills, scenes[0], scenes[4])
    files = render_plan_folder(solved, scenes[0], scenes[4])
    assert set(PLAN_FILES) <= set(files) and "diagnosis.txt" not in files
    plan = json.loads(files["plan.json"])
    assert [s["pddl"] for s in plan["steps"]] == files["plan.txt"].splitlines()
    out = tmp_path / "out"
    write_plan_folder(out, solved, scenes[0], scenes[4])
    unsolved = plan_scenes(teach(tmp_path / "no_unstack", unstack=False), scenes[0], scenes[3])
    written = write_plan_folder(out, unsolved, scenes[0], scenes[3])
    names = {p.name for p in out.iterdir()}
    assert "diagnosis.txt" in names and not names & set(PLAN_FILES)
    assert sorted(p.name for p in written) == sorted(names)
