"""Where a program predicts a part it sets down: where its own gripper opens, the part held as the jaws hold it."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from onedemo.codegen.program import format_drl_program, predict, program_from_plan, transit_height
from onedemo.demo.log import read_log, write_log
from onedemo.demo.segment import segments
from onedemo.demo.synthetic import KinematicTeacher
from onedemo.geometry import Pose
from onedemo.planning.task import Step
from onedemo.robot.contract import StepBinding
from onedemo.robot.executor import Status
from onedemo.scene.cells import paper_cell
from onedemo.scene.files import Scene, scene_network
from onedemo.scene.model import OBJECT
from onedemo.sim.cell import Cell
from onedemo.sim.executor import execute
from onedemo.skill.extract import extract
from onedemo.skill.model import Skill
from planning.tabletop import SPOTS, arrangement_scene

OBJECTS = ("gripper", "red", "spot_1", "spot_3")


@pytest.fixture
def move(tmp_path: Path) -> Skill:
    """red from spot_2 to spot_3 in one segment, taught in the paper's cell."""
    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    teacher.pick_and_place("red", "spot_3")
    write_log(tmp_path / "move.jsonl", header, teacher.records)
    skill = extract(segments(read_log(tmp_path / "move.jsonl"))[0])
    assert [p.cls for p in skill.parameters] == ["gripper", "cube", "spot", "spot"]
    assert [c.kind for c in skill.contacts] == ["grasp", "release"]
    return skill


def _scene() -> Scene:
    """red on spot_1, yellow and green stacked on spot_2, spot_3 free."""
    header, poses = paper_cell()
    spots = {name: header.fixed_poses.get(name) or poses[name] for name in SPOTS}
    return arrangement_scene(header, spots, (("red",), ("yellow", "green"), ()))


def _binding(skill: Skill) -> dict[str, str]:
    return {p.var: obj for p, obj in zip(skill.parameters, OBJECTS, strict=True)}


def _opening(skill: Skill, poses: dict[str, Pose], binding: dict[str, str]) -> Pose:
    release = next(c for c in skill.contacts if c.kind == "release")
    waypoint = skill.waypoints[release.waypoint]
    frame = skill.frames[waypoint.part]
    assert frame.var is not None
    return poses[binding[frame.var]] @ waypoint.gripper2frame


def test_a_part_the_camera_saw_land_askew_is_predicted_flat_on_its_support_where_the_gripper_opened(
    move: Skill,
) -> None:
    # the camera saw the dropped part 1 mm high, 4 mm aside and turned: its noise, not where a program puts it
    seen = move.moved[0].object2frame @ Pose((0.004, -0.003, 0.001), (0.0, 0.0, 0.0044, 0.99999))
    noisy = dataclasses.replace(move, moved=(dataclasses.replace(move.moved[0], object2frame=seen),))
    network = scene_network(_scene())
    poses, binding = dict(network.poses), _binding(noisy)
    red = predict(noisy, binding, poses, nodes=network.nodes)["red"]
    assert red.position[2] == pytest.approx(0.025, abs=1e-9)  # its bottom on spot_3's top, the table
    assert red.quaternion[:2] == pytest.approx((0.0, 0.0), abs=1e-9)  # flat
    opening = _opening(noisy, poses, binding)
    assert np.hypot(*np.subtract(red.position[:2], opening.position[:2])) < 0.002  # under the opened gripper


def _grasped_off_axis(skill: Skill, offset_m: float) -> Skill:
    """The skill with its grasp (and the approach and retreat of its part) ``offset_m`` along the jaws' axis."""
    grasp = next(c for c in skill.contacts if c.kind == "grasp")
    part = skill.waypoints[grasp.waypoint].part
    jaws_y = skill.waypoints[grasp.waypoint].gripper2frame.rotation_rows()
    along = (jaws_y[1] * offset_m, jaws_y[4] * offset_m, jaws_y[7] * offset_m)  # the tool's y axis in the frame
    shifted = tuple(
        dataclasses.replace(w, gripper2frame=Pose(along) @ w.gripper2frame) if w.part == part else w
        for w in skill.waypoints
    )
    return dataclasses.replace(skill, waypoints=shifted)


def test_a_part_grasped_off_the_tcp_along_the_jaws_is_centred_by_them_and_predicted_where_it_lands(
    paper_log: Path,
) -> None:
    taught = {s.name: s for s in (extract(seg) for seg in segments(read_log(paper_log)))}
    pick = _grasped_off_axis(taught["pick_cube_from_spot"], 0.006)  # beyond the cleaning's snap onto the axis
    place = taught["place_cube_on_spot"]
    scene = _scene()
    network = scene_network(scene)
    heights = [n.size_m[2] for n in scene.header.nodes if n.kind == OBJECT]
    plan = ((pick, ("gripper", "red", "spot_1")), (place, ("gripper", "red", "spot_3")))
    steps = [Step(skill.name, ("o-gripper", *args[1:])) for skill, args in plan]
    program = program_from_plan(steps, [pick, place], network.poses, transit_height(heights, 0.0), nodes=network.nodes)
    bindings = [StepBinding.of(skill, args) for skill, args in plan]
    report = execute(Cell.from_scene(scene), format_drl_program(program), bindings)
    assert report.status is Status.COMPLETED, report.reason
    landed = report.final.observation.poses["red"].position
    predicted = program.final_poses["red"].position
    # the jaws close along the world's y here (the tool points down, its yaw 0): they centred the part on the TCP
    assert abs(landed[1] - predicted[1]) < 0.001
    assert np.hypot(landed[0] - predicted[0], landed[1] - predicted[1]) < 0.003
