"""Nodes of the scene and what a sensor reports about them at one instant.

A node is the gripper, a spot (a flat region of the table) or an object of some class. Its ``kind`` says
which of the three it is; its ``cls`` is the class given in the header (``cube``, ``cylinder``, …), which
becomes the node's PDDL type. An :class:`Observation` y_k is what the update function h reads: the poses
seen at time ``t_s`` and the gripper state.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Never

from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.jsonfile import JsonValue

GRIPPER = "gripper"
SPOT = "spot"
OBJECT = "object"
KINDS = (GRIPPER, OBJECT, SPOT)


def _empty() -> Mapping[str, Never]:
    return FrozenMap({})


@dataclass(frozen=True)
class Node:
    """A node of the semantic network.

    Attributes:
        name: Unique name as the user or camera gave it (any characters).
        cls: The class: ``gripper``, ``spot`` or any object class.
        size_m: Full extent ``(sx, sy, sz)`` of the node's box in its own frame; zeros for the gripper.
    """

    name: str
    cls: str
    size_m: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def kind(self) -> str:
        """``gripper``, ``spot`` or ``object``."""
        if self.cls == GRIPPER:
            return GRIPPER
        if self.cls == SPOT:
            return SPOT
        return OBJECT


@dataclass(frozen=True)
class Header:
    """What a log or scene file says about the cell before any frame.

    Attributes:
        table_z: Height of the table top in metres.
        nodes: Every node, in the order of the file.
        fixed_poses: Poses given in the header (static nodes such as spots).
        robot: The optional ``robot`` object of the file.
        meta: The optional ``meta`` object of the file.
    """

    table_z: float
    nodes: tuple[Node, ...]
    fixed_poses: Mapping[str, Pose] = field(default_factory=_empty)
    robot: Mapping[str, JsonValue] = field(default_factory=_empty)
    meta: Mapping[str, JsonValue] = field(default_factory=_empty)

    def node(self, name: str) -> Node:
        """The node called ``name``; raises ``KeyError`` when there is none."""
        for node in self.nodes:
            if node.name == name:
                return node
        raise KeyError(name)

    @property
    def gripper(self) -> Node:
        """The one gripper of the cell."""
        return next(node for node in self.nodes if node.kind == GRIPPER)


@dataclass(frozen=True)
class Observation:
    """Sensing data y_k: the poses observed at ``t_s`` (a subset of the nodes) and the gripper state."""

    t_s: float
    poses: Mapping[str, Pose]
    gripper_closed: bool
