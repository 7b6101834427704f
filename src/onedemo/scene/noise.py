"""Camera-like perception noise on observed poses.

A noisy observation of a pose moves its position by Gaussian noise of σ ``position_m`` per axis and turns its
orientation by a random rotation vector of σ ``rotation_rad`` per axis; a whole detection is dropped with
probability ``drop`` (the node then keeps its last state in the network). The source of randomness is passed in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from onedemo.geometry import Pose


@dataclass(frozen=True)
class Noise:
    """Camera-like perception noise: σ of position (m) and rotation (rad), fraction of dropped detections."""

    position_m: float = 0.002
    rotation_rad: float = float(np.deg2rad(1.0))
    drop: float = 0.02


def jitter(pose: Pose, noise: Noise, rng: np.random.Generator) -> Pose:
    """The pose moved by Gaussian position noise and a small random rotation."""
    position = np.asarray(pose.position) + rng.normal(0.0, noise.position_m, 3)
    delta = Rotation.from_rotvec(rng.normal(0.0, noise.rotation_rad, 3))
    quat = (delta * Rotation.from_quat(pose.quaternion)).as_quat()
    return Pose.from_list([*position, *quat])
