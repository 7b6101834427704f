"""Node geometry as plain Python floats, one row per node: the input of the per-pair measures.

In a cell of a few nodes a numpy call costs more than the arithmetic it does, so the per-pair evaluator
reads the geometry as Python floats: for each node its centre, its rotation (row-major,
:meth:`onedemo.geometry.Pose.rotation_rows`), its full size and the half extents of its
world-axis-aligned bounding box, ``half_i = Σ_j |R_ij| size_j / 2`` summed over j left to right as the numpy arrays are,
with the bottom, top, xy corners and footprint that follow. A node whose pose is the very object of the
previous update keeps its row.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

from onedemo.geometry import Pose
from onedemo.scene.geometry_arrays import Layout, SceneArrays
from onedemo.scene.model import Node

Rotation9 = tuple[float, float, float, float, float, float, float, float, float]
"""A rotation matrix row-major: ``(r00, r01, r02, r10, …, r22)``."""


class Row(NamedTuple):
    """One node's geometry (a tuple: made for every moved node in every update).

    Attributes:
        x: Centre, world frame, metres.
        y: Centre.
        z: Centre.
        rotation: node2world, row-major.
        size: Full extents in the node frame.
        hx: Half extent of the world-axis-aligned box along x.
        hy: Along y.
        hz: Along z.
    """

    x: float
    y: float
    z: float
    rotation: Rotation9
    size: tuple[float, float, float]
    hx: float
    hy: float
    hz: float

    @classmethod
    def of(cls, pose: Pose, size: tuple[float, float, float]) -> Row:
        """The row of a node of ``size`` at ``pose``."""
        x, y, z = pose.position
        r = pose.rotation_rows()
        sx, sy, sz = size[0] / 2.0, size[1] / 2.0, size[2] / 2.0
        return cls(
            x,
            y,
            z,
            r,
            size,
            abs(r[0]) * sx + abs(r[1]) * sy + abs(r[2]) * sz,
            abs(r[3]) * sx + abs(r[4]) * sy + abs(r[5]) * sz,
            abs(r[6]) * sx + abs(r[7]) * sy + abs(r[8]) * sz,
        )


@dataclass(frozen=True, eq=False)
class SceneRows:
    """The geometry of the N nodes of a network, one :class:`Row` per node in layout order.

    Attributes:
        layout: The nodes.
        poses: The pose of each node, in layout order (the rows were made from these very objects).
        rows: One row per node.
        table_z: Height of the table top.
        gripper_closed: The gripper state.
    """

    layout: Layout
    poses: tuple[Pose, ...]
    rows: tuple[Row, ...]
    table_z: float
    gripper_closed: bool

    @classmethod
    def stack(
        cls,
        layout: Layout,
        poses: Sequence[Pose],
        table_z: float,
        gripper_closed: bool,
        previous: tuple[SceneRows, Sequence[int]] | None = None,
    ) -> SceneRows:
        """The rows of ``poses`` (one per node of ``layout``, in its order).

        Args:
            layout: The nodes.
            poses: The pose of each node, in layout order.
            table_z: Height of the table top.
            gripper_closed: The gripper state.
            previous: The rows of the previous update over the same layout and the rows whose pose changed
                since, if any: only those are made anew.
        """
        sizes = _sizes(layout)
        if previous is None:
            rows = [Row.of(pose, size) for pose, size in zip(poses, sizes, strict=True)]
        else:
            rows = list(previous[0].rows)
            for i in previous[1]:
                rows[i] = Row.of(poses[i], sizes[i])
        return cls(layout, tuple(poses), tuple(rows), table_z, gripper_closed)

    @property
    def nodes(self) -> tuple[Node, ...]:
        """The nodes, in layout order."""
        return self.layout.nodes

    @cached_property
    def arrays(self) -> SceneArrays:
        """The same geometry as numpy arrays, for a user's measure (made when first read)."""
        return SceneArrays.stack(self.layout, self.poses, self.table_z, self.gripper_closed)


def _sizes(layout: Layout) -> tuple[tuple[float, float, float], ...]:
    """The nodes' full sizes as float triples (made once per layout)."""
    found = layout.cache.get("sizes")
    if not isinstance(found, tuple):
        found = tuple((float(a), float(b), float(c)) for a, b, c in layout.size.tolist())
        layout.cache["sizes"] = found
    return found
