"""From a demonstrated segment to a skill: the paper's section 2 end to end.

For a segment with G_k, G_k+λ and D_s: compute Π+, Π−, Π= (:mod:`onedemo.skill.diff`) over the nodes
observed at both instants, then the nodes of interest, preconditions and effects
(:mod:`onedemo.skill.conditions`), lift them to typed parameters (:mod:`onedemo.skill.lift`), choose the
reference frame A with the decision tree of Fig. 5 (:mod:`onedemo.skill.frames`), express every waypoint in
A (gripper2frame = A⁻¹ · gripper2world) and record where each moved object of interest ends up in A. The
result carries its provenance.
"""

from __future__ import annotations

from collections.abc import Collection
from pathlib import Path

from onedemo.demo.segment import Segment
from onedemo.names import CODE_RESERVED
from onedemo.scene.model import OBJECT
from onedemo.scene.network import Triplet
from onedemo.skill.conditions import PAPER, Method, conditions
from onedemo.skill.diff import pi_sets
from onedemo.skill.frames import held_object, nearest_frame, select_frame
from onedemo.skill.lift import lift
from onedemo.skill.model import FramedWaypoint, MovedObject, Provenance, Skill
from onedemo.skill.naming import skill_name, unique_name

MOVED_M = 0.01
"""An object of interest whose centre moved more than this between k and k+λ counts as moved."""


def extract(segment: Segment, taken: Collection[str] = (), name: str | None = None, method: Method = PAPER) -> Skill:
    """Learns the skill demonstrated in ``segment``.

    Args:
        segment: The segment.
        taken: Skill names already in use (the new name avoids them).
        name: A name chosen by the user instead of the derived one.
        method: The paper's extraction rules, or an alternative of its Table 2 (ablations).

    Returns:
        The skill.
    """
    before, after = segment.before, segment.after
    pi = pi_sets(*observed_facts(segment))
    cond = conditions(pi, method)
    nodes = {node.name: node for node in segment.header.nodes}
    focus = held_object(pi.plus) or held_object(pi.minus) or held_object(pi.same)
    lifted = lift(cond, nodes, focus)
    if method.frame == "tree":
        frame = select_frame(pi, before, after, lifted.var_of)
    else:
        start = segment.waypoints[0].gripper2world if segment.waypoints else None
        frame = nearest_frame(before, lifted.var_of, start)
    world2frame = frame.frame2world.inverse()
    waypoints = tuple(
        FramedWaypoint(w.t_s, w.closed, world2frame @ w.gripper2world, w.gripper2world, w.cause)
        for w in segment.waypoints
    )
    moved = tuple(
        MovedObject(lifted.var_of[n], world2frame @ after.poses[n])
        for n in sorted(cond.noi)
        if nodes[n].kind == OBJECT
        and n in before.poses
        and n in after.poses
        and (before.poses[n].distance_to(after.poses[n]) > MOVED_M or n == focus)
    )
    chosen = unique_name(name or skill_name(lifted.parameters, lifted.effects), {*taken, *CODE_RESERVED})
    return Skill(
        name=chosen,
        parameters=lifted.parameters,
        preconditions=lifted.preconditions,
        effects=lifted.effects,
        inequalities=lifted.inequalities,
        frame=frame,
        waypoints=waypoints,
        moved=moved,
        closed_at_start=segment.closed_at_start,
        provenance=(_provenance(segment),),
        classes=tuple(sorted({node.cls for node in segment.header.nodes})),
    )


def observed_facts(segment: Segment) -> tuple[frozenset[Triplet], frozenset[Triplet]]:
    """Π(k) and Π(k+λ) over the nodes seen at both instants.

    A node that enters the network during the segment was not yet seen at k (a dropped detection), and its
    triplets appearing at k+λ are no effect of the skill; the same holds for one that leaves it.
    """
    common = set(segment.before.nodes) & set(segment.after.nodes)
    before = frozenset(t for t in segment.before.facts if common.issuperset(t.nodes))
    after = frozenset(t for t in segment.after.facts if common.issuperset(t.nodes))
    return before, after


def _provenance(segment: Segment) -> Provenance:
    return Provenance(
        Path(segment.source).name,
        segment.log_sha256,
        segment.index,
        segment.t_start_s,
        segment.t_stop_s,
        segment.before.t_s,
        segment.after.t_s,
        segment.line,
    )
