"""The update function G_{k+1} = h(G_k, y_k) of the paper's Definition 2, with hysteresis.

h merges the observed poses into the network (a node missing from y_k keeps its last pose; a node with no
pose yet is not in the network), then grounds every relation of the predicate set on all candidate node
pairs. A relation holds at k+1 when all its measures are within their *enter* thresholds, or when it held
at k and all its measures are within their *exit* thresholds (Fig. 3). Derived and static facts follow.

Inside the update the facts are arrays: one (N, N) truth matrix per relation over the nodes in array order
(a :class:`Grounding`). The next update reads its hysteresis input from these matrices directly, and the
triplets of ``SemanticNetwork.facts`` are made from them only when someone reads them. A network that came
from elsewhere (its facts given as triplets) is turned into matrices once, at this boundary. The nodes'
order, sizes and candidate pairs (a :class:`~onedemo.scene.geometry_arrays.Layout`) and the rows of unchanged
poses are carried from one update to the next while the nodes stay the same.

Two evaluators give the same Π: ``"vector"`` (numpy over the candidate pairs at once, the default) and
``"naive"`` (every pair, one at a time: the reference of the differential test and of the benchmark). The
vector evaluator skips the pairs that cannot satisfy a relation: when a relation has a spatial condition
(:func:`onedemo.scene.predicates.reach`), only the pairs whose xy boxes are within that condition's reach are
measured, found with one box-gap test over the block of candidate pairs (taken with a small margin against
rounding, so that no pair that could hold is skipped). Each measured pair gets the same numbers as if every
pair were measured, so the facts are the same bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import Literal, cast

import numpy as np

from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.scene.geometry_arrays import BoolArray, FloatArray, IntArray, Layout, SceneArrays
from onedemo.scene.model import Header, Node, Observation
from onedemo.scene.network import SemanticNetwork, Triplet, fact_source
from onedemo.scene.predicates import (
    Derived,
    PredicateSet,
    Relation,
    default_predicates,
    is_pair_local,
    matches,
    reach,
    static_facts,
)

Evaluator = Literal["vector", "naive"]

_DEFAULTS = default_predicates()
_PRUNE_FROM = 64
"""Candidate pairs above which the box-gap test pays for itself."""


@dataclass(frozen=True, eq=False)
class Grounding:
    """Π_k as arrays: what one update computed, the input of the next and the source of the triplets.

    Attributes:
        header_nodes: The header's node tuple the layout was made from.
        layout: The nodes in array order.
        node_map: The network's nodes, by name.
        poses: The network's poses, by name, in layout order.
        arrays: The stacked geometry.
        truth: Each relation's (N, N) truth matrix, in evaluation order.
        derived: The derived predicates of the predicate set.
    """

    header_nodes: tuple[Node, ...]
    layout: Layout
    node_map: FrozenMap[str, Node]
    poses: dict[str, Pose]
    arrays: SceneArrays
    truth: dict[str, BoolArray]
    derived: tuple[Derived, ...]
    predicates: PredicateSet
    before: Mapping[str, BoolArray]

    def triplets(self) -> frozenset[Triplet]:
        """Π_k as triplets (made once): the relations' true pairs, the derived facts and the static type facts."""
        return self._triplets

    @cached_property
    def is_settled(self) -> bool:
        """Whether this update changed no relation: then the same geometry would give the same facts again."""
        return all(np.array_equal(truth, self.before[name]) for name, truth in self.truth.items())

    @cached_property
    def _triplets(self) -> frozenset[Triplet]:
        nodes = self.layout.nodes
        facts: set[Triplet] = set()
        for name, truth in self.truth.items():
            ia, ib = np.nonzero(truth)
            facts.update(
                Triplet(name, (nodes[a].name, nodes[b].name)) for a, b in zip(ia.tolist(), ib.tolist(), strict=True)
            )
        for derived in self.derived:
            truth = self.truth[derived.relation]
            involved = cast("list[bool]", (truth.any(axis=1) if derived.position == 0 else truth.any(axis=0)).tolist())
            facts.update(
                Triplet(derived.name, (node.name,))
                for node, busy in zip(nodes, involved, strict=True)
                if node.kind == derived.kind and not busy
            )
        facts.update(_statics(self.layout))
        return frozenset(facts)


def initial_network(header: Header) -> SemanticNetwork:
    """G_0: the empty network; nodes with a fixed pose in the header enter it at the first update."""
    return SemanticNetwork(table_z=header.table_z)


def update(
    network: SemanticNetwork,
    observation: Observation,
    header: Header,
    predicates: PredicateSet | None = None,
    evaluator: Evaluator = "vector",
) -> SemanticNetwork:
    """Returns G_{k+1} = h(G_k, y_k).

    Args:
        network: G_k.
        observation: y_k; its poses may name a subset of the header's nodes.
        header: The nodes of the cell and the fixed poses.
        predicates: The predicate set; the defaults of docs/formats.md, "Default predicates" when omitted.
        evaluator: ``"vector"`` or ``"naive"``; both give the same result.

    Returns:
        The next network.
    """
    predicates = predicates or _DEFAULTS
    source = fact_source(network)
    previous = source if isinstance(source, Grounding) else None
    if previous is not None and _is_still(previous, network, observation, header, predicates):
        return SemanticNetwork(
            observation.t_s, network.table_z, network.nodes, network.poses, network.gripper_closed, previous
        )
    if previous is not None and _same_nodes(previous, observation, header):
        layout, node_map = previous.layout, previous.node_map
        poses = dict(previous.poses)
        poses.update(observation.poses)
    else:
        merged = dict(header.fixed_poses)
        merged.update(network.poses)
        merged.update(observation.poses)
        nodes = [node for node in header.nodes if node.name in merged]
        layout, node_map = Layout.of(nodes), FrozenMap({node.name: node for node in nodes})
        poses = {node.name: merged[node.name] for node in nodes}
    pose_list = list(poses.values())
    moved: BoolArray | None = None
    if previous is not None and previous.layout is layout:
        changed = [
            i for i, (now, then) in enumerate(zip(pose_list, previous.poses.values(), strict=True)) if now is not then
        ]
        arrays = SceneArrays.stack(
            layout, pose_list, header.table_z, observation.gripper_closed, (previous.arrays, changed)
        )
        moved = np.zeros(len(pose_list), dtype=bool)
        moved[changed] = True
    else:
        arrays = SceneArrays.stack(layout, pose_list, header.table_z, observation.gripper_closed)
    before = _Before(layout, network, previous)
    unchanged = _Unchanged(previous, moved, arrays, predicates) if moved is not None and previous else None
    truth = _ground_arrays(layout, arrays, before, predicates, evaluator, unchanged)
    grounding = Grounding(
        header.nodes, layout, node_map, poses, arrays, truth, predicates.derived, predicates, before.used
    )
    return SemanticNetwork(
        t_s=observation.t_s,
        table_z=header.table_z,
        nodes=node_map,
        poses=FrozenMap(poses),
        gripper_closed=observation.gripper_closed,
        facts=grounding,
    )


def ground(
    nodes: list[Node],
    poses: Mapping[str, Pose],
    table_z: float,
    gripper_closed: bool,
    previous: Iterable[Triplet],
    predicates: PredicateSet,
    evaluator: Evaluator = "vector",
) -> frozenset[Triplet]:
    """Grounds Π for the given geometry, with hysteresis against the ``previous`` triplets."""
    layout = Layout.of(nodes)
    arrays = SceneArrays.build(nodes, poses, table_z, gripper_closed)
    before = _Before(layout, SemanticNetwork(facts=frozenset(previous)), None)
    truth = _ground_arrays(layout, arrays, before, predicates, evaluator)
    poses_of = {node.name: poses[node.name] for node in nodes}
    node_map = FrozenMap({node.name: node for node in nodes})
    grounding = Grounding(
        tuple(nodes), layout, node_map, poses_of, arrays, truth, predicates.derived, predicates, before.used
    )
    return grounding.triplets()


def _is_still(
    previous: Grounding, network: SemanticNetwork, observation: Observation, header: Header, predicates: PredicateSet
) -> bool:
    """Whether y_k changes nothing h reads and G_k is settled, so that Π_{k+1} = Π_k.

    Nothing changes when every observed pose is the very pose object the network holds, the gripper state,
    the header and the predicate set are the ones of the previous update, and that update changed no relation.
    The measures are functions of the geometry, so the same input gives the same facts.
    """
    poses = previous.poses
    observed = observation.poses
    return (
        observation.gripper_closed == network.gripper_closed
        and previous.header_nodes is header.nodes
        and previous.arrays.table_z == header.table_z
        and (previous.predicates is predicates or previous.predicates == predicates)
        and all(poses.get(name) is observed[name] for name in observed)
        and all(name in poses for name in header.fixed_poses)
        and previous.is_settled
    )


def _same_nodes(previous: Grounding, observation: Observation, header: Header) -> bool:
    """Whether the network keeps the previous update's nodes: same header, nothing newly seen."""
    index = previous.layout.index
    return (
        previous.header_nodes is header.nodes
        and all(name in index for name in observation.poses)
        and all(name in index for name in header.fixed_poses)
    )


def _ground_arrays(
    layout: Layout,
    arrays: SceneArrays,
    before: _Before,
    predicates: PredicateSet,
    evaluator: Evaluator,
    unchanged: _Unchanged | None = None,
) -> dict[str, BoolArray]:
    """Each relation's truth matrix, in registry order (a relation may read those before it)."""
    done: dict[str, BoolArray] = {}
    gaps: dict[tuple[str, str], FloatArray] = {}
    for relation in predicates.relations:
        held = before.matrix(relation.name)
        kept = unchanged.truth(relation, layout, held) if unchanged is not None else None
        if kept is not None:
            done[relation.name] = kept
        elif evaluator == "vector":
            done[relation.name] = _relation_vector(relation, layout, arrays, done, held, gaps)
        else:
            done[relation.name] = _relation_naive(relation, arrays, done, held)
        if unchanged is not None:
            unchanged.evaluated(relation.name, done[relation.name])
    missing = [d.relation for d in predicates.derived if d.relation not in done]
    if missing:
        raise KeyError(missing[0])  # as before: a derived predicate of an unknown relation fails in the update
    return done


class _Unchanged:
    """Which relations of the previous update can be taken as they are.

    A relation whose measures all read only the pair's own geometry, the gripper state, the table height and
    the relations before it (:func:`onedemo.scene.predicates.is_pair_local`) gives the same truth again when
    none of its candidate nodes moved, the gripper state, the table and the predicate set are the same, every
    relation before it came out as in the previous update, and the previous update did not change it.
    """

    def __init__(self, previous: Grounding, moved: BoolArray, arrays: SceneArrays, predicates: PredicateSet) -> None:
        self._previous = previous
        self._moved = moved
        self._same = (
            previous.arrays.gripper_closed == arrays.gripper_closed
            and previous.arrays.table_z == arrays.table_z
            and (previous.predicates is predicates or previous.predicates == predicates)
        )

    def truth(self, relation: Relation, layout: Layout, held: BoolArray) -> BoolArray | None:
        """The previous truth of ``relation`` when it holds again, else ``None``."""
        previous = self._previous
        then = previous.truth.get(relation.name)
        if not self._same or then is None or not all(_pair_local(relation, layout)):
            return None
        candidates = _candidates(relation.kinds, layout)
        if self._moved[candidates.rows].any() or self._moved[candidates.cols].any():
            return None
        return then if np.array_equal(held, previous.before[relation.name]) else None

    def evaluated(self, name: str, truth: BoolArray) -> None:
        """Notes a relation's truth: the ones after it are reusable only while each came out as before."""
        then = self._previous.truth.get(name)
        self._same = self._same and then is not None and (truth is then or np.array_equal(truth, then))


class _Before:
    """The truth matrices of G_k over the current layout, the hysteresis input."""

    def __init__(self, layout: Layout, network: SemanticNetwork, previous: Grounding | None) -> None:
        self._layout = layout
        self._network = network
        self._previous = previous
        self._from_facts: dict[str, BoolArray] | None = None
        self.used: dict[str, BoolArray] = {}

    def matrix(self, name: str) -> BoolArray:
        """Where ``name`` held at k, as an (N, N) matrix over the current layout (kept in ``used``)."""
        found = self.used.get(name)
        if found is None:
            found = self.used[name] = self._matrix(name)
        return found

    def _matrix(self, name: str) -> BoolArray:
        n = len(self._layout.nodes)
        previous = self._previous
        if previous is None:
            if self._from_facts is None:
                self._from_facts = _matrices(self._network.facts, self._layout)
            found = self._from_facts.get(name)
            return found if found is not None else np.zeros((n, n), dtype=bool)
        held = previous.truth.get(name)
        if held is None:
            return np.zeros((n, n), dtype=bool)
        if previous.layout is self._layout:
            return held
        return _remap(held, previous.layout, self._layout)


def _matrices(facts: Iterable[Triplet], layout: Layout) -> dict[str, BoolArray]:
    """The binary facts among the layout's nodes, as one truth matrix per label."""
    n, index = len(layout.nodes), layout.index
    out: dict[str, BoolArray] = {}
    for fact in facts:
        if len(fact.nodes) == 2 and fact.nodes[0] in index and fact.nodes[1] in index:
            matrix = out.get(fact.label)
            if matrix is None:
                matrix = out[fact.label] = np.zeros((n, n), dtype=bool)
            matrix[index[fact.nodes[0]], index[fact.nodes[1]]] = True
    return out


def _remap(held: BoolArray, old: Layout, new: Layout) -> BoolArray:
    """A truth matrix over ``old``'s nodes, moved to ``new``'s (nodes ``new`` lacks are dropped)."""
    kept = [(i, new.index[node.name]) for i, node in enumerate(old.nodes) if node.name in new.index]
    out = np.zeros((len(new.nodes), len(new.nodes)), dtype=bool)
    if kept:
        src = np.array([i for i, _ in kept], dtype=np.intp)
        dst = np.array([j for _, j in kept], dtype=np.intp)
        out[np.ix_(dst, dst)] = held[np.ix_(src, src)]
    return out


def _statics(layout: Layout) -> frozenset[Triplet]:
    """The static type facts of the layout's nodes (made once per layout)."""
    found = layout.cache.get("statics")
    if not isinstance(found, frozenset):
        found = frozenset(Triplet(label, (name,)) for node in layout.nodes for label, name in static_facts(node))
        layout.cache["statics"] = found
    return found


@dataclass(frozen=True)
class _Candidates:
    """The ordered pairs of distinct nodes whose kinds fit, as index arrays, and the block they lie in."""

    ia: IntArray
    ib: IntArray
    rows: IntArray
    cols: IntArray
    distinct: BoolArray


def _candidates(kinds: tuple[str, str], layout: Layout) -> _Candidates:
    """The candidate pairs of ``kinds`` over the layout (made once per layout)."""
    key = ("pairs", kinds)
    found = layout.cache.get(key)
    if isinstance(found, _Candidates):
        return found
    first = np.array([matches(kinds[0], node) for node in layout.nodes], dtype=bool)
    second = np.array([matches(kinds[1], node) for node in layout.nodes], dtype=bool)
    mask = np.outer(first, second)
    np.fill_diagonal(mask, False)
    ia, ib = np.nonzero(mask)
    rows, cols = np.nonzero(first)[0], np.nonzero(second)[0]
    made = _Candidates(ia, ib, rows, cols, np.asarray(rows[:, None] != cols[None, :]))
    layout.cache[key] = made
    return made


def _pairs(
    relation: Relation, layout: Layout, arrays: SceneArrays, gaps: dict[tuple[str, str], FloatArray]
) -> tuple[IntArray, IntArray]:
    """The candidate pairs of ``relation`` that are near enough for its spatial conditions."""
    candidates = _candidates(relation.kinds, layout)
    bounds = [bound for bound in map(reach, relation.conditions) if bound[0] < math.inf]
    if not bounds or len(candidates.ia) <= _PRUNE_FROM:
        return candidates.ia, candidates.ib
    gap = gaps.get(relation.kinds)
    if gap is None:
        gap = gaps[relation.kinds] = _box_gap(arrays, candidates)
    scale = float(max(np.abs(arrays.xy_low).max(), np.abs(arrays.xy_high).max()))
    slack = 1e-9 + 1e-12 * scale  # rounding in the gap: never skip a pair that could hold
    near = candidates.distinct.copy()
    for margin, upright in bounds:
        within = gap <= margin + slack
        if upright:
            rotation = arrays.rotation[candidates.cols]
            within |= ~((rotation[:, 0, 2] == 0.0) & (rotation[:, 1, 2] == 0.0))[None, :]
        near &= within
    r, c = np.nonzero(near)
    return candidates.rows[r], candidates.cols[c]


def _box_gap(arrays: SceneArrays, candidates: _Candidates) -> FloatArray:
    """For each pair of the block, the larger of the x and y gaps between the two xy boxes (< 0: overlapping)."""
    low, high = arrays.xy_low, arrays.xy_high
    rows, cols = candidates.rows, candidates.cols
    low_r, low_c, high_r, high_c = low[rows], low[cols], high[rows], high[cols]
    gap_x = np.maximum(low_r[:, None, 0], low_c[None, :, 0]) - np.minimum(high_r[:, None, 0], high_c[None, :, 0])
    gap_y = np.maximum(low_r[:, None, 1], low_c[None, :, 1]) - np.minimum(high_r[:, None, 1], high_c[None, :, 1])
    return np.asarray(np.maximum(gap_x, gap_y))


def _relation_vector(
    relation: Relation,
    layout: Layout,
    arrays: SceneArrays,
    done: Mapping[str, BoolArray],
    before: BoolArray,
    gaps: dict[tuple[str, str], FloatArray],
) -> BoolArray:
    """The relation over its near candidate pairs; a pair out of the running is not measured any further.

    A pair is out once a measure exceeds its exit threshold, or its enter threshold when it did not hold
    before: the relation cannot hold for it whatever the other measures say. The pair-local measures are
    taken only on the pairs still in the running (the same numbers, pair by pair); any other measure on all.
    """
    n = len(arrays.nodes)
    ia, ib = _pairs(relation, layout, arrays, gaps)
    enter = np.ones(len(ia), dtype=bool)
    stay = before[ia, ib]
    local = _pair_local(relation, layout)
    for condition, is_local in zip(relation.conditions, local, strict=True):
        alive = enter | stay
        if is_local and not alive.all():
            if not alive.any():
                break
            rows = np.flatnonzero(alive)
            measure = condition.measure(arrays, done, ia[rows], ib[rows])
            enter[rows] &= measure <= condition.enter
            stay[rows] &= measure <= condition.exit
        else:
            measure = condition.measure(arrays, done, ia, ib)
            enter &= measure <= condition.enter
            stay &= measure <= condition.exit
    truth = np.zeros((n, n), dtype=bool)
    truth[ia, ib] = enter | stay
    return truth


def _pair_local(relation: Relation, layout: Layout) -> tuple[bool, ...]:
    """Which conditions of ``relation`` are pair-local (remembered in the layout, per relation object)."""
    key = ("local", id(relation))
    found = layout.cache.get(key)
    if not (isinstance(found, tuple) and found[0] is relation):
        found = (relation, tuple(map(is_pair_local, relation.conditions)))
        layout.cache[key] = found
    return cast("tuple[bool, ...]", found[1])


def _relation_naive(
    relation: Relation, arrays: SceneArrays, done: Mapping[str, BoolArray], before: BoolArray
) -> BoolArray:
    n = len(arrays.nodes)
    truth = np.zeros((n, n), dtype=bool)
    for a in range(n):
        for b in range(n):
            if a == b:
                continue
            if not (matches(relation.kinds[0], arrays.nodes[a]) and matches(relation.kinds[1], arrays.nodes[b])):
                continue
            measures = [(c.naive(arrays, done, a, b), c) for c in relation.conditions]
            enter = all(m <= c.enter for m, c in measures)
            stay = all(m <= c.exit for m, c in measures)
            truth[a, b] = enter or (bool(before[a, b]) and stay)
    return truth
