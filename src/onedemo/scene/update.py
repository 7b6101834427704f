"""The update function G_{k+1} = h(G_k, y_k) of the paper's Definition 2, with hysteresis.

h merges the observed poses into the network (a node missing from y_k keeps its last pose; a node with no
pose yet is not in the network), then grounds every relation of the predicate set on all candidate node
pairs. A relation holds at k+1 when all its measures are within their *enter* thresholds, or when it held
at k and all its measures are within their *exit* thresholds (Fig. 3). Derived and static facts follow.

Inside the update each relation's truth is kept as the evaluator made it (a :class:`Grounding`): an (N, N)
truth matrix over the nodes in array order from the vectorised evaluator, the set of true index pairs from
the per-pair ones. The next update reads its hysteresis input from these directly, and the triplets of
``SemanticNetwork.facts`` are made from them only when someone reads them. A network that came from
elsewhere (its facts given as triplets) is turned into index pairs once, at this boundary. The nodes'
order, sizes and candidate pairs (a :class:`~onedemo.scene.geometry_arrays.Layout`) and the geometry of
unchanged poses are carried from one update to the next while the nodes stay the same, and a relation
none of whose nodes moved is taken as it was (:class:`_Unchanged`).

Four evaluator names (:mod:`onedemo.scene.evaluators`): ``"vector"`` (numpy over the candidate pairs),
``"pairs"`` (one pair at a time in plain floats), ``"auto"`` (the default: ``"pairs"`` up to
:data:`PAIRS_UP_TO` nodes, where it is the faster, else ``"vector"``) and ``"naive"`` (every pair and every
measure, from scratch in every update: the reference of the differential tests and of the benchmark). All
give the same Π.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np

from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.scene.evaluators import Pairs, Prepared, prepared, relation_naive, relation_pairs, relation_vector
from onedemo.scene.geometry_arrays import BoolArray, FloatArray, Layout, SceneArrays
from onedemo.scene.geometry_rows import SceneRows
from onedemo.scene.model import Header, Node, Observation
from onedemo.scene.network import SemanticNetwork, Triplet, fact_source
from onedemo.scene.predicates import PredicateSet, default_predicates, static_facts

Evaluator = Literal["auto", "vector", "pairs", "naive"]

PAIRS_UP_TO = 20
"""Nodes up to which ``"auto"`` evaluates pair by pair: the two are level at about 21 (``bench/bench_network.py``)."""

Truth = BoolArray | Pairs
"""One relation's truth: an (N, N) matrix over the layout, or the index pairs where it holds."""

_DEFAULTS = default_predicates()
_NO_PAIRS: Pairs = frozenset()


@dataclass(frozen=True, eq=False)
class Grounding:
    """Π_k as the evaluator made it: what one update computed, the input of the next and the source of the triplets.

    Attributes:
        header_nodes: The header's node tuple the layout was made from.
        layout: The nodes in array order.
        node_map: The network's nodes, by name.
        poses: The network's poses, by name, in layout order.
        geometry: The stacked geometry (numpy arrays or rows of floats, as the evaluator read it).
        truth: Each relation's truth, in evaluation order.
        predicates: The predicate set.
        before: The truth of G_k each relation was evaluated against (its hysteresis input).
    """

    header_nodes: tuple[Node, ...]
    layout: Layout
    node_map: FrozenMap[str, Node]
    poses: dict[str, Pose]
    geometry: SceneArrays | SceneRows
    truth: Mapping[str, Truth]
    predicates: PredicateSet
    before: Mapping[str, Truth]

    def triplets(self) -> frozenset[Triplet]:
        """Π_k as triplets (made once): the relations' true pairs, the derived facts and the static type facts."""
        return self._triplets

    @cached_property
    def is_settled(self) -> bool:
        """Whether this update changed no relation: then the same geometry would give the same facts again."""
        return all(self.kept(name) for name in self.truth)

    def reads_as(self, gripper_closed: bool, table_z: float, predicates: PredicateSet) -> bool:
        """Whether an update with this gripper state, table and predicate set reads what this one read."""
        geometry = self.geometry
        return (
            geometry.gripper_closed == gripper_closed
            and geometry.table_z == table_z
            and (self.predicates is predicates or self.predicates == predicates)
        )

    def kept(self, name: str) -> bool:
        """Whether relation ``name`` came out of this update as it went in."""
        return _same(self.truth[name], self.before[name])

    @cached_property
    def _triplets(self) -> frozenset[Triplet]:
        nodes = self.layout.nodes
        facts: set[Triplet] = set()
        true_pairs = {name: as_pairs(truth) for name, truth in self.truth.items()}
        for name, pairs in true_pairs.items():
            facts.update(Triplet(name, (nodes[a].name, nodes[b].name)) for a, b in pairs)
        for derived in self.predicates.derived:
            busy = {pair[derived.position] for pair in true_pairs[derived.relation]}
            facts.update(
                Triplet(derived.name, (node.name,))
                for i, node in enumerate(nodes)
                if node.kind == derived.kind and i not in busy
            )
        facts.update(_statics(self.layout))
        return frozenset(facts)


def as_pairs(truth: Truth) -> Pairs:
    """The index pairs where ``truth`` holds."""
    if isinstance(truth, frozenset):
        return truth
    ia, ib = np.nonzero(truth)
    return frozenset(zip(ia.tolist(), ib.tolist(), strict=True))


def as_matrix(truth: Truth, n: int) -> BoolArray:
    """``truth`` as an (n, n) matrix."""
    if not isinstance(truth, frozenset):
        return truth
    out = np.zeros((n, n), dtype=bool)
    if truth:
        index = np.array(sorted(truth), dtype=np.intp)
        out[index[:, 0], index[:, 1]] = True
    return out


def _same(one: Truth, other: Truth) -> bool:
    if one is other:
        return True
    if isinstance(one, frozenset) and isinstance(other, frozenset):
        return one == other
    if isinstance(one, np.ndarray) and isinstance(other, np.ndarray):
        return bool(np.array_equal(one, other))
    return as_pairs(one) == as_pairs(other)


def initial_network(header: Header) -> SemanticNetwork:
    """G_0: the empty network; nodes with a fixed pose in the header enter it at the first update."""
    return SemanticNetwork(table_z=header.table_z)


def update(
    network: SemanticNetwork,
    observation: Observation,
    header: Header,
    predicates: PredicateSet | None = None,
    evaluator: Evaluator = "auto",
) -> SemanticNetwork:
    """Returns G_{k+1} = h(G_k, y_k).

    Args:
        network: G_k.
        observation: y_k; its poses may name a subset of the header's nodes.
        header: The nodes of the cell and the fixed poses.
        predicates: The predicate set; the defaults of docs/formats.md, "Default predicates" when omitted.
        evaluator: ``"auto"``, ``"vector"``, ``"pairs"`` or ``"naive"``; all give the same result.

    Returns:
        The next network.
    """
    predicates = predicates or _DEFAULTS
    source = fact_source(network)
    previous = source if isinstance(source, Grounding) and evaluator != "naive" else None
    if previous is not None and _is_still(previous, observation, header, predicates):
        return SemanticNetwork(
            observation.t_s, network.table_z, network.nodes, network.poses, network.gripper_closed, previous
        )
    if previous is not None and _same_nodes(previous, observation, header):
        layout, node_map = previous.layout, previous.node_map
        poses = dict(previous.poses)
        poses.update(observation.poses.items())
    else:
        merged = dict(header.fixed_poses)
        merged.update(network.poses)
        merged.update(observation.poses)
        nodes = [node for node in header.nodes if node.name in merged]
        layout, node_map = Layout.of(nodes), FrozenMap({node.name: node for node in nodes})
        poses = {node.name: merged[node.name] for node in nodes}
    pose_list = list(poses.values())
    if evaluator == "auto":
        evaluator = "pairs" if len(pose_list) <= PAIRS_UP_TO else "vector"
    reused = previous if previous is not None and previous.layout is layout else None
    changed = _changed(pose_list, reused) if reused is not None else None
    geometry = _geometry(evaluator, layout, pose_list, header.table_z, observation.gripper_closed, reused, changed)
    before = _Before(layout, network, previous)
    unchanged = None
    if reused is not None and changed is not None:
        unchanged = _Unchanged(reused, changed, observation, header, predicates)
    truth = _ground(layout, geometry, before, predicates, unchanged, evaluator == "naive")
    grounding = Grounding(header.nodes, layout, node_map, poses, geometry, truth, predicates, before.used)
    return SemanticNetwork(
        t_s=observation.t_s,
        table_z=header.table_z,
        nodes=node_map,
        poses=FrozenMap(poses),
        gripper_closed=observation.gripper_closed,
        facts=grounding,
    )


def _changed(poses: list[Pose], previous: Grounding) -> tuple[int, ...]:
    """The rows whose pose is not the very object of the previous update (same layout)."""
    then = list(previous.poses.values())
    return tuple(i for i, pose in enumerate(poses) if pose is not then[i])


def _geometry(
    evaluator: Evaluator,
    layout: Layout,
    poses: list[Pose],
    table_z: float,
    gripper_closed: bool,
    previous: Grounding | None,
    changed: tuple[int, ...] | None,
) -> SceneArrays | SceneRows:
    """The geometry the evaluator reads, reusing the previous update's (same layout) for the unchanged poses."""
    then = previous.geometry if previous is not None else None
    if evaluator == "vector":
        arrays = (then, changed) if isinstance(then, SceneArrays) and changed is not None else None
        return SceneArrays.stack(layout, poses, table_z, gripper_closed, arrays)
    rows = (then, changed) if isinstance(then, SceneRows) and changed is not None else None
    return SceneRows.stack(layout, poses, table_z, gripper_closed, rows)


def _is_still(previous: Grounding, observation: Observation, header: Header, predicates: PredicateSet) -> bool:
    """Whether y_k changes nothing h reads and G_k is settled, so that Π_{k+1} = Π_k.

    Nothing changes when every observed pose is the very pose object the network holds, the gripper state,
    the header and the predicate set are the ones of the previous update, and that update changed no relation.
    The measures are functions of the geometry, so the same input gives the same facts.
    """
    poses = previous.poses
    return (
        _same_nodes(previous, observation, header)
        and previous.reads_as(observation.gripper_closed, header.table_z, predicates)
        and all(poses[name] is pose for name, pose in observation.poses.items())
        and previous.is_settled
    )


def _same_nodes(previous: Grounding, observation: Observation, header: Header) -> bool:
    """Whether the network keeps the previous update's nodes: same header, nothing newly seen."""
    index = previous.layout.index.keys()
    return (
        previous.header_nodes is header.nodes
        and index >= observation.poses.keys()
        and index >= header.fixed_poses.keys()
    )


def _ground(
    layout: Layout,
    geometry: SceneArrays | SceneRows,
    before: _Before,
    predicates: PredicateSet,
    unchanged: _Unchanged | None,
    naive: bool,
) -> Mapping[str, Truth]:
    """Each relation's truth, in registry order (a relation may read those before it), in the evaluator's form."""
    matrices: dict[str, BoolArray] = {}
    pairs: dict[str, Pairs] = {}
    gaps: dict[tuple[str, str], FloatArray] = {}
    n = len(layout.nodes)
    evaluate = relation_naive if naive else relation_pairs
    for relation in predicates.relations:
        ready, name = prepared(relation, layout), relation.name
        held = before.truth(name)
        kept = unchanged.truth(ready) if unchanged is not None else None
        truth: Truth
        if isinstance(geometry, SceneArrays):
            if kept is None:
                kept = relation_vector(ready, geometry, matrices, as_matrix(held, n), gaps)
            truth = matrices[name] = as_matrix(kept, n)
        else:
            if kept is None:
                kept = evaluate(ready, geometry, pairs, as_pairs(held))
            truth = pairs[name] = as_pairs(kept)
        if unchanged is not None:
            unchanged.evaluated(name, truth)
    done: Mapping[str, Truth] = matrices if isinstance(geometry, SceneArrays) else pairs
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

    def __init__(
        self,
        previous: Grounding,
        changed: tuple[int, ...],
        observation: Observation,
        header: Header,
        predicates: PredicateSet,
    ) -> None:
        self._previous = previous
        self._changed = frozenset(changed)
        self._same = previous.reads_as(observation.gripper_closed, header.table_z, predicates)

    def truth(self, ready: Prepared) -> Truth | None:
        """The previous truth of the relation when it holds again, else ``None``.

        While ``_same`` holds, the predicate set is the previous one, so the previous update has every relation.
        """
        if not self._same or not all(ready.local) or not self._changed.isdisjoint(ready.found.involved):
            return None
        name = ready.relation.name
        return self._previous.truth[name] if self._previous.kept(name) else None

    def evaluated(self, name: str, truth: Truth) -> None:
        """Notes a relation's truth: the ones after it are reusable only while each came out as before."""
        self._same = self._same and _same(truth, self._previous.truth[name])


class _Before:
    """The truth of each relation in G_k over the current layout, the hysteresis input."""

    def __init__(self, layout: Layout, network: SemanticNetwork, previous: Grounding | None) -> None:
        self._layout = layout
        self._network = network
        self._previous = previous
        self._from_facts: dict[str, Pairs] | None = None
        self.used: dict[str, Truth] = {}

    def truth(self, name: str) -> Truth:
        """Where ``name`` held at k, over the current layout (kept in ``used``)."""
        found = self.used.get(name)
        if found is None:
            found = self.used[name] = self._held(name)
        return found

    def _held(self, name: str) -> Truth:
        previous = self._previous
        if previous is None:
            if self._from_facts is None:
                self._from_facts = _pairs_of_facts(self._network.facts, self._layout)
            return self._from_facts.get(name, _NO_PAIRS)
        held = previous.truth.get(name)
        if held is None:
            return _NO_PAIRS
        if previous.layout is self._layout:
            return held
        return _remap(as_pairs(held), previous.layout, self._layout)


def _pairs_of_facts(facts: Iterable[Triplet], layout: Layout) -> dict[str, Pairs]:
    """The binary facts among the layout's nodes, as index pairs per label."""
    index = layout.index
    out: dict[str, set[tuple[int, int]]] = {}
    for fact in facts:
        if len(fact.nodes) == 2 and fact.nodes[0] in index and fact.nodes[1] in index:
            out.setdefault(fact.label, set()).add((index[fact.nodes[0]], index[fact.nodes[1]]))
    return {label: frozenset(pairs) for label, pairs in out.items()}


def _remap(held: Pairs, old: Layout, new: Layout) -> Pairs:
    """Index pairs over ``old``'s nodes, moved to ``new``'s (nodes ``new`` lacks are dropped)."""
    names = [node.name for node in old.nodes]
    index = new.index
    return frozenset((index[names[a]], index[names[b]]) for a, b in held if names[a] in index and names[b] in index)


def _statics(layout: Layout) -> frozenset[Triplet]:
    """The static type facts of the layout's nodes (made once per layout)."""
    found = layout.cache.get("statics")
    if not isinstance(found, frozenset):
        found = frozenset(Triplet(label, (name,)) for node in layout.nodes for label, name in static_facts(node))
        layout.cache["statics"] = found
    return found
