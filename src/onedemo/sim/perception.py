"""A camera-like view of the cell: the exact state with perception noise and dropped detections.

Each observed node's position gets Gaussian noise of σ ``position_m`` per axis and its orientation a random
rotation vector of σ ``rotation_rad`` per axis (the noise model of :class:`onedemo.scene.noise.Noise`); each
detection is dropped with probability ``drop``, so the node keeps its last pose in the network, as docs/formats.md
says for a node missing from a frame. The gripper state is the robot's own signal and is never dropped.
"""

from __future__ import annotations

import numpy as np

from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.scene.model import Observation
from onedemo.scene.noise import Noise, jitter
from onedemo.sim.cell import Cell


def perceive(cell: Cell, noise: Noise | None, rng: np.random.Generator | None) -> Observation:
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
    return Observation(exact.t_s, FrozenMap(seen), exact.gripper_closed)
