"""Outlier filtering of the object poses a camera reports over a recording.

Each object's sightings form a track, filtered in three passes:

1. **Reprojection gate**: a sighting whose marker corners are reprojected worse than ``max_reprojection_px`` is
   dropped (a mis-detected or badly blurred tag).
2. **Jump gate**: a sighting farther than ``max_jump_m + max_speed_m_s * dt`` from the last accepted one, or turned
   by more than ``max_turn_deg``, is held back as a suspect (a wrong id, or the flipped solution of the planar pose
   ambiguity). If ``reacquire`` suspects in a row agree with each other (within the same gates) the object really
   moved while unseen: the track restarts at the first of them; otherwise they are dropped.
3. **Median**: each accepted position is replaced by the component-wise median of the accepted positions in a
   centred window of ``median_window`` samples (narrowed at the ends of the track to stay symmetric), and the
   orientation by the window's medoid quaternion (the one with the least summed angle to the others). This removes
   single-frame spikes and corner jitter without the lag of a causal filter; the recording is filtered once it is
   complete.

A dropped sighting simply leaves the object out of that frame: docs/formats.md says it keeps its last state.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from onedemo.geometry import Pose


@dataclass(frozen=True)
class FilterSettings:
    """Thresholds of the outlier filter (see the module docstring)."""

    max_reprojection_px: float = 3.0
    max_jump_m: float = 0.05
    max_speed_m_s: float = 1.5
    max_turn_deg: float = 45.0
    reacquire: int = 3
    median_window: int = 3


@dataclass(frozen=True)
class Sample:
    """One sighting of one object: time, pose in the world, reprojection error."""

    t_s: float
    pose: Pose
    reprojection_px: float = 0.0


@dataclass(frozen=True)
class TrackReport:
    """How many sightings of one object each pass kept or dropped."""

    seen: int
    kept: int
    dropped_reprojection: int
    dropped_jumps: int


def filter_track(samples: Sequence[Sample], settings: FilterSettings) -> tuple[list[Sample], TrackReport]:
    """Filters one object's sightings (in time order) and says what was dropped."""
    gated = [s for s in samples if s.reprojection_px <= settings.max_reprojection_px]
    accepted = _reject_jumps(gated, settings)
    smoothed = _median(accepted, settings.median_window)
    report = TrackReport(len(samples), len(smoothed), len(samples) - len(gated), len(gated) - len(accepted))
    return smoothed, report


def _agrees(a: Sample, b: Sample, settings: FilterSettings) -> bool:
    reach = settings.max_jump_m + settings.max_speed_m_s * abs(b.t_s - a.t_s)
    turn = np.degrees(a.pose.angle_to(b.pose))
    return a.pose.distance_to(b.pose) <= reach and turn <= settings.max_turn_deg


def _reject_jumps(samples: Sequence[Sample], settings: FilterSettings) -> list[Sample]:
    accepted: list[Sample] = []
    suspects: list[Sample] = []
    for sample in samples:
        if not accepted or _agrees(accepted[-1], sample, settings):
            accepted.append(sample)
            suspects = []
            continue
        if suspects and not _agrees(suspects[-1], sample, settings):
            suspects = []
        suspects.append(sample)
        if len(suspects) >= settings.reacquire:
            accepted.extend(suspects)
            suspects = []
    return accepted


def _median(samples: Sequence[Sample], window: int) -> list[Sample]:
    if window <= 1 or len(samples) < 3:
        return list(samples)
    half = window // 2
    positions = np.array([s.pose.position for s in samples])
    rotations = Rotation.from_quat([s.pose.quaternion for s in samples])
    out = []
    for i, sample in enumerate(samples):
        reach = min(half, i, len(samples) - 1 - i)  # symmetric, so a steady motion is not biased at the ends
        lo, hi = i - reach, i + reach + 1
        position = np.median(positions[lo:hi], axis=0)
        group = rotations[lo:hi]
        spread = [np.sum((group[j].inv() * group).magnitude()) for j in range(len(group))]
        quat = group[int(np.argmin(spread))].as_quat()
        out.append(Sample(sample.t_s, Pose.from_list([*position, *quat]), sample.reprojection_px))
    return out
