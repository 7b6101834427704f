"""Fixtures of the vision tests: a calibrated 1280x720 camera and the paper's cell with tagged cubes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from onedemo.vision.camera import Camera, write_camera
from onedemo.vision.markers import MarkerMap, load_markers
from onedemo.vision.synthetic import default_intrinsics, look_at

MARKERS_YAML = """\
# the paper's cell: a tagged gripper, three 5 cm cubes tagged on top and front, three spots on the table
dictionary: DICT_4X4_50
marker_length: 0.04
table_z: 0.0
objects:
  - name: gripper
    class: gripper
    markers:
      - id: 0
        length: 0.05
        marker2object: [0.0, -0.06, -0.08, 1, 0, 0, 0]  # on a bracket behind and above the TCP, facing up
  - name: yellow
    class: cube
    size: [0.05, 0.05, 0.05]
    markers:
      - {id: 1, marker2object: [0, 0, 0.025, 0, 0, 0, 1]}  # top face
      - {id: 11, marker2object: [0, -0.025, 0, 0.7071068, 0, 0, 0.7071068]}  # front face
  - name: red
    class: cube
    size: [0.05, 0.05, 0.05]
    markers:
      - {id: 2, marker2object: [0, 0, 0.025, 0, 0, 0, 1]}  # top face
      - {id: 12, marker2object: [0, -0.025, 0, 0.7071068, 0, 0, 0.7071068]}  # front face
  - name: green
    class: cube
    size: [0.05, 0.05, 0.05]
    markers:
      - {id: 3, marker2object: [0, 0, 0.025, 0, 0, 0, 1]}  # top face
      - {id: 13, marker2object: [0, -0.025, 0, 0.7071068, 0, 0, 0.7071068]}  # front face
  - {name: spot_1, class: spot, size: [0.08, 0.08, 0.0], pose: [0.40, -0.15, 0.0, 0, 0, 0, 1]}
  - {name: spot_2, class: spot, size: [0.08, 0.08, 0.0], pose: [0.40, 0.0, 0.0, 0, 0, 0, 1]}
  - {name: spot_3, class: spot, size: [0.08, 0.08, 0.0], pose: [0.40, 0.15, 0.0, 0, 0, 0, 1]}
"""


def cell_camera() -> Camera:
    """A 1280x720 camera (72 degrees across) in front of the cell, 0.65-0.9 m from the cubes, looking down."""
    camera2world = look_at(np.array([0.40, -0.50, 0.65]), np.array([0.40, 0.0, 0.15]), np.array([0.0, 0.0, 1.0]))
    return Camera.from_arrays((1280, 720), default_intrinsics(fov_deg=72.0), np.zeros(5), camera2world)


@pytest.fixture
def camera() -> Camera:
    return cell_camera()


@pytest.fixture
def camera_yaml(tmp_path: Path) -> Path:
    path = tmp_path / "camera.yaml"
    write_camera(path, cell_camera())
    return path


@pytest.fixture
def markers_yaml(tmp_path: Path) -> Path:
    path = tmp_path / "markers.yaml"
    path.write_text(MARKERS_YAML, encoding="utf-8")
    return path


@pytest.fixture
def markers(markers_yaml: Path) -> MarkerMap:
    return load_markers(markers_yaml)
