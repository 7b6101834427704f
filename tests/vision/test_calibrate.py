"""Calibration on ChArUco boards rendered with known intrinsics and poses."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from onedemo.cli import main
from onedemo.errors import VisionError
from onedemo.geometry import FloatArray, Pose
from onedemo.vision.calibrate import BOARD_FACE_UP, BoardSpec, calibrate_intrinsics, table_extrinsics
from onedemo.vision.camera import Camera, load_camera
from onedemo.vision.synthetic import Image, corner_texel_map, look_at, render_planes

SPEC = BoardSpec(7, 5, 0.04, 0.03, "DICT_5X5_100")
TRUE_K = np.array([[950.0, 0.0, 645.0], [0.0, 955.0, 355.0], [0.0, 0.0, 1.0]])
SIZE = (1280, 720)
MARGIN = 30


def _board_texture() -> tuple[Image, FloatArray]:
    """The board with a white paper margin, and its texel map (board origin at the first square's corner)."""
    board = SPEC.image(60)
    paper = cv2.copyMakeBorder(board, MARGIN, MARGIN, MARGIN, MARGIN, cv2.BORDER_CONSTANT, value=255)
    pixel_m = SPEC.square_m / 60
    texel_map = corner_texel_map(pixel_m) @ np.array([[1, 0, -MARGIN], [0, 1, -MARGIN], [0, 0, 1]])
    return np.asarray(paper, dtype=np.uint8), texel_map


def _views(rng: np.random.Generator, count: int) -> list[tuple[str, Image]]:
    paper, texel_map = _board_texture()
    centre = np.array([SPEC.squares_x * SPEC.square_m / 2, SPEC.squares_y * SPEC.square_m / 2, 0.0])
    views = []
    for i in range(count):
        rotation = Rotation.from_euler("xyz", [*rng.uniform(-35, 35, 2), rng.uniform(-25, 25)], degrees=True)
        middle = np.array([rng.uniform(-0.12, 0.12), rng.uniform(-0.06, 0.06), rng.uniform(0.45, 0.75)])
        board2camera = Pose.from_list([*(middle - rotation.apply(centre)), *rotation.as_quat()])
        image = render_planes([(paper, texel_map, board2camera)], TRUE_K, SIZE, noise_sigma=1.5, rng=rng)
        views.append((f"view_{i}.png", image))
    return views


def _table_view(camera2world: Pose, board2world: Pose, rng: np.random.Generator) -> Image:
    paper, texel_map = _board_texture()
    board2camera = camera2world.inverse() @ board2world
    return render_planes([(paper, texel_map, board2camera)], TRUE_K, SIZE, noise_sigma=1.5, rng=rng)


def test_intrinsics_are_recovered_from_rendered_boards() -> None:
    result = calibrate_intrinsics(_views(np.random.default_rng(7), 8), SPEC)
    k = result.camera.k
    assert len(result.used) == 8
    assert result.rms_px < 0.5
    assert abs(k[0, 0] - TRUE_K[0, 0]) / TRUE_K[0, 0] < 0.01
    assert abs(k[1, 1] - TRUE_K[1, 1]) / TRUE_K[1, 1] < 0.01
    assert abs(k[0, 2] - TRUE_K[0, 2]) < 4.0
    assert abs(k[1, 2] - TRUE_K[1, 2]) < 4.0
    assert np.all(np.abs(result.camera.dist[:2]) < 0.05)


def test_extrinsics_come_from_a_board_on_the_table() -> None:
    camera = Camera.from_arrays(SIZE, TRUE_K, np.zeros(5))
    camera2world = look_at(np.array([0.10, -0.40, 0.55]), np.array([0.14, 0.10, 0.0]), np.array([0.0, 0.0, 1.0]))
    board2world = BOARD_FACE_UP.translated(0.0, 0.2, 0.0)
    image = _table_view(camera2world, board2world, np.random.default_rng(2))
    found, rms = table_extrinsics(camera, image, SPEC, board2world, "table.png")
    assert rms < 0.5
    assert found.distance_to(camera2world) < 0.003
    assert np.degrees(found.angle_to(camera2world)) < 0.3


def test_face_up_board_frame_has_z_up() -> None:
    assert np.allclose(BOARD_FACE_UP.rotation() @ [0, 0, 1], [0, 0, -1])  # board z (into the board) points down
    assert np.allclose(BOARD_FACE_UP.rotation() @ [1, 0, 0], [1, 0, 0])


def test_too_few_board_views_is_an_input_error() -> None:
    blank = np.full((720, 1280), 128, dtype=np.uint8)
    views = [*_views(np.random.default_rng(1), 2), ("blank.png", blank)]
    with pytest.raises(VisionError, match=r"expected at least 4 images showing the 7x5 DICT_5X5_100 board, found 2"):
        calibrate_intrinsics(views, SPEC)


def test_calibrate_command_writes_camera_yaml(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rng = np.random.default_rng(11)
    folder = tmp_path / "views"
    folder.mkdir()
    for name, image in _views(rng, 6):
        cv2.imwrite(str(folder / name), image)
    camera2world = look_at(np.array([0.0, -0.45, 0.5]), np.array([0.14, 0.1, 0.0]), np.array([0.0, 0.0, 1.0]))
    cv2.imwrite(str(tmp_path / "table.png"), _table_view(camera2world, BOARD_FACE_UP, rng))
    board = ["--board", "7x5", "--square", "0.04", "--marker", "0.03", "--dictionary", "DICT_5X5_100"]
    out = tmp_path / "camera.yaml"
    code = main(
        ["calibrate", *board, "--images", str(folder), "--table", str(tmp_path / "table.png"), "--out", str(out)]
    )
    assert code == 0, capsys.readouterr().err
    camera = load_camera(out)
    assert abs(camera.k[0, 0] - 950.0) < 10.0
    assert camera.camera2world is not None
    assert camera.camera2world.distance_to(camera2world) < 0.01
    assert "intrinsics from 6 of 6 images" in capsys.readouterr().out
    again = tmp_path / "again.yaml"
    code = main(
        ["calibrate", *board, "--camera", str(out), "--table", str(tmp_path / "table.png"), "--out", str(again)]
    )
    assert code == 0
    assert load_camera(again).matrix == camera.matrix


def test_calibrate_on_an_empty_folder_is_one_error_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "empty").mkdir()
    args = ["calibrate", "--board", "7x5", "--square", "0.04", "--marker", "0.03", "--images", str(tmp_path / "empty")]
    assert main([*args, "--out", str(tmp_path / "c.yaml")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("error: ") and "expected image files" in err[0]
