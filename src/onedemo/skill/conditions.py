"""Nodes of interest, preconditions and effects of a skill (the paper's sections 2.1 and 2.2).

The nodes of interest (NoI) are the nodes that appear in some triplet of Π+ ∪ Π−. The effects add Π+ and
delete Π−. The preconditions are Π− (a relation the skill destroys must have held) together with
ε_NoI(Π=): the invariant triplets *all* of whose nodes are nodes of interest (a unary triplet: its one
node). Invariants touching any other node are left out, which keeps a single demonstration from
over-specifying the skill.

:class:`Method` names the alternatives the paper compares in its Table 2, so that ablations run the same
code: effects from Π+ only (Alexandrova et al.), preconditions from Π− only (Liang et al.), preconditions
from all of Π_k (Diehl et al.), and frame = the nearest object within 0.4 m of the gripper, else the world
(the PR2 PbD rule), against the decision tree.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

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


@dataclass(frozen=True)
class Method:
    """How a skill is extracted: the paper's choices by default, the alternatives of Table 2 for ablations."""

    effects: Literal["plus_minus", "plus_only"] = "plus_minus"
    preconditions: Literal["noi", "minus_only", "all"] = "noi"
    frame: Literal["tree", "nearest"] = "tree"

    @property
    def label(self) -> str:
        """A short name for reports."""
        return f"effects={self.effects},pre={self.preconditions},frame={self.frame}"


PAPER = Method()


def nodes_of_interest(pi: PiSets) -> frozenset[str]:
    """NoI: every node of a triplet in Π+ ∪ Π−."""
    return frozenset(node for triplet in pi.changed for node in triplet.nodes)


def conditions(pi: PiSets, method: Method = PAPER) -> Conditions:
    """The grounded preconditions and effects of a skill from its Π sets.

    Args:
        pi: The Π sets.
        method: The paper's rule by default; an alternative of Table 2 for ablations.
    """
    noi = nodes_of_interest(pi)
    if method.preconditions == "noi":
        invariant = frozenset(t for t in pi.same if set(t.nodes) <= noi)
    elif method.preconditions == "all":
        invariant = pi.same
        noi = noi | frozenset(n for t in pi.same for n in t.nodes)
    else:
        invariant = frozenset()
    delete = pi.minus if method.effects == "plus_minus" else frozenset()
    return Conditions(noi, pi.minus, invariant, pi.plus, delete)
