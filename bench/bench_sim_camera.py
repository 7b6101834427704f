"""Frames per second of the simulated ArUco camera at 1280x720: MuJoCo rendering, detection, and both in a recording.

Three measurements on the paper's cell with tagged cubes (:mod:`onedemo.sim.aruco`), each timed with
``time.perf_counter`` in one process: rendering the fixed camera to a grey image (one reused offscreen context,
no shadows, reflections or skybox), detecting and locating the tags of one rendered frame
(:class:`~onedemo.vision.detect.MarkerDetector`, :func:`~onedemo.vision.detect.locate`), and the whole taught
demonstration recorded through the camera at 10 Hz (:func:`onedemo.app.scenarios.teach_through_camera`: physics,
teacher, rendering, detection, filtering, learning), with the mean and largest position error of the cubes against
the exact log. Also the cost of building a tagged cell (texture generation included). Run
``python bench/bench_sim_camera.py [--frames N]``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from onedemo.app.scenarios import teach_through_camera
from onedemo.demo.log import read_log
from onedemo.scene.cells import paper_cell
from onedemo.sim.aruco import ArucoConfig, marker_map
from onedemo.sim.aruco_camera import CameraRenderer, camera_of
from onedemo.sim.aruco_recorder import facing_camera
from onedemo.sim.cell import Cell
from onedemo.sim.mjcf import CellConfig
from onedemo.sim.render import RenderError
from onedemo.vision.detect import MarkerDetector, locate


def frames(count: int) -> tuple[float, float]:
    """Seconds per rendered frame and per detected frame."""
    header, poses = paper_cell()
    cell = Cell(header, poses, config=CellConfig(aruco=ArucoConfig()))
    camera = camera_of(cell)
    markers = marker_map(header, ArucoConfig())
    detector = MarkerDetector(markers, camera)
    assert camera.camera2world is not None
    with CameraRenderer(cell) as renderer:
        image = renderer.grey(cell)
        start = time.perf_counter()
        for _ in range(count):
            image = renderer.grey(cell)
        render_s = (time.perf_counter() - start) / count
    start = time.perf_counter()
    for _ in range(count):
        found = locate(facing_camera(detector.detect(image)), markers, camera.camera2world, camera)
    detect_s = (time.perf_counter() - start) / count
    assert set(found) == {"yellow", "red", "green"}, found
    return render_s, detect_s


def recording(folder: Path) -> tuple[int, float, float, float, float]:
    """Frames, wall seconds, simulated seconds, mean and largest cube error (m) of a demonstration via the camera."""
    start = time.perf_counter()
    taught = teach_through_camera(folder / "camera.jsonl", folder / "truth.jsonl", np.random.default_rng(0))
    wall = time.perf_counter() - start
    seen = read_log(folder / "camera.jsonl").frames
    truth = {round(f.t_s, 3): f for f in read_log(folder / "truth.jsonl").frames}
    errors = [
        f.poses[n].distance_to(truth[round(f.t_s, 3)].poses[n])
        for f in seen
        if round(f.t_s, 3) in truth
        for n in ("yellow", "red", "green")
        if n in f.poses
    ]
    return taught.timing.frames, wall, seen[-1].t_s, float(np.mean(errors)), float(np.max(errors))


def main() -> None:
    """Prints the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=30, help="frames per timing")
    args = parser.parse_args()
    start = time.perf_counter()
    Cell(*paper_cell(), config=CellConfig(aruco=ArucoConfig()))
    print(f"build a tagged cell (16 textures + MJCF + compile + settle): {(time.perf_counter() - start) * 1000:.0f} ms")
    try:
        render_s, detect_s = frames(args.frames)
    except RenderError as err:
        print(f"rendering unavailable: {err}")
        return
    print(f"{'1280x720 step':<36} {'ms/frame':>9} {'frames/s':>9}")
    for name, seconds in (
        ("render (MuJoCo, grey)", render_s),
        ("detect + locate (3 cubes)", detect_s),
        ("render + detect + locate", render_s + detect_s),
    ):
        print(f"{name:<36} {seconds * 1000:>9.1f} {1 / seconds:>9.1f}")
    with tempfile.TemporaryDirectory() as tmp:
        count, wall, sim, mean, worst = recording(Path(tmp))
    print(
        f"demonstration through the camera at 10 Hz: {count} frames, {sim:.1f} s simulated in {wall:.1f} s wall "
        f"(physics, teacher, render, detect, filter, learn); cube error vs exact log: mean {mean * 1000:.1f} mm, "
        f"max {worst * 1000:.1f} mm"
    )


if __name__ == "__main__":
    main()
