from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from onedemo.demo.log import read_scene
from onedemo.errors import LogError
from onedemo.frozen import FrozenMap
from onedemo.geometry import TOOL_DOWN, Pose
from onedemo.scene.cells import paper_cell
from onedemo.scene.files import Scene, scene_network, write_scene
from onedemo.scene.model import OBJECT, Header, Node, Observation
from onedemo.sim.cell import Cell
from onedemo.sim.mjcf import body_name
from onedemo.sim.render import RenderError, save_png


def _relations(facts: frozenset[object]) -> set[str]:
    return {str(f) for f in facts if not str(f).startswith("(is_a")}


def test_cell_grounds_the_same_network_as_the_scene_it_was_built_from() -> None:
    header, poses = paper_cell()
    cell = Cell(header, poses)
    expected = scene_network(Scene("x", header, Observation(0.0, FrozenMap(poses), False)))
    assert cell.network().facts == expected.facts
    assert cell.object_pose("green").distance_to(poses["green"]) < 0.002


def test_gripper_carries_a_grasped_cube_and_drops_it_on_release() -> None:
    header, poses = paper_cell()
    cell = Cell(header, poses)
    green = poses["green"]
    cell.move_gripper(Pose(green.translated(0, 0, 0.1).position, TOOL_DOWN))
    cell.move_gripper(Pose(green.position, TOOL_DOWN))
    assert cell.close_gripper() == "green"
    target = Pose((0.40, 0.15, 0.08), TOOL_DOWN)
    cell.move_gripper(Pose(green.translated(0, 0, 0.1).position, TOOL_DOWN))
    cell.move_gripper(target)
    cell.wait(0.2)
    assert cell.object_pose("green").distance_to(target) < 0.006  # held by friction: the pads let it creep a little
    assert cell.network().holds("is_holding", "gripper", "green")
    cell.open_gripper()
    cell.wait(0.5)
    landed = cell.object_pose("green")
    assert abs(landed.position[2] - 0.025) < 0.002
    assert cell.network().holds("is_occupying_spot", "green", "spot_3")


def test_objects_at_rest_sleep_and_wake_when_placed_by_hand_or_touched() -> None:
    header, poses = paper_cell()
    cell = Cell(header, poses)
    cell.wait(0.2)
    bodies = [cell.model.body(body_name(i, n.name)).id for i, n in enumerate(header.nodes) if n.kind == OBJECT]
    resting = [int(cell.model.body_treeid[b]) for b in bodies]
    assert all(cell.data.tree_asleep[t] >= 0 for t in resting)  # the towers rest: out of the solver
    red = poses["red"]
    cell.place_by_hand("red", Pose(red.translated(0, 0, 0.05).position, red.quaternion))
    cell.wait(0.3)  # woken by the hand, it falls back onto the table
    assert abs(cell.object_pose("red").position[2] - red.position[2]) < 0.002
    cell.move_gripper(Pose(red.translated(0, 0, 0.1).position, TOOL_DOWN))
    cell.move_gripper(Pose(red.position, TOOL_DOWN))
    assert cell.close_gripper() == "red"  # the sleeping cube is woken by the pads and held by their friction
    cell.move_gripper(Pose(red.translated(0, 0, 0.1).position, TOOL_DOWN))
    assert cell.object_pose("red").position[2] > red.position[2] + 0.09


def test_closing_on_nothing_grasps_nothing() -> None:
    header, poses = paper_cell()
    cell = Cell(header, poses)
    assert cell.close_gripper() is None
    assert cell.network().holds("is_gripper_empty", "gripper")


def test_same_actions_give_identical_states() -> None:
    finals = []
    for _ in range(2):
        header, poses = paper_cell()
        cell = Cell(header, poses)
        cell.move_gripper(Pose((0.41, -0.15, 0.075), TOOL_DOWN))
        cell.close_gripper()
        cell.move_gripper(Pose((0.42, 0.0, 0.08), TOOL_DOWN))  # off-centre over red: green will tip
        cell.open_gripper()
        cell.wait(1.0)
        finals.append(np.copy(cell.data.qpos))
    assert np.array_equal(finals[0], finals[1])


def test_reset_restores_the_initial_state() -> None:
    header, poses = paper_cell()
    cell = Cell(header, poses)
    start = np.copy(cell.data.qpos)
    cell.place_by_hand("red", Pose((0.2, 0.2, 0.025)))
    cell.wait(0.1)
    cell.reset()
    assert np.allclose(cell.data.qpos, start)
    assert cell.t_s == 0.0


def test_any_object_name_builds_a_cell(tmp_path: Path) -> None:
    nodes = (
        Node("the gripper", "gripper"),
        Node('cube "A" <&>', "cube", (0.05, 0.05, 0.05)),
        Node("spot", "spot", (0.08, 0.08, 0.0)),
    )
    fixed = FrozenMap({"spot": Pose((0.4, 0.0, 0.0))})
    header = Header(0.1, nodes, fixed)
    poses = {"the gripper": Pose((0.3, 0.0, 0.4), TOOL_DOWN), 'cube "A" <&>': Pose((0.4, 0.0, 0.125))}
    cell = Cell(header, poses)
    assert cell.network().holds("is_occupying_spot", 'cube "A" <&>', "spot")
    write_scene(tmp_path / "s.json", cell.scene())
    assert read_scene(tmp_path / "s.json").observation.poses.keys() == cell.observation().poses.keys()


def test_missing_pose_is_an_input_error() -> None:
    header, poses = paper_cell()
    del poses["red"]
    with pytest.raises(LogError, match="expected a pose for 'red'"):
        Cell(header, poses)


def test_cell_renders_a_png(tmp_path: Path) -> None:
    header, poses = paper_cell()
    cell = Cell(header, poses)
    try:
        path = save_png(cell, tmp_path / "cell.png", 160, 120)
    except RenderError as err:
        pytest.skip(str(err))
    image = np.asarray(Image.open(path))
    assert image.shape == (120, 160, 3)
    assert image.std() > 10
