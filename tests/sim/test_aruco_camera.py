"""The simulated ArUco camera: tagged cubes rendered by MuJoCo, detected and located by onedemo's vision pipeline."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from onedemo.app.scenarios import scene_of, teach_through_camera, tower_poses
from onedemo.cli import main
from onedemo.demo.log import read_log
from onedemo.geometry import Pose
from onedemo.planning.pddl import format_action
from onedemo.scene.cells import paper_cell
from onedemo.sim.aruco import ArucoConfig, format_markers, marker_map, tag_placements
from onedemo.sim.aruco_camera import CameraRenderer, camera_of
from onedemo.sim.aruco_recorder import CameraRecorder, facing_camera, observe_scene
from onedemo.sim.cell import Cell
from onedemo.sim.mjcf import CellConfig, build_mjcf, mjcf_assets
from onedemo.skill.model import Skill
from onedemo.vision.camera import load_camera, write_camera
from onedemo.vision.detect import Detection, MarkerDetector, marker_corners
from onedemo.vision.markers import load_markers

CUBES = ("yellow", "red", "green")


@pytest.fixture(scope="module")
def tagged() -> Cell:
    header, poses = paper_cell()
    return Cell(header, poses, config=CellConfig(aruco=ArucoConfig()))


def test_cells_are_untagged_unless_asked(tagged: Cell) -> None:
    header, poses = paper_cell()
    assert "aruco" not in build_mjcf(header, poses, CellConfig())
    assert mjcf_assets(header, CellConfig()) == {}
    assert len(mjcf_assets(header, tagged.config)) == 1 + 5 * 3
    with pytest.raises(ValueError, match="built with CellConfig\\(aruco=ArucoConfig\\(\\)\\)"):
        camera_of(Cell(header, poses))


def test_markers_yaml_of_the_cell_loads_back_as_the_rendered_tags(tagged: Cell, tmp_path: Path) -> None:
    config = ArucoConfig()
    path = tmp_path / "markers.yaml"
    path.write_text(format_markers(tagged.header, config), encoding="utf-8")
    loaded = load_markers(path)
    expected = marker_map(tagged.header, config)
    assert loaded.dictionary == expected.dictionary
    assert loaded.header.nodes == tagged.header.nodes
    assert dict(loaded.header.fixed_poses) == dict(tagged.header.fixed_poses)
    assert sorted(loaded.markers) == list(range(16))
    for marker_id, marker in expected.markers.items():
        got = loaded.markers[marker_id]
        assert (got.obj, got.length_m) == (marker.obj, marker.length_m)
        assert got.marker2object.distance_to(marker.marker2object) < 1e-8
        assert got.marker2object.angle_to(marker.marker2object) < 1e-7
    top = next(t for t in tag_placements(tagged.header, config) if t.obj == "yellow")
    assert top.marker2object.to_list() == pytest.approx([0, 0, 0.025 + config.thickness_m, 0, 0, 0, 1])


def test_camera_yaml_is_exact_rendered_corners_fall_where_it_projects_them(tagged: Cell, tmp_path: Path) -> None:
    camera = camera_of(tagged)
    write_camera(tmp_path / "camera.yaml", camera)
    assert load_camera(tmp_path / "camera.yaml") == camera
    assert (camera.width, camera.height) == (1280, 720)
    assert camera.k[1, 1] == pytest.approx(360 / np.tan(np.radians(ArucoConfig().fovy_deg / 2)))
    markers = marker_map(tagged.header, ArucoConfig())
    with CameraRenderer(tagged) as renderer:
        detections = facing_camera(MarkerDetector(markers, camera).detect(renderer.grey(tagged)))
    assert {d.marker_id for d in detections} == {2, 6, 7, 11, 12}  # yellow's front, red's and green's top and front
    assert camera.camera2world is not None
    world2camera = camera.camera2world.inverse()
    for detection in detections:
        marker = markers.markers[detection.marker_id]
        m = (world2camera @ tagged.object_pose(marker.obj) @ marker.marker2object).matrix()
        in_camera = marker_corners(marker.length_m) @ m[:3, :3].T + m[:3, 3]
        projected = in_camera @ camera.k.T
        pixels = projected[:, :2] / projected[:, 2:]
        assert np.abs(pixels - detection.corners_px).max() < 1.0


def _scatter(cell: Cell, rng: np.random.Generator) -> None:
    for i, name in enumerate(CUBES):
        yaw = Rotation.from_euler("z", rng.uniform(-45.0, 45.0), degrees=True).as_quat()
        x, y = 0.40 + rng.uniform(-0.05, 0.05), -0.15 + 0.15 * i + rng.uniform(-0.03, 0.03)
        cell.place_by_hand(name, Pose((x, y, 0.025), (yaw[0], yaw[1], yaw[2], yaw[3])))


def test_rendered_cubes_at_0_6_m_are_located_within_5_mm_and_3_degrees(tagged: Cell) -> None:
    rng = np.random.default_rng(11)
    eye = tagged.data.cam_xpos[tagged.model.camera("aruco").id]
    errors_m, errors_deg = [], []
    for _ in range(12):
        _scatter(tagged, rng)
        seen = observe_scene(tagged).observation.poses
        for name in CUBES:
            truth = tagged.object_pose(name)
            assert 0.55 < np.linalg.norm(np.subtract(truth.position, eye)) < 0.7
            errors_m.append(seen[name].distance_to(truth))
            errors_deg.append(np.degrees(seen[name].angle_to(truth)))
    tagged.reset()
    assert max(errors_m) < 0.005
    assert max(errors_deg) < 3.0
    assert np.mean(errors_m) < 0.0025


def test_a_tower_seen_edge_on_is_located_from_its_front_tags_only() -> None:
    init = scene_of(*tower_poses(CUBES, "spot_1"), source="tower")
    cell = Cell.from_scene(init, CellConfig(aruco=ArucoConfig()))
    seen = observe_scene(cell).observation
    assert seen.poses["gripper"] == cell.gripper_pose()  # the TCP is the robot's
    for name in CUBES:
        assert seen.poses[name].distance_to(cell.object_pose(name)) < 0.005
        assert np.degrees(seen.poses[name].angle_to(cell.object_pose(name))) < 3.0


def _detection(normal_in_camera: tuple[float, float, float]) -> Detection:
    z = np.asarray(normal_in_camera, dtype=float)
    x = np.cross([0.0, 1.0, 0.0], z)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x / np.linalg.norm(x), np.cross(z, x / np.linalg.norm(x)), z, (0, 0, 0.6)
    return Detection(1, Pose.from_matrix(m), 0.0, np.zeros((4, 2)))


def test_tags_seen_almost_edge_on_are_set_aside() -> None:
    head_on = _detection((0.0, 0.0, -1.0))
    oblique = _detection((np.sin(np.radians(60)), 0.0, -np.cos(np.radians(60))))
    edge_on = _detection((np.sin(np.radians(80)), 0.0, -np.cos(np.radians(80))))
    assert facing_camera([head_on, oblique, edge_on]) == [head_on, oblique]


def test_sensor_noise_needs_an_rng(tagged: Cell) -> None:
    with pytest.raises(ValueError, match="sensor noise needs an rng"):
        CameraRecorder(tagged, pixel_noise=1.0)


def _essence(skill: Skill) -> tuple[list[str], str, str | None]:
    return format_action(skill), skill.frame.branch, skill.frame.node


def test_skills_learned_through_the_camera_equal_those_from_ground_truth(tmp_path: Path) -> None:
    taught = teach_through_camera(tmp_path / "camera.jsonl", tmp_path / "truth.jsonl", np.random.default_rng(3))
    assert list(taught.skills) == ["unstack", "place", "pick", "stack"]
    assert [_essence(s) for s in taught.skills.values()] == [_essence(s) for s in taught.truth.values()]
    assert [s.frame.branch for s in taught.skills.values()] == ["grasped", "released", "grasped", "released"]
    frames = read_log(tmp_path / "camera.jsonl").frames
    assert taught.timing.frames == len(frames) > 100  # 10 Hz over the whole demonstration
    truth = {round(f.t_s, 3): f for f in read_log(tmp_path / "truth.jsonl").frames}
    errors = [
        frame.poses[name].distance_to(truth[round(frame.t_s, 3)].poses[name])
        for frame in frames
        if round(frame.t_s, 3) in truth
        for name in CUBES
        if name in frame.poses
    ]
    assert len(errors) > 100
    assert np.percentile(errors, 95) < 0.005
    seen = sum(len([n for n in CUBES if n in f.poses]) for f in frames)
    assert seen >= 0.98 * 3 * len(frames)


def test_demo_with_camera_reaches_the_goal_and_leaves_usable_camera_files(tmp_path: Path) -> None:
    out = tmp_path / "demo"
    assert main(["demo", "--camera", "--no-images", "--out", str(out), "--seed", "1"]) == 0
    camera, markers = load_camera(out / "camera.yaml"), load_markers(out / "markers.yaml")
    assert len(markers.markers) == 16
    assert json_steps(out / "plan" / "plan.json") == 6
    # the written files work with `onedemo record` on frames of the same camera
    header, poses = paper_cell()
    cell = Cell(header, poses, config=CellConfig(aruco=ArucoConfig()))
    frames = tmp_path / "frames"
    frames.mkdir()
    with CameraRenderer(cell) as renderer:
        cv2.imwrite(str(frames / "frame_000.png"), renderer.grey(cell))
    log = tmp_path / "recorded.jsonl"
    args = ["record", "--camera", str(out / "camera.yaml"), "--markers", str(out / "markers.yaml")]
    assert main([*args, "--images", str(frames), "--out", str(log)]) == 0
    recorded = read_log(log).frames[0].poses
    assert camera.camera2world is not None
    for name in ("red", "green"):
        assert recorded[name].distance_to(cell.object_pose(name)) < 0.005


def json_steps(path: Path) -> int:
    import json

    return len(json.loads(path.read_text(encoding="utf-8"))["steps"])
