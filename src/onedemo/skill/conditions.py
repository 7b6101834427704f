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

The default method (:data:`DEFAULT`) keeps these rules and adds one: the gripper, the agent of every skill, is
always a node of interest. A whole pick-and-place leaves the gripper empty at both ends, so under the paper's
rules the gripper is in no changed triplet and ``is_gripper_empty`` (in Π=) never becomes a precondition; the
planner then uses the skill while the gripper holds another cube. With the agent a node of interest,
ε_NoI(Π=) keeps ``is_gripper_empty(g)``. A skill that grasps or releases has the gripper in Π± already, so
atomic demonstrations give the same conditions under both methods.

Symbolic trajectories (:mod:`onedemo.traces`) name the objects an action takes: every labelled object the caller
passes (and every constant of the domain) is a node of interest, as the gripper is under the default method; a
demonstration passes none. ``board(f0, p2)`` only adds ``boarded(p2)``; with ``f0`` a node of interest,
``lift_at(f0)`` and ``origin(p2, f0)`` (in Π=) become preconditions, as the planner needs them to be.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass
from typing import Literal

from onedemo.scene.network import Triplet
from onedemo.skill.diff import PiSets
from onedemo.skill.model import MethodName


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
    """How a skill is extracted: the paper's rules, onedemo's default that extends them, or a Table 2 ablation.

    Attributes:
        name: ``paper`` or ``default``, recorded in every skill the method learns.
        effects: Effects from Π+ and Π−, or from Π+ only.
        preconditions: Π− ∪ ε_NoI(Π=), Π− only, or all of Π_k.
        frame: The Fig. 5 decision tree, or the nearest node (PR2 PbD).
        agent: The gripper is always a node of interest (the agent takes part in every skill).
        piecewise: A segment that grasps and releases keeps one skill whose motion is stored per part, each
            part in the frame Fig. 5 picks for it.
        refine: A further demonstration of a known skill (the same effects up to renaming) refines it
            (:mod:`onedemo.skill.refine`) instead of adding a copy.
    """

    name: MethodName = "paper"
    effects: Literal["plus_minus", "plus_only"] = "plus_minus"
    preconditions: Literal["noi", "minus_only", "all"] = "noi"
    frame: Literal["tree", "nearest"] = "tree"
    agent: bool = False
    piecewise: bool = False
    refine: bool = False

    @property
    def label(self) -> str:
        """A short name for reports."""
        return f"effects={self.effects},pre={self.preconditions},frame={self.frame}"


PAPER = Method()
"""The paper's rules exactly (section 2)."""

DEFAULT = Method(name="default", agent=True, piecewise=True, refine=True)
"""onedemo's default: the paper's rules, the gripper always a node of interest, non-atomic motion piecewise,
further demonstrations refining known skills."""

METHODS: dict[MethodName, Method] = {"default": DEFAULT, "paper": PAPER}
"""The methods a user can choose, by name."""


def nodes_of_interest(pi: PiSets) -> frozenset[str]:
    """NoI: every node of a triplet in Π+ ∪ Π−."""
    return frozenset(node for triplet in pi.changed for node in triplet.nodes)


def conditions(
    pi: PiSets, method: Method = PAPER, agent: str | None = None, labelled: Collection[str] = ()
) -> Conditions:
    """The grounded preconditions and effects of a skill from its Π sets.

    Args:
        pi: The Π sets.
        method: The paper's rule by default; the default method or an alternative of Table 2.
        agent: The gripper's node, a node of interest whenever ``method.agent``.
        labelled: The objects an action label names (and the domain's constants), always nodes of interest; none
            for a demonstration.
    """
    noi = nodes_of_interest(pi) | frozenset(labelled)
    if method.agent and agent is not None:
        noi = noi | {agent}
    if method.preconditions == "noi":
        invariant = frozenset(t for t in pi.same if set(t.nodes) <= noi)
    elif method.preconditions == "all":
        invariant = pi.same
        noi = noi | frozenset(n for t in pi.same for n in t.nodes)
    else:
        invariant = frozenset()
    delete = pi.minus if method.effects == "plus_minus" else frozenset()
    return Conditions(noi, pi.minus, invariant, pi.plus, delete)
