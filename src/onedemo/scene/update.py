"""The update function G_{k+1} = h(G_k, y_k) of the paper's Definition 2, with hysteresis.

h merges the observed poses into the network (a node missing from y_k keeps its last pose; a node with no
pose yet is not in the network), then grounds every relation of the predicate set on all candidate node
pairs. A relation holds at k+1 when all its measures are within their *enter* thresholds, or when it held
at k and all its measures are within their *exit* thresholds (Fig. 3). Derived and static facts follow.

Two evaluators give the same Π: ``"vector"`` (numpy over all pairs at once, the default) and ``"naive"``
(one pair at a time, the reference of the differential test and of the benchmark).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from functools import lru_cache
from typing import Literal

import numpy as np

from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.scene.geometry_arrays import BoolArray, IntArray, SceneArrays
from onedemo.scene.model import Header, Node, Observation
from onedemo.scene.network import SemanticNetwork, Triplet
from onedemo.scene.predicates import PredicateSet, Relation, default_predicates, matches, static_facts

Evaluator = Literal["vector", "naive"]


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
    predicates = predicates or default_predicates()
    poses = dict(header.fixed_poses)
    poses.update(network.poses)
    poses.update(observation.poses)
    nodes = [node for node in header.nodes if node.name in poses]
    facts = ground(nodes, poses, header.table_z, observation.gripper_closed, network.facts, predicates, evaluator)
    return SemanticNetwork(
        t_s=observation.t_s,
        table_z=header.table_z,
        nodes=FrozenMap({node.name: node for node in nodes}),
        poses=FrozenMap({node.name: poses[node.name] for node in nodes}),
        gripper_closed=observation.gripper_closed,
        facts=facts,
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
    arrays = SceneArrays.build(nodes, poses, table_z, gripper_closed)
    index = {node.name: i for i, node in enumerate(nodes)}
    prior = set(previous)
    done: dict[str, BoolArray] = {}
    for relation in predicates.relations:
        held_before = _matrix(relation.name, prior, index)
        if evaluator == "vector":
            done[relation.name] = _relation_vector(relation, arrays, done, held_before)
        else:
            done[relation.name] = _relation_naive(relation, arrays, done, held_before)
    facts: set[Triplet] = set()
    for name, truth in done.items():
        for a, b in zip(*np.nonzero(truth), strict=True):
            facts.add(Triplet(name, (nodes[a].name, nodes[b].name)))
    for derived in predicates.derived:
        truth = done[derived.relation]
        involved: BoolArray = np.asarray(truth.any(axis=1) if derived.position == 0 else truth.any(axis=0))
        for i, node in enumerate(nodes):
            if node.kind == derived.kind and not involved[i]:
                facts.add(Triplet(derived.name, (node.name,)))
    for node in nodes:
        facts.update(Triplet(label, (name,)) for label, name in static_facts(node))
    return frozenset(facts)


def _matrix(name: str, facts: set[Triplet], index: Mapping[str, int]) -> BoolArray:
    out = np.zeros((len(index), len(index)), dtype=bool)
    for fact in facts:
        if fact.label == name and len(fact.nodes) == 2 and all(n in index for n in fact.nodes):
            out[index[fact.nodes[0]], index[fact.nodes[1]]] = True
    return out


def _candidates(relation: Relation, nodes: tuple[Node, ...]) -> tuple[IntArray, IntArray]:
    return _candidate_pairs(relation.kinds, nodes)


@lru_cache(maxsize=256)
def _candidate_pairs(kinds: tuple[str, str], nodes: tuple[Node, ...]) -> tuple[IntArray, IntArray]:
    """The ordered pairs of distinct nodes whose kinds fit, as index arrays (cached: the nodes rarely change)."""
    first = np.array([matches(kinds[0], node) for node in nodes], dtype=bool)
    second = np.array([matches(kinds[1], node) for node in nodes], dtype=bool)
    mask = np.outer(first, second)
    np.fill_diagonal(mask, False)
    ia, ib = np.nonzero(mask)
    return ia, ib


def _relation_vector(
    relation: Relation, arrays: SceneArrays, done: Mapping[str, BoolArray], before: BoolArray
) -> BoolArray:
    n = len(arrays.nodes)
    ia, ib = _candidates(relation, arrays.nodes)
    enter = np.ones(len(ia), dtype=bool)
    stay = np.ones(len(ia), dtype=bool)
    for condition in relation.conditions:
        measure = condition.measure(arrays, done, ia, ib)
        enter &= measure <= condition.enter
        stay &= measure <= condition.exit
    truth = np.zeros((n, n), dtype=bool)
    truth[ia, ib] = enter | (before[ia, ib] & stay)
    return truth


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
