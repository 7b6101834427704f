"""Node geometry as numpy arrays, the input of every relation measure.

The update function evaluates each spatial relation over all ordered node pairs at once, so the poses of
the N nodes in the network are stacked into arrays: centre positions (N, 3), rotations (N, 3, 3), full
sizes (N, 3) and the half extents of each node's world-axis-aligned bounding box (N, 3), from which the
bottom, the top and the xy footprint of a node follow.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from onedemo.geometry import Pose
from onedemo.scene.model import Node

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.intp]


@dataclass(frozen=True)
class SceneArrays:
    """The geometry of the N nodes of a network, stacked.

    Attributes:
        nodes: The nodes, in array order.
        position: Centres in the world frame, (N, 3) metres.
        rotation: Rotations node2world, (N, 3, 3).
        size: Full extents in the node frame, (N, 3) metres.
        half: Half extents of the world-axis-aligned bounding box, (N, 3) metres.
        table_z: Height of the table top.
        gripper_closed: The gripper state.
    """

    nodes: tuple[Node, ...]
    position: FloatArray
    rotation: FloatArray
    size: FloatArray
    half: FloatArray
    table_z: float
    gripper_closed: bool

    @classmethod
    def build(
        cls, nodes: Sequence[Node], poses: Mapping[str, Pose], table_z: float, gripper_closed: bool
    ) -> SceneArrays:
        """Stacks the geometry of ``nodes`` (each must have a pose)."""
        n = len(nodes)
        position = np.zeros((n, 3))
        rotation = np.zeros((n, 3, 3))
        size = np.zeros((n, 3))
        for i, node in enumerate(nodes):
            pose = poses[node.name]
            position[i] = pose.position
            rotation[i] = pose.rotation()
            size[i] = node.size_m
        half = np.einsum("nij,nj->ni", np.abs(rotation), size / 2.0)
        return cls(tuple(nodes), position, rotation, size, half, table_z, gripper_closed)

    @property
    def bottom(self) -> FloatArray:
        """Z of each node's lowest point."""
        return np.asarray(self.position[:, 2] - self.half[:, 2])

    @property
    def top(self) -> FloatArray:
        """Z of each node's highest point."""
        return np.asarray(self.position[:, 2] + self.half[:, 2])
