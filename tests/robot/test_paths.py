"""Straight lines and joint moves checked against the M0609: reach, limits, singularities, joint speeds."""

from __future__ import annotations

import math

import numpy as np

from onedemo.codegen.hardware import M0609_JOINT_SPEED_DEG_S, Arm
from onedemo.geometry import FloatArray, Pose
from onedemo.robot.kinematics import Kinematics
from onedemo.robot.paths import STEP_M, check_movej, check_movel, furthest_along, home

SPEEDS = M0609_JOINT_SPEED_DEG_S
ARM = Kinematics.from_arm(Arm(), Pose((0.0, 0.0, 0.15)))
HOME = home(Arm())


def _shifted(q: FloatArray, dx: float, dy: float, dz: float) -> FloatArray:
    target = ARM.tcp(q)
    target[:3, 3] += (dx, dy, dz)
    return target


def test_home_is_the_arms_home_in_radians() -> None:
    assert np.allclose(HOME, np.radians([0, 0, 90, 0, 90, 0]))


def test_a_short_line_on_the_table_is_fine_and_ends_at_the_target() -> None:
    target = _shifted(HOME, 0.1, 0.15, -0.1)
    result = check_movel(ARM, HOME, target, 0.1, SPEEDS)
    assert result.problem is None
    assert np.abs(ARM.tcp(result.q_end_rad) - target).max() < 1e-6


def test_a_target_within_the_reach_but_not_pointing_down_is_out_of_reach_with_the_wrist_named() -> None:
    result = check_movel(ARM, HOME, _shifted(HOME, 0.5, 0.0, 0.0), 0.1, SPEEDS)
    assert result.problem is not None
    assert (result.problem.kind, result.problem.fraction, result.problem.detail) == ("reach", 1.0, "wrist")
    assert "out of the M0609's reach with the gripper pointing as the step needs" in result.problem.describe()
    assert np.array_equal(result.q_end_rad, HOME)


def test_a_target_farther_than_the_reach_says_how_far_it_is() -> None:
    result = check_movel(ARM, HOME, _shifted(HOME, 0.75, 0.0, 0.4), 0.1, SPEEDS)
    assert result.problem is not None
    assert (result.problem.kind, result.problem.fraction) == ("reach", 1.0)
    assert result.problem.describe().endswith("m from the base, beyond the M0609's reach of 0.9 m")


def test_a_line_that_needs_joint_3_beyond_150_degrees_names_the_joint() -> None:
    folded = np.radians([0.0, -20.0, 145.0, 0.0, 60.0, 0.0])
    toward_base = ARM.tcp(np.radians([0.0, -30.0, 160.0, 0.0, 60.0, 0.0]))
    result = check_movel(ARM, folded, toward_base, 0.1, SPEEDS)
    assert result.problem is not None
    assert (result.problem.kind, result.problem.joint, result.problem.limit) == ("joint_limit", 3, 150.0)
    assert result.problem.describe().startswith("joint 3 would reach 15")


def test_a_line_through_the_wrist_singularity_is_a_singularity() -> None:
    q = np.radians([0.0, 20.0, 70.0, 0.0, 10.0, 0.0])
    through = np.radians([0.0, 20.0, 70.0, 0.0, -10.0, 0.0])
    result = check_movel(ARM, q, ARM.tcp(through), 0.05, SPEEDS)
    assert result.problem is not None
    assert result.problem.kind == "singularity"
    assert result.problem.detail in ("wrist", "branch")


def test_a_fast_line_near_the_base_asks_joint_1_to_turn_too_fast() -> None:
    q = np.radians([0.0, -10.0, 150.0, 0.0, 40.0, 0.0])
    near_axis = ARM.tcp(q)
    sideways = near_axis.copy()
    sideways[1, 3] += 0.15
    slow = check_movel(ARM, q, sideways, 0.05, SPEEDS)
    fast = check_movel(ARM, q, sideways, 1.0, SPEEDS)
    assert slow.problem is None
    assert fast.problem is not None
    assert fast.problem.kind == "joint_speed"
    assert fast.problem.value > fast.problem.limit == SPEEDS[fast.problem.joint - 1]  # type: ignore[operator]


def test_a_joint_move_checks_the_target_limits_and_each_joints_share_of_the_speed() -> None:
    assert check_movej(ARM, HOME, np.radians([30, 10, 80, 0, 90, 0]), 60.0, SPEEDS).problem is None
    beyond = check_movej(ARM, HOME, np.radians([0, 0, 155, 0, 90, 0]), 60.0, SPEEDS).problem
    assert beyond is not None and (beyond.kind, beyond.joint) == ("joint_limit", 3)
    fast = check_movej(ARM, HOME, np.radians([90, 0, 90, 0, 90, 0]), 170.0, SPEEDS).problem
    assert fast is not None and (fast.kind, fast.joint, fast.value) == ("joint_speed", 1, 170.0)
    shared = check_movej(ARM, HOME, np.radians([10, 0, 90, 0, 90, 100]), 170.0, SPEEDS).problem
    assert shared is None


def test_a_rotation_in_place_is_sampled_and_checked() -> None:
    target = ARM.tcp(HOME)
    turn = math.radians(90)
    spin = np.array([[math.cos(turn), -math.sin(turn), 0], [math.sin(turn), math.cos(turn), 0], [0, 0, 1]])
    target[:3, :3] = target[:3, :3] @ spin
    result = check_movel(ARM, HOME, target, 0.1, SPEEDS)
    assert result.problem is None
    assert abs(abs(result.q_end_rad[5] - HOME[5]) - turn) < 1e-3


def test_a_short_move_peaks_below_its_cruise_speed_at_the_accelerations_given() -> None:
    q = np.radians([0.0, -10.0, 150.0, 0.0, 40.0, 0.0])
    sideways = ARM.tcp(q)
    sideways[1, 3] += 0.01
    cruise = check_movel(ARM, q, sideways, 1.0, SPEEDS).problem
    assert cruise is not None and cruise.kind == "joint_speed"
    assert check_movel(ARM, q, sideways, 1.0, SPEEDS, 180.0, (1.0, 360.0)).problem is None


def test_walking_a_line_past_the_reach_stops_at_its_last_reachable_sample_on_the_line() -> None:
    start = ARM.tcp(HOME)[:3, 3]
    target = _shifted(HOME, 0.5, 0.0, 0.0)  # within the reach, but not pointing down: check_movel does not move
    walked = furthest_along(ARM, HOME, target)
    assert walked.problem is not None and (walked.problem.kind, walked.problem.detail) == ("reach", "wrist")
    end = ARM.tcp(walked.q_end_rad)[:3, 3]
    assert 0.2 < end[0] - start[0] < 0.5 and np.abs(end[1:] - start[1:]).max() < 1e-6  # along x, as far as it goes
    assert walked.problem.position[0] - end[0] <= STEP_M + 1e-9  # the next sample is the first it cannot take


def test_walking_a_line_past_a_joint_limit_stops_before_it() -> None:
    folded = np.radians([0.0, -20.0, 145.0, 0.0, 60.0, 0.0])
    walked = furthest_along(ARM, folded, ARM.tcp(np.radians([0.0, -30.0, 160.0, 0.0, 60.0, 0.0])))
    assert walked.problem is not None and (walked.problem.kind, walked.problem.joint) == ("joint_limit", 3)
    assert 145.0 < math.degrees(walked.q_end_rad[2]) <= 150.0


def test_walking_a_line_the_arm_can_take_ends_at_the_target() -> None:
    target = _shifted(HOME, 0.1, 0.15, -0.1)
    walked = furthest_along(ARM, HOME, target)
    assert walked.problem is None and np.abs(ARM.tcp(walked.q_end_rad) - target).max() < 1e-6
