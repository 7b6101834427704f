"""A camera-like view of the cell: the exact state with perception noise and dropped detections.

Each observed node's position gets Gaussian noise of σ ``position_m`` per axis and its orientation a random
rotation vector of σ ``rotation_rad`` per axis (the noise model of :class:`onedemo.demo.synthetic.Noise`); each
detection is dropped with probability ``drop``, so the node keeps its last pose in the network, as DESIGN.md §3
says for a node missing from a frame. The gripper state is the robot's own signal and is never dropped.
"""

from __future__ import annotations

from types import MappingProxyType

import numpy as np
from scipy.spatial.transform import Rotation

from onedemo.demo.synthetic import Noise
from onedemo.geometry import Pose
from onedemo.scene.model import Observation
from onedemo.sim.cell import Cell


def observe(cell: Cell, noise: Noise | None, rng: np.random.Generator | None) -> Observation:
    """What the camera reports now: the cell's exact observation, perturbed when ``noise`` is given.

    Args:
        cell: The cell.
        noise: Perception noise, or ``None`` for the exact state.
        rng: Source of the noise; required when ``noise`` is given.

    Returns:
        The observation.
    """
    exact = cell.observation()
    if noise is None:
        return exact
    if rng is None:
        raise ValueError("a noisy camera needs an rng")
    seen: dict[str, Pose] = {}
    for name in sorted(exact.poses):
        if rng.random() < noise.drop:
            continue
        seen[name] = jitter(exact.poses[name], noise, rng)
    return Observation(exact.t_s, MappingProxyType(seen), exact.gripper_closed)


def jitter(pose: Pose, noise: Noise, rng: np.random.Generator) -> Pose:
    """The pose moved by Gaussian position noise and a small random rotation."""
    position = np.asarray(pose.position) + rng.normal(0.0, noise.position_m, 3)
    delta = Rotation.from_rotvec(rng.normal(0.0, noise.rotation_rad, 3))
    quat = (delta * Rotation.from_quat(pose.quaternion)).as_quat()
    return Pose.from_list([*position, *quat])
