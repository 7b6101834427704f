"""The Semantic Network G_k = (N_k, A_k, f_k) of the paper's Definition 1, as the set of triplets Π_k.

A :class:`Triplet` is one labelled arc ⟨η, μ, f(η, μ)⟩ (or a unary fact ⟨η, f(η)⟩): a label and the nodes it
relates, in order. A :class:`SemanticNetwork` is an immutable value holding the nodes seen so far, their
latest poses, the gripper state and Π_k; :func:`onedemo.scene.update.update` maps it to the next one.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.scene.model import Node


@dataclass(frozen=True, order=True)
class Triplet:
    """A labelled arc (or unary fact) of the network: ``label(nodes[0], nodes[1], …)``."""

    label: str
    nodes: tuple[str, ...]

    def __str__(self) -> str:
        return "(" + " ".join((self.label, *self.nodes)) + ")"


def _no_nodes() -> Mapping[str, Node]:
    return FrozenMap({})


def _no_poses() -> Mapping[str, Pose]:
    return FrozenMap({})


@dataclass(frozen=True)
class SemanticNetwork:
    """G_k: the nodes seen so far, their latest poses, the gripper state and the triplets Π_k.

    Attributes:
        t_s: Time of the observation the network reflects, in seconds.
        table_z: Height of the table top in metres.
        nodes: The nodes in the network (a node enters once it has a pose), by name.
        poses: The latest pose of every node in the network.
        gripper_closed: The latest gripper state.
        facts: Π_k, every triplet true at k, static type facts included.
    """

    t_s: float = 0.0
    table_z: float = 0.0
    nodes: Mapping[str, Node] = field(default_factory=_no_nodes)
    poses: Mapping[str, Pose] = field(default_factory=_no_poses)
    gripper_closed: bool = False
    facts: frozenset[Triplet] = frozenset()

    def holds(self, label: str, *nodes: str) -> bool:
        """Whether ``label(nodes…)`` is in Π_k."""
        return Triplet(label, nodes) in self.facts
