"""Detection accuracy on rendered images: a tagged cube face at 0.6 m, position < 5 mm and rotation < 3 degrees."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from onedemo.geometry import Pose
from onedemo.vision.camera import Camera
from onedemo.vision.detect import MarkerDetector, locate
from onedemo.vision.markers import MarkerMap
from onedemo.vision.synthetic import (
    centred_texel_map,
    default_intrinsics,
    marker_texture,
    render_markers,
    render_planes,
)

FACING_CAMERA = Rotation.from_euler("x", 180, degrees=True)


def test_marker_pose_at_0_6_m_is_within_5_mm_and_3_degrees(markers: MarkerMap) -> None:
    rng = np.random.default_rng(6)
    camera = Camera.from_arrays((1280, 720), default_intrinsics(), np.zeros(5))
    detector = MarkerDetector(markers, camera)
    face = marker_texture("DICT_4X4_50", 1, pixels_per_cell=20)  # the 5 cm top face: 4 cm tag, white margin
    texel_map = centred_texel_map(face, 0.04 / 120)
    position_errors, angle_errors = [], []
    for _ in range(25):
        tilt = Rotation.from_euler("xyz", [*rng.uniform(-40, 40, 2), rng.uniform(0, 360)], degrees=True)
        position = [rng.uniform(-0.2, 0.2), rng.uniform(-0.1, 0.1), 0.0]
        position[2] = float(np.sqrt(0.6**2 - position[0] ** 2 - position[1] ** 2))
        truth = Pose.from_list([*position, *(tilt * FACING_CAMERA).as_quat()])
        image = render_planes([(face, texel_map, truth)], camera.k, (1280, 720), noise_sigma=2.0, rng=rng)
        (detection,) = detector.detect(image)
        assert detection.marker_id == 1
        position_errors.append(detection.marker2camera.distance_to(truth))
        angle_errors.append(np.degrees(detection.marker2camera.angle_to(truth)))
    assert max(position_errors) < 0.005
    assert max(angle_errors) < 3.0


def test_top_face_marker_gives_the_cube_centre_in_the_world(camera: Camera, markers: MarkerMap) -> None:
    truth = {
        "yellow": Pose((0.40, -0.15, 0.025)),
        "red": Pose.from_list([0.40, 0.0, 0.025, *Rotation.from_euler("z", 30, degrees=True).as_quat()]),
        "green": Pose((0.40, 0.15, 0.025)),
        "gripper": Pose((0.30, 0.0, 0.25), (1.0, 0.0, 0.0, 0.0)),
    }
    image = render_markers(camera, markers, truth, noise_sigma=1.0, rng=np.random.default_rng(1))
    assert camera.camera2world is not None
    found = locate(MarkerDetector(markers, camera).detect(image), markers, camera.camera2world, camera)
    assert set(found) == set(truth)
    for name, pose in truth.items():
        assert found[name].object2world.distance_to(pose) < 0.005, name
        assert np.degrees(found[name].object2world.angle_to(pose)) < 3.0, name


def test_unknown_and_absent_markers_are_ignored(camera: Camera, markers: MarkerMap) -> None:
    blank = np.full((720, 1280), 128, dtype=np.uint8)
    assert MarkerDetector(markers, camera).detect(blank) == []
    stranger = marker_texture("DICT_4X4_50", 17)
    pose = Pose.from_list([0, 0, 0.6, *FACING_CAMERA.as_quat()])
    image = render_planes([(stranger, centred_texel_map(stranger, 0.04 / 72), pose)], camera.k, (1280, 720))
    assert MarkerDetector(markers, camera).detect(image) == []
