"""Node geometry as numpy arrays, the input of every relation measure.

The update function evaluates each spatial relation over the candidate node pairs at once, so the poses of
the N nodes in the network are stacked into arrays: centre positions (N, 3), rotations (N, 3, 3), full
sizes (N, 3) and the half extents of each node's world-axis-aligned bounding box (N, 3), from which the
bottom, the top, the xy box corners and the xy footprint of a node follow. The measures read them one
column at a time (``x``, ``low_x``, …: contiguous (N,) arrays made once per update): gathering K pairs of one
column is several times faster than gathering K row slices, and gives the same numbers.

What does not change while the nodes stay the same — their order, index, sizes — is a :class:`Layout`, made
once and carried from one update to the next. :meth:`SceneArrays.stack` then rebuilds only the rows of the
poses that changed: a pose that is the very object of the previous update keeps its row, a few changed ones
are written one by one, many are converted all at once. Every row holds exactly the numbers a stack from
scratch gives (the same floating-point operations in the same order).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from onedemo.geometry import Pose
from onedemo.scene.model import Node

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.intp]

_ONE_BY_ONE = 8
"""Up to this many changed poses are converted one by one; more at once with numpy."""


@dataclass(frozen=True, eq=False)
class Layout:
    """The nodes of a network in array order, with what follows from them alone.

    Attributes:
        nodes: The nodes, in array order.
        index: Array row of each node, by name.
        size: Full extents in the node frame, (N, 3) metres.
        cache: Per-layout results of the update (candidate pairs by kinds), filled as they are needed.
    """

    nodes: tuple[Node, ...]
    index: Mapping[str, int]
    size: FloatArray
    cache: dict[object, object] = field(default_factory=dict)

    @classmethod
    def of(cls, nodes: Sequence[Node]) -> Layout:
        """The layout of ``nodes``, in that order."""
        size = np.array([node.size_m for node in nodes], dtype=float).reshape(len(nodes), 3)
        return cls(tuple(nodes), {node.name: i for i, node in enumerate(nodes)}, size)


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
    def stack(
        cls,
        layout: Layout,
        poses: Sequence[Pose],
        table_z: float,
        gripper_closed: bool,
        previous: tuple[SceneArrays, Sequence[int]] | None = None,
    ) -> SceneArrays:
        """Stacks ``poses`` (one per node of ``layout``, in its order), reusing the rows of unchanged poses.

        Args:
            layout: The nodes.
            poses: The pose of each node, in layout order.
            table_z: Height of the table top.
            gripper_closed: The gripper state.
            previous: The arrays of the previous update over the same layout and the rows whose pose
                changed since, if any.

        Returns:
            The same arrays as a stack with no ``previous``.
        """
        n = len(layout.nodes)
        if previous is None:
            changed: Sequence[int] = range(n)
            position, rotation = np.zeros((n, 3)), np.zeros((n, 3, 3))
        else:
            arrays, changed = previous
            position, rotation = arrays.position.copy(), arrays.rotation.copy()
        if len(changed) > _ONE_BY_ONE:
            rows = np.array(changed, dtype=np.intp)
            position[rows] = [poses[i].position for i in changed]
            rotation[rows] = _rotations(np.array([poses[i].quaternion for i in changed], dtype=float))
        else:
            for i in changed:
                position[i] = poses[i].position
                rotation[i] = poses[i].rotation()
        half = _half(rotation, layout.size)
        return cls(layout.nodes, position, rotation, layout.size, half, table_z, gripper_closed)

    @cached_property
    def bottom(self) -> FloatArray:
        """Z of each node's lowest point."""
        return np.asarray(self.position[:, 2] - self.half[:, 2])

    @cached_property
    def top(self) -> FloatArray:
        """Z of each node's highest point."""
        return np.asarray(self.position[:, 2] + self.half[:, 2])

    @cached_property
    def footprint(self) -> FloatArray:
        """Quarter of the area of each node's xy box: the product of its x and y half extents, (N,)."""
        return np.asarray(np.prod(self.half[:, :2], axis=1))

    @cached_property
    def x(self) -> FloatArray:
        """X of each centre, (N,) contiguous: a gather of one column is several times faster than of a row slice."""
        return np.ascontiguousarray(self.position[:, 0])

    @cached_property
    def y(self) -> FloatArray:
        """Y of each centre, (N,)."""
        return np.ascontiguousarray(self.position[:, 1])

    @cached_property
    def z(self) -> FloatArray:
        """Z of each centre, (N,)."""
        return np.ascontiguousarray(self.position[:, 2])

    @cached_property
    def low_x(self) -> FloatArray:
        """X of the low corner of each node's world-axis-aligned box, (N,)."""
        return np.asarray(self.x - self.half[:, 0])

    @cached_property
    def low_y(self) -> FloatArray:
        """Y of the low corner, (N,)."""
        return np.asarray(self.y - self.half[:, 1])

    @cached_property
    def high_x(self) -> FloatArray:
        """X of the high corner, (N,)."""
        return np.asarray(self.x + self.half[:, 0])

    @cached_property
    def high_y(self) -> FloatArray:
        """Y of the high corner, (N,)."""
        return np.asarray(self.y + self.half[:, 1])

    @cached_property
    def xy_extent(self) -> float:
        """The largest absolute x or y of any box corner (the scale of the rounding in a box gap)."""
        corners = (self.low_x, self.low_y, self.high_x, self.high_y)
        return float(max(np.abs(c).max(initial=0.0) for c in corners))


def _half(rotation: FloatArray, size: FloatArray) -> FloatArray:
    """Half extents of each node's world-axis-aligned box: ``Σ_j |R_ij| size_j / 2``, summed over j left to right.

    The order of the sum is the one of :class:`~onedemo.scene.geometry_rows.Row` (``einsum`` adds the terms in
    another order, which may differ in the last bit and so flip a fact at a threshold between the evaluators).
    """
    magnitude, half_size = np.abs(rotation), size / 2.0
    return np.asarray(
        magnitude[:, :, 0] * half_size[:, None, 0]
        + magnitude[:, :, 1] * half_size[:, None, 1]
        + magnitude[:, :, 2] * half_size[:, None, 2]
    )


def _rotations(q: FloatArray) -> FloatArray:
    """Rotation matrices of unit quaternions xyzw, (M, 4) -> (M, 3, 3): :meth:`Pose.rotation`, term for term."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    out = np.empty((len(q), 3, 3))
    out[:, 0, 0] = 1 - 2 * (y * y + z * z)
    out[:, 0, 1] = 2 * (x * y - z * w)
    out[:, 0, 2] = 2 * (x * z + y * w)
    out[:, 1, 0] = 2 * (x * y + z * w)
    out[:, 1, 1] = 1 - 2 * (x * x + z * z)
    out[:, 1, 2] = 2 * (y * z - x * w)
    out[:, 2, 0] = 2 * (x * z - y * w)
    out[:, 2, 1] = 2 * (y * z + x * w)
    out[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return out
