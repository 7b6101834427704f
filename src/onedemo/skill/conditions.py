"""Nodes of interest, preconditions and effects of a skill (the paper's sections 2.1 and 2.2).

The nodes of interest (NoI) are the nodes that appear in some triplet of Π+ ∪ Π−. The effects add Π+ and
delete Π−. The preconditions are Π− (a relation the skill destroys must have held) together with
ε_NoI(Π=): the invariant triplets *all* of whose nodes are nodes of interest (a unary triplet: its one
node). Invariants touching any other node are left out, which keeps a single demonstration from
over-specifying the skill.
"""

from __future__ import annotations

from dataclasses import dataclass

from onedemo.scene.network import Triplet
from onedemo.skill.diff import PiSets


@dataclass(frozen=True)
class Conditions:
    """Grounded preconditions and effects, each literal with the Π set it came from."""

    noi: frozenset[str]
    pre_from_minus: frozenset[Triplet]
    pre_from_same: frozenset[Triplet]
    add: frozenset[Triplet]
    delete: frozenset[Triplet]

    @property
    def preconditions(self) -> frozenset[Triplet]:
        """Π− ∪ ε_NoI(Π=)."""
        return self.pre_from_minus | self.pre_from_same


def nodes_of_interest(pi: PiSets) -> frozenset[str]:
    """NoI: every node of a triplet in Π+ ∪ Π−."""
    return frozenset(node for triplet in pi.changed for node in triplet.nodes)


def conditions(pi: PiSets) -> Conditions:
    """The grounded preconditions and effects of a skill from its Π sets."""
    noi = nodes_of_interest(pi)
    invariant = frozenset(t for t in pi.same if set(t.nodes) <= noi)
    return Conditions(noi, pi.minus, invariant, pi.plus, pi.minus)
