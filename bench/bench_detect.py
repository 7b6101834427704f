"""ArUco detection frames per second at 1280x720: detect, estimate poses and locate the paper's four tagged parts.

The frames are rendered once beforehand (a tagged gripper and three cubes with top and front tags, seen from
0.65-0.9 m, with sensor noise), so only :meth:`MarkerDetector.detect` and :func:`locate` are timed. Also reports
the mean position error against the rendered truth. Run with ``python bench/bench_detect.py [--frames N]``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

from onedemo.geometry import Pose
from onedemo.vision.camera import Camera
from onedemo.vision.detect import MarkerDetector, locate
from onedemo.vision.markers import load_markers
from onedemo.vision.synthetic import default_intrinsics, look_at, render_markers

MARKERS = """\
dictionary: DICT_4X4_50
marker_length: 0.04
objects:
  - {name: gripper, class: gripper, markers: [{id: 0, length: 0.05, marker2object: [0, -0.06, -0.08, 1, 0, 0, 0]}]}
  - name: yellow
    class: cube
    size: [0.05, 0.05, 0.05]
    markers:
      - {id: 1, marker2object: [0, 0, 0.025, 0, 0, 0, 1]}
      - {id: 11, marker2object: [0, -0.025, 0, 0.7071068, 0, 0, 0.7071068]}
  - name: red
    class: cube
    size: [0.05, 0.05, 0.05]
    markers:
      - {id: 2, marker2object: [0, 0, 0.025, 0, 0, 0, 1]}
      - {id: 12, marker2object: [0, -0.025, 0, 0.7071068, 0, 0, 0.7071068]}
  - name: green
    class: cube
    size: [0.05, 0.05, 0.05]
    markers:
      - {id: 3, marker2object: [0, 0, 0.025, 0, 0, 0, 1]}
      - {id: 13, marker2object: [0, -0.025, 0, 0.7071068, 0, 0, 0.7071068]}
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--frames", type=int, default=200)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "markers.yaml"
        path.write_text(MARKERS, encoding="utf-8")
        markers = load_markers(path)
    camera2world = look_at(np.array([0.40, -0.50, 0.65]), np.array([0.40, 0.0, 0.15]), np.array([0.0, 0.0, 1.0]))
    camera = Camera.from_arrays((1280, 720), default_intrinsics(fov_deg=72.0), np.zeros(5), camera2world)
    rng = np.random.default_rng(0)
    scenes = []
    for _ in range(20):
        poses = {
            name: Pose((0.40 + rng.uniform(-0.05, 0.05), y + rng.uniform(-0.03, 0.03), 0.025))
            for name, y in (("yellow", -0.15), ("red", 0.0), ("green", 0.15))
        }
        poses["gripper"] = Pose((0.30 + rng.uniform(-0.05, 0.05), 0.0, 0.2), (1.0, 0.0, 0.0, 0.0))
        image = render_markers(camera, markers, poses, noise_sigma=2.0, rng=rng)
        scenes.append((poses, np.asarray(cv2.cvtColor(image, cv2.COLOR_GRAY2BGR), dtype=np.uint8)))
    detector = MarkerDetector(markers, camera)
    errors: list[float] = []
    found = 0
    start = time.perf_counter()
    for i in range(args.frames):
        truth, image = scenes[i % len(scenes)]
        located = locate(detector.detect(image), markers, camera2world, camera)
        found += len(located)
        errors.extend(located[name].object2world.distance_to(truth[name]) for name in located)
    elapsed = time.perf_counter() - start
    print(
        f"detection at 1280x720 (BGR input, {cv2.getNumThreads()} OpenCV threads): {args.frames / elapsed:.1f} frames/s"
    )
    print(
        f"  {found / args.frames:.2f} of 4 objects located per frame, "
        f"mean position error {1000 * np.mean(errors):.2f} mm"
    )


if __name__ == "__main__":
    main()
