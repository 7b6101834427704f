import numpy as np
import pytest

from onedemo.geometry import (
    TOOL_DOWN,
    Pose,
    check_pose,
    pose_from_posx,
    pose_from_urpose,
    posx_from_pose,
    urpose_from_pose,
)


def random_pose(rng: np.random.Generator) -> Pose:
    q = rng.normal(size=4)
    return Pose.from_list([*rng.uniform(-1, 1, 3), *(q / np.linalg.norm(q))])


def test_composition_with_inverse_is_identity() -> None:
    rng = np.random.default_rng(1)
    for _ in range(50):
        pose = random_pose(rng)
        assert np.allclose((pose @ pose.inverse()).matrix(), np.eye(4), atol=1e-9)
        assert np.allclose((pose.inverse() @ pose).matrix(), np.eye(4), atol=1e-9)


def test_composition_matches_matrix_product() -> None:
    rng = np.random.default_rng(2)
    a, b = random_pose(rng), random_pose(rng)
    assert np.allclose((a @ b).matrix(), a.matrix() @ b.matrix(), atol=1e-9)


def test_pose_to_posx_and_back_keeps_the_transform() -> None:
    rng = np.random.default_rng(3)
    for _ in range(100):
        pose = random_pose(rng)
        back = pose_from_posx(posx_from_pose(pose))
        assert np.allclose(back.matrix(), pose.matrix(), atol=1e-9)


def test_posx_is_millimetres_and_zyz_degrees() -> None:
    x, y, z, _, b, _ = posx_from_pose(Pose((0.1, -0.2, 0.3), TOOL_DOWN))
    assert (x, y, z) == pytest.approx((100.0, -200.0, 300.0))
    assert b == pytest.approx(180.0)


def test_tool_down_is_singular_in_zyz_but_rotation_survives() -> None:
    pose = Pose((0.0, 0.0, 0.1), TOOL_DOWN)
    back = pose_from_posx(posx_from_pose(pose))
    assert np.allclose(back.rotation(), pose.rotation(), atol=1e-9)


def test_urscript_pose_round_trip() -> None:
    rng = np.random.default_rng(4)
    for _ in range(50):
        pose = random_pose(rng)
        assert np.allclose(pose_from_urpose(urpose_from_pose(pose)).matrix(), pose.matrix(), atol=1e-9)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ([0, 0, 0, 0, 0, 0], "expected a pose of 7 numbers"),
        ([0, 0, 0, 0, 0, 0, "1"], "expected a pose of 7 numbers"),
        ([0, 0, float("nan"), 0, 0, 0, 1], "expected 7 finite numbers"),
        ([0, 0, 0, 0, 0, 0, 2], "expected a unit quaternion, found one of norm 2.000"),
    ],
)
def test_check_pose_says_what_is_wrong(value: object, message: str) -> None:
    result = check_pose(value)
    assert isinstance(result, str)
    assert message in result
