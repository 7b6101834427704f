"""The M0609 in the cell: its chain against the URDF's, grasps by friction only, protective stops."""

from __future__ import annotations

import json
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from onedemo.codegen.cell import default_cell
from onedemo.frozen import FrozenMap
from onedemo.geometry import TOOL_DOWN, Pose
from onedemo.robot.executor import Status
from onedemo.robot.protocol import ProtectiveStop
from onedemo.scene.cells import paper_cell
from onedemo.scene.model import Header, Node
from onedemo.sim.cell import Cell
from onedemo.sim.executor import execute
from onedemo.sim.mjcf import CellConfig, build_mjcf
from onedemo.sim.motion import ArmMotion

REFERENCE = Path(__file__).parents[1] / "data" / "m0609_fk.json"


def test_the_mjcf_chain_agrees_with_the_urdf_reference_to_a_tenth_of_a_millimetre() -> None:
    header, poses = paper_cell()
    model = mujoco.MjModel.from_xml_string(build_mjcf(header, {**poses, **header.fixed_poses}, CellConfig()))
    data = mujoco.MjData(model)
    adr = [model.jnt_qposadr[model.joint(f"joint{i}").id] for i in range(1, 7)]
    cases = json.loads(REFERENCE.read_text())["cases"]
    assert len(cases) == 42
    for case in cases:
        data.qpos[adr] = np.radians(case["q_deg"])
        mujoco.mj_kinematics(model, data)
        flange = model.body("link6").id
        assert np.linalg.norm(data.xpos[flange] - case["link6_pose"][:3]) < 1e-4
        x, y, z, w = case["link6_pose"][3:]
        assert abs(abs(float(np.dot(data.xquat[flange], [w, x, y, z]))) - 1.0) < 1e-8
        for link, origin in case["link_origins"].items():
            assert np.linalg.norm(data.xpos[model.body(link).id] - origin) < 1e-4


def _single_part(side_m: float) -> Cell:
    """A cell with one cube of the given side on the table and the gripper above it."""
    size = (side_m, side_m, side_m)
    header = Header(0.0, (Node("gripper", "gripper"), Node("part", "cube", size)), FrozenMap({}))
    poses = {"gripper": Pose((0.40, 0.0, 0.30), TOOL_DOWN), "part": Pose((0.40, 0.0, side_m / 2))}
    return Cell(header, poses)


def _pick_and_lift(cell: Cell) -> None:
    part = cell.object_pose("part").position
    cell.move_gripper(Pose((part[0], part[1], part[2] + 0.12), TOOL_DOWN), 0.2)
    cell.move_gripper(Pose(part, TOOL_DOWN), 0.1)
    cell.close_gripper()
    cell.wait(0.3)
    cell.move_gripper(Pose((part[0], part[1], part[2] + 0.15), TOOL_DOWN), 0.3)
    cell.move_gripper(Pose((part[0] + 0.1, part[1] + 0.15, part[2] + 0.15), TOOL_DOWN), 0.4)


@pytest.mark.parametrize("side_m", [0.03, 0.05, 0.07])
def test_the_study_parts_are_held_by_friction_through_a_lift_and_a_carry(side_m: float) -> None:
    cell = _single_part(side_m)
    _pick_and_lift(cell)
    assert cell.held == "part"
    carried = np.subtract(cell.object_pose("part").position, cell.gripper_pose().position)
    assert np.linalg.norm(carried) < 0.01
    assert cell.model.neq == 1 and cell.model.eq_type[0] == mujoco.mjtEq.mjEQ_JOINT  # only the jaws' coupling
    cell.open_gripper()
    cell.wait(0.6)
    assert cell.held is None
    assert abs(cell.object_pose("part").position[2] - side_m / 2) < 0.002  # it fell onto the table


def test_a_part_a_centimetre_wider_than_the_stroke_is_not_held() -> None:
    cell = _single_part(CellConfig().robot.jaws.stroke_m + 0.01)
    start = cell.object_pose("part").position
    with pytest.raises(ProtectiveStop) as stopped:
        _pick_and_lift(cell)  # the open jaws come down on its top
    assert stopped.value.stop.kind == "contact"
    assert cell.held is None
    assert abs(cell.object_pose("part").position[2] - start[2]) < 0.003


def test_the_jaws_driven_into_a_neighbouring_tower_are_a_protective_stop_naming_both_bodies() -> None:
    header, poses = paper_cell()  # green on yellow on spot_1, red alone on spot_2
    cell = Cell(header, poses)
    cell.set_handled(frozenset({"gripper", "red"}))  # the step handles red only
    red = cell.object_pose("red").position
    cell.move_gripper(Pose((red[0], red[1], 0.06), TOOL_DOWN), 0.2)
    with pytest.raises(ProtectiveStop) as stopped:
        cell.move_gripper(Pose((red[0], -0.15, 0.06), TOOL_DOWN), 0.2)  # sideways into the tower
    stop = stopped.value.stop
    assert stop.kind == "contact"
    assert set(stop.bodies) & {"green", "yellow"} and set(stop.bodies) & {"jaw_left", "jaw_right", "gripper"}
    assert cell.object_pose("green").distance_to(poses["green"]) < 0.01  # it stopped at the touch


def test_a_target_out_of_reach_stops_the_program_at_its_line() -> None:
    header, poses = paper_cell()
    cell = Cell(header, poses)
    text = (
        "movel(posx(400, 0, 200, 0, 180, 180), vel=100, ref=DR_WORLD)\n"
        "movel(posx(950, 500, 200, 0, 180, 180), vel=100, ref=DR_WORLD)\n"  # 1.07 m from the base
    )
    report = execute(cell, text, [])
    assert report.status is Status.STOPPED
    assert report.stop is not None and report.stop.kind == "reach" and report.stop_line == 2
    assert "beyond the M0609's reach" in report.stop.words
    assert report.final.observation.poses["gripper"].distance_to(Pose((0.4, 0.0, 0.2), TOOL_DOWN)) < 0.002


def test_a_joint_move_beyond_a_limit_does_not_move_the_arm() -> None:
    cell = Cell(*paper_cell())
    before = cell.joints_deg
    with pytest.raises(ProtectiveStop) as stopped:
        cell.move_joints((0.0, 0.0, 160.0, 0.0, 90.0, 0.0))
    assert stopped.value.stop.kind == "joint_limit" and stopped.value.stop.bodies == ("joint3",)
    assert np.allclose(cell.joints_deg, before, atol=0.05)


def test_a_joint_move_is_timed_by_its_speed_and_acceleration_as_the_controller_times_it() -> None:
    motion = ArmMotion(default_cell())
    start = np.radians([0.0, 0.0, 90.0, 0.0, 90.0, 0.0])
    target = np.radians([90.0, 20.0, 60.0, 0.0, 60.0, 45.0])
    speed, acc = math.radians(30.0), math.radians(60.0)
    path = motion.joint(start, target, speed, acc, 0.008)
    duration = len(path.q) * path.dt_s
    # 90° at 30°/s after 0.5 s of speeding up and before 0.5 s of slowing down, each ramped in 0.1 s: about 3.6 s
    assert 3.5 < duration < 3.7
    assert np.allclose(path.q[-1], target) and np.allclose(path.qdot[-1], 0.0)
    assert np.abs(path.qdot).max() <= speed * (1 + 1e-6)
    assert np.abs(np.diff(path.qdot, axis=0)).max() / path.dt_s <= acc * 1.01
    share = (path.q - start) / (target - start + (target == start))  # every joint on the straight line in joint space
    moving = target != start
    assert np.allclose(share[:, moving], share[:, moving][:, :1], atol=1e-6)


def test_a_straight_move_keeps_the_tcp_within_a_micrometre_of_its_line() -> None:
    motion = ArmMotion(default_cell())
    rng = np.random.default_rng(7)
    worst_mid, worst = 0.0, 0.0
    for _ in range(6):
        a, b = (np.array([rng.uniform(0.3, 0.55), rng.uniform(-0.25, 0.25), rng.uniform(0.03, 0.3)]) for _ in "ab")
        q0, stop = motion.reach(Pose(tuple(a), TOOL_DOWN), motion.home)
        assert stop is None
        path = motion.linear(q0, Pose(tuple(b), TOOL_DOWN), 2.0, 0.008)
        assert path.stop is None
        off = []
        for q in path.q:
            x = motion.kinematics.tcp(q)[:3, 3]
            t = float(np.dot(x - a, b - a) / np.dot(b - a, b - a))
            off.append(float(np.linalg.norm(x - (a + t * (b - a)))))
        worst_mid = max(worst_mid, float(np.median(off)))
        worst = max(worst, max(off))
    assert worst_mid < 1e-7 and worst < 5e-6


def test_a_joint_move_reaches_its_joint_position() -> None:
    cell = Cell(*paper_cell())
    cell.move_joints((0.0, 0.0, 90.0, 0.0, 90.0, 0.0))
    cell.wait(0.2)
    assert np.allclose(cell.joints_deg, (0.0, 0.0, 90.0, 0.0, 90.0, 0.0), atol=0.1)
    tcp = cell.gripper_pose().position
    assert abs(tcp[0] - 0.368) < 0.002 and abs(tcp[2] - (0.442 - 0.15)) < 0.002  # the flange points down at home
