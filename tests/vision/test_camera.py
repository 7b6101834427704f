from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from onedemo.errors import VisionError
from onedemo.geometry import Pose
from onedemo.vision.camera import Camera, format_camera, load_camera, write_camera


def test_camera_yaml_round_trips(tmp_path: Path) -> None:
    k = np.array([[910.5, 0, 641.2], [0, 912.25, 359.8], [0, 0, 1]])
    camera = Camera.from_arrays((1280, 720), k, np.array([0.1, -0.2, 0.001, 0.002, 0.0]), Pose((0.1, 0.2, 0.9)), 0.25)
    write_camera(tmp_path / "camera.yaml", camera)
    again = load_camera(tmp_path / "camera.yaml")
    assert again == camera
    assert format_camera(again) == (tmp_path / "camera.yaml").read_text(encoding="utf-8")


def test_extrinsics_are_optional(tmp_path: Path) -> None:
    path = tmp_path / "camera.yaml"
    path.write_text("width: 640\nheight: 480\ncamera_matrix: [[500, 0, 320], [0, 500, 240], [0, 0, 1]]\n")
    camera = load_camera(path)
    assert camera.camera2world is None
    assert camera.distortion == (0.0,) * 5


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("width: 640\nheight: [480\n", r"camera.yaml:3: expected valid YAML"),
        ("- 1\n- 2\n", r"camera.yaml:1: expected a YAML mapping"),
        ("width: 640\nheight: 480\n", r"camera.yaml:1: field 'camera_matrix': expected a 3x3 matrix.*found nothing"),
        (
            "width: 640\nheight: 0\ncamera_matrix: []\n",
            r"camera.yaml:2: field 'height': expected an integer of at least 1",
        ),
        (
            "width: 640\nheight: 480\ncamera_matrix: [[500, 0, 320], [0, 500, 240]]\n",
            r"camera.yaml:3: field 'camera_matrix': expected a 3x3 matrix",
        ),
        (
            "width: 640\nheight: 480\ncamera_matrix: [[500, 0, 320], [0, 500, 240], [0, 0, 1]]\ndistortion: [1, 2]\n",
            r"camera.yaml:4: field 'distortion': expected a list of 4, 5, 8, 12 or 14 numbers",
        ),
        (
            "width: 640\nheight: 480\ncamera_matrix: [[500, 0, 320], [0, 500, 240], [0, 0, 1]]\n"
            "camera2world: [0, 0, 1, 0, 0, 0, 3]\n",
            r"camera.yaml:4: field 'camera2world': expected a unit quaternion",
        ),
    ],
)
def test_bad_camera_files_name_line_and_field(tmp_path: Path, text: str, match: str) -> None:
    path = tmp_path / "camera.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(VisionError, match=match):
        load_camera(path)


def test_missing_camera_file_is_an_input_error(tmp_path: Path) -> None:
    with pytest.raises(VisionError, match=r"nope\.yaml:0: expected a readable file"):
        load_camera(tmp_path / "nope.yaml")
