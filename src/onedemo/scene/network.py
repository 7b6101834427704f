"""The Semantic Network G_k = (N_k, A_k, f_k) of the paper's Definition 1, as the set of triplets Π_k.

A :class:`Triplet` is one labelled arc ⟨η, μ, f(η, μ)⟩ (or a unary fact ⟨η, f(η)⟩): a label and the nodes it
relates, in order. A :class:`SemanticNetwork` is an immutable value holding the nodes seen so far, their
latest poses, the gripper state and Π_k; :func:`onedemo.scene.update.update` maps it to the next one.

Π_k may be given as a frozenset of triplets or as a :class:`FactSource`: the update function hands over its
truth matrices, and the triplets are made from them the first time ``facts`` is read (most networks of a long
demonstration are only the input of the next update and never are). Either way ``facts`` reads as the
frozenset, and equality, ``repr`` and :func:`dataclasses.replace` see only that.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Protocol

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


class FactSource(Protocol):
    """Π_k kept in another form (the update's truth matrices), made into triplets on demand."""

    def triplets(self) -> frozenset[Triplet]:
        """Π_k as triplets."""
        ...


class _Facts:
    """The ``facts`` field: stores a frozenset or a :class:`FactSource`, reads as the frozenset (made once)."""

    def __get__(self, network: object, owner: type | None = None) -> frozenset[Triplet]:
        if network is None:
            return frozenset()  # the field's default, as dataclasses ask for it
        state = network.__dict__
        made = state.get("_facts")
        if made is None:
            made = state["_facts_source"].triplets()
            state["_facts"] = made
        return made  # type: ignore[no-any-return]

    def __set__(self, network: object, value: frozenset[Triplet] | FactSource) -> None:
        if isinstance(value, frozenset):
            network.__dict__.update(_facts=value, _facts_source=None)
        else:
            network.__dict__.update(_facts=None, _facts_source=value)


def fact_source(network: SemanticNetwork) -> FactSource | None:
    """The source ``network``'s facts were given as, or ``None`` when they were given as triplets."""
    source: FactSource | None = network.__dict__.get("_facts_source")
    return source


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
        facts: Π_k, every triplet true at k, static type facts included (given as a frozenset or a
            :class:`FactSource`; always read as the frozenset).
    """

    t_s: float = 0.0
    table_z: float = 0.0
    nodes: Mapping[str, Node] = field(default_factory=_no_nodes)
    poses: Mapping[str, Pose] = field(default_factory=_no_poses)
    gripper_closed: bool = False
    facts: _Facts = _Facts()

    def holds(self, label: str, *nodes: str) -> bool:
        """Whether ``label(nodes…)`` is in Π_k."""
        return Triplet(label, nodes) in self.facts
