"""Camera-like perception noise on observed poses.

A noisy observation of a pose moves its position by Gaussian noise of σ ``position_m`` per axis and turns its
orientation by a random rotation vector of σ ``rotation_rad`` per axis; a whole detection is dropped with
probability ``drop`` (the node then keeps its last state in the network). The source of randomness is passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from onedemo.geometry import Pose, quaternion_product


@dataclass(frozen=True)
class Noise:
    """Camera-like perception noise: σ of position (m) and rotation (rad), fraction of dropped detections."""

    position_m: float = 0.002
    rotation_rad: float = float(np.deg2rad(1.0))
    drop: float = 0.02


def jitter(pose: Pose, noise: Noise, rng: np.random.Generator) -> Pose:
    """The pose moved by Gaussian position noise and a small random rotation (applied in the parent frame).

    The rotation vector's quaternion multiplies the pose's from the left, written out in plain floats (this runs
    for every object of every noisy frame of the study's demonstrations).
    """
    dx, dy, dz = rng.normal(0.0, noise.position_m, 3).tolist()
    rx, ry, rz = rng.normal(0.0, noise.rotation_rad, 3).tolist()
    angle = math.sqrt(rx * rx + ry * ry + rz * rz)
    # sin(θ/2)/θ, by its series near 0 as scipy's from_rotvec takes it
    scale = 0.5 - angle * angle / 48 + angle**4 / 3840 if angle <= 1e-3 else math.sin(angle / 2) / angle
    quat = quaternion_product((rx * scale, ry * scale, rz * scale, math.cos(angle / 2)), pose.quaternion)
    x, y, z = pose.position
    return Pose.from_list([x + dx, y + dy, z + dz, *quat])
