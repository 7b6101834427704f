from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from onedemo.geometry import Pose
from onedemo.vision.tracks import FilterSettings, Sample, filter_track

NO_MEDIAN = FilterSettings(median_window=1)


def _track(xs: list[float], dt: float = 1 / 30) -> list[Sample]:
    return [Sample(i * dt, Pose((x, 0.0, 0.025))) for i, x in enumerate(xs)]


def test_a_single_frame_jump_is_dropped() -> None:
    kept, report = filter_track(_track([0.0, 0.001, 0.5, 0.002, 0.003]), NO_MEDIAN)
    assert [s.pose.position[0] for s in kept] == [0.0, 0.001, 0.002, 0.003]
    assert report.dropped_jumps == 1


def test_a_real_move_while_unseen_is_reacquired_after_three_agreeing_frames() -> None:
    kept, report = filter_track(_track([0.0, 0.0, 0.3, 0.3, 0.3, 0.3]), NO_MEDIAN)
    assert [s.pose.position[0] for s in kept] == [0.0, 0.0, 0.3, 0.3, 0.3, 0.3]
    assert report.dropped_jumps == 0


def test_a_flipped_orientation_is_dropped() -> None:
    flipped = Pose.from_list([0.0, 0.0, 0.025, *Rotation.from_euler("x", 70, degrees=True).as_quat()])
    samples = _track([0.0, 0.0, 0.0, 0.0])
    samples[2] = Sample(samples[2].t_s, flipped)
    kept, _ = filter_track(samples, NO_MEDIAN)
    assert all(s.pose.angle_to(Pose.identity()) < 1e-9 for s in kept)
    assert len(kept) == 3


def test_bad_reprojection_is_dropped() -> None:
    samples = [Sample(0.0, Pose((0, 0, 0))), Sample(0.1, Pose((0, 0, 0)), reprojection_px=9.0)]
    kept, report = filter_track(samples, FilterSettings())
    assert len(kept) == 1
    assert report.dropped_reprojection == 1


def test_median_removes_jitter_but_keeps_a_steady_track() -> None:
    rng = np.random.default_rng(3)
    xs = list(0.2 + rng.normal(0.0, 0.002, 60))
    xs[30] = 0.23  # a spike inside the jump gate
    kept, _ = filter_track(_track(xs), FilterSettings(median_window=5))
    smoothed = np.array([s.pose.position[0] for s in kept])
    assert abs(smoothed[30] - 0.2) < 0.004
    assert np.std(smoothed) < np.std(xs)
    assert [s.t_s for s in kept] == [s.t_s for s in _track(xs)]
