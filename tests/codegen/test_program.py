"""Plan → program: poses tracked through the plan from the skills' records; DRL golden file."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from golden_files import check_golden
from onedemo.codegen.program import Program, format_drl_program, program_from_plan
from onedemo.demo.log import read_log
from onedemo.demo.segment import segments
from onedemo.planning.task import Step
from onedemo.scene.files import scene_network
from onedemo.skill.extract import extract
from planning.tabletop import paper_scenes

PLAN = (
    Step("unstack_cube_from_cube", ("o-gripper", "green", "yellow")),
    Step("place_cube_on_spot", ("o-gripper", "green", "spot_3")),
    Step("pick_cube_from_spot", ("o-gripper", "red", "spot_2")),
    Step("stack_cube_on_cube", ("o-gripper", "red", "green")),
)


@pytest.fixture
def program(paper_log: Path) -> Program:
    skills = [extract(s) for s in segments(read_log(paper_log))]
    _, scenes = paper_scenes()
    return program_from_plan(PLAN, skills, scene_network(scenes[0]).poses)


def test_each_call_passes_the_poses_its_objects_have_when_it_starts(program: Program) -> None:
    first = dict(program.calls[0].poses)
    assert np.allclose(first["cube1"].position, (0.40, -0.15, 0.075))  # green on yellow in the init scene
    placed = dict(program.calls[3].poses)
    assert np.allclose(placed["cube2"].position, (0.40, 0.15, 0.025), atol=0.002)  # green, predicted on spot_3
    assert np.allclose(placed["cube1"].position, (0.40, 0.0, 0.125), atol=0.002)  # red, lifted by the pick
    assert np.allclose(program.final_poses["red"].position, (0.40, 0.15, 0.075), atol=0.003)  # stacked on green


def test_each_needed_skill_is_defined_once(program: Program) -> None:
    text = format_drl_program(program)
    ast.parse(text)
    assert text.count("def gripper_close():") == 1
    for name in {s.skill for s in PLAN}:
        assert text.count(f"def {name}(") == 1
    assert text.index("def stack_cube_on_cube(") < text.index("# step 1:")


def test_drl_program_golden(program: Program) -> None:
    check_golden("planning/program.drl", format_drl_program(program))


def test_a_placed_cube_is_predicted_where_it_leaves_the_gripper_as_this_plan_holds_it(paper_log: Path) -> None:
    from onedemo.codegen.program import predict
    from onedemo.geometry import TOOL_DOWN, Pose

    place = next(s for s in (extract(seg) for seg in segments(read_log(paper_log))) if s.name == "place_cube_on_spot")
    binding = {"gripper": "gripper", "cube": "red", "spot": "spot_3"}
    gripper = Pose((0.40, 0.0, 0.20), TOOL_DOWN)
    held = gripper @ Pose((0.012, 0.0, 0.0))  # this plan's grasp left the cube 12 mm off the TCP
    spot = Pose((0.40, 0.15, 0.0))
    after = predict(place, binding, {"gripper": gripper, "red": held, "spot_3": spot})["red"]
    opening = next(w for w in place.waypoints if not w.closed)
    released = spot @ opening.gripper2frame @ Pose((0.012, 0.0, 0.0))
    assert np.allclose(after.position[:2], released.position[:2], atol=1e-9)
    demonstrated = spot @ place.moved[0].object2frame
    assert after.position[2] == demonstrated.position[2]  # resting height as demonstrated
    assert np.hypot(*np.subtract(after.position[:2], demonstrated.position[:2])) > 0.01
