"""The predicates of the semantic network (the paper's Table 3) and the registry users extend.

Every spatial relation is a conjunction of conditions ``measure(a, b) <= threshold``. Each condition has an
*enter* and an *exit* threshold: the relation becomes true when every measure is within its enter threshold
and, once true, stays true while every measure is within its exit threshold (the hysteresis of the paper's
Fig. 3). Each measure is written twice: vectorised with numpy over many pairs at once (``measure``), and for
one pair in plain Python floats (``naive``, over :class:`~onedemo.scene.geometry_rows.SceneRows`). The
per-pair twin is the reference the vectorised one is tested against, and it is also the faster one in a cell
of a few nodes, where a numpy call costs more than its arithmetic. A spatial measure also bounds how far
apart two nodes can be while it holds (:func:`reach`), so the update evaluates a relation only on the pairs
whose boxes are that near.

Relations are evaluated in registry order, and a measure may read the relations already evaluated in the
same update: "a not held" reads ``is_holding`` (a truth matrix for the vectorised twin, the set of true
index pairs for the per-pair one). Derived predicates (``is_gripper_empty``, ``is_spot_empty``,
``is_clear_from_top``) are the absence of a relation; static predicates (``is_a_*``) come from the header.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, replace

import numpy as np

from onedemo.scene.geometry_arrays import BoolArray, FloatArray, IntArray, SceneArrays
from onedemo.scene.geometry_rows import SceneRows
from onedemo.scene.model import GRIPPER, OBJECT, SPOT, Node

HOLDING = "is_holding"
"""``is_holding(g, o)``: the gripper holds the object."""
STACKED_ON = "is_stacked_on"
"""``is_stacked_on(a, b)``: object a rests on object b."""
OCCUPYING_SPOT = "is_occupying_spot"
"""``is_occupying_spot(o, s)``: the object stands on the spot (only the bottom of a stack)."""
CLOSE_TO = "is_close_to"
"""``is_close_to(a, b)``: the xy centres are near (optional)."""
GRIPPER_EMPTY = "is_gripper_empty"
"""``is_gripper_empty(g)``: no ``is_holding(g, ·)``."""
SPOT_EMPTY = "is_spot_empty"
"""``is_spot_empty(s)``: no ``is_occupying_spot(·, s)``."""
CLEAR_FROM_TOP = "is_clear_from_top"
"""``is_clear_from_top(o)``: no ``is_stacked_on(·, o)``."""

Done = Mapping[str, BoolArray]
"""Relations already evaluated in this update: name -> (N, N) truth matrix."""
PairDone = Mapping[str, AbstractSet[tuple[int, int]]]
"""Relations already evaluated in this update: name -> the index pairs where it holds."""

VectorMeasure = Callable[[SceneArrays, Done, IntArray, IntArray], FloatArray]
PairMeasure = Callable[[SceneRows, PairDone, int, int], float]


@dataclass(frozen=True)
class Condition:
    """One ``measure <= threshold`` test of a relation, with its hysteresis thresholds.

    Attributes:
        what: What is measured, in words (for explanations).
        measure: Vectorised measure over the pairs ``(ia[k], ib[k])``.
        naive: The same measure for one pair in plain floats: the reference, and the evaluator of small cells.
        enter: Threshold to become true.
        exit: Threshold to stay true (``exit >= enter``).
    """

    what: str
    measure: VectorMeasure
    naive: PairMeasure
    enter: float
    exit: float


@dataclass(frozen=True)
class Relation:
    """A binary spatial predicate ``name(a, b)`` between nodes of the given kinds or classes.

    Attributes:
        name: The PDDL predicate name.
        kinds: For each argument a node kind (``gripper``, ``object``, ``spot``), a class, or ``any``.
        conditions: All must hold.
        words: Plain-words template with ``{0}`` and ``{1}``.
    """

    name: str
    kinds: tuple[str, str]
    conditions: tuple[Condition, ...]
    words: str


@dataclass(frozen=True)
class Derived:
    """A unary predicate true of a node exactly when it is in no ``relation`` fact at ``position``."""

    name: str
    kind: str
    relation: str
    position: int
    words: str


@dataclass(frozen=True)
class PredicateSet:
    """The predicates a network is grounded with: relations in evaluation order, then derived ones."""

    relations: tuple[Relation, ...]
    derived: tuple[Derived, ...]

    def relation(self, name: str) -> Relation:
        """The relation called ``name``."""
        for relation in self.relations:
            if relation.name == name:
                return relation
        raise KeyError(name)

    def with_relation(self, relation: Relation) -> PredicateSet:
        """This set with ``relation`` added at the end, or replacing the one of the same name in its place.

        The order matters: a relation may read the relations evaluated before it.
        """
        if any(r.name == relation.name for r in self.relations):
            return replace(self, relations=tuple(relation if r.name == relation.name else r for r in self.relations))
        return replace(self, relations=(*self.relations, relation))

    def with_thresholds(self, name: str, condition: int, enter: float, exit: float) -> PredicateSet:
        """This set with new thresholds for one condition of one relation."""
        relation = self.relation(name)
        conditions = list(relation.conditions)
        conditions[condition] = replace(conditions[condition], enter=enter, exit=exit)
        return self.with_relation(replace(relation, conditions=tuple(conditions)))

    def without_hysteresis(self) -> PredicateSet:
        """This set with every exit threshold equal to its enter threshold (G_k = h(y_k), for ablations)."""
        relations = tuple(
            replace(r, conditions=tuple(replace(c, exit=c.enter) for c in r.conditions)) for r in self.relations
        )
        return replace(self, relations=relations)

    def words(self) -> dict[str, str]:
        """Plain-words templates of every predicate, static ones included."""
        out = {r.name: r.words for r in self.relations}
        out.update({d.name: d.words for d in self.derived})
        out.update(STATIC_WORDS)
        return out


STATIC_WORDS = {
    "is_an_object": "{0} is an object",
    "is_a_gripper": "{0} is a gripper",
    "is_a_spot": "{0} is a spot",
}


def is_static(label: str) -> bool:
    """Whether ``label`` is a static type predicate (``is_an_object``, ``is_a_<class>``)."""
    return label == "is_an_object" or label.startswith("is_a_")


def static_facts(node: Node) -> list[tuple[str, str]]:
    """The static type facts of a node as ``(label, node)``: ``is_a_<class>``, and ``is_an_object`` for objects."""
    out = [(f"is_a_{node.cls}", node.name)]
    if node.kind == OBJECT:
        out.append(("is_an_object", node.name))
    return out


def matches(kind: str, node: Node) -> bool:
    """Whether ``node`` may fill an argument of the given kind or class."""
    return kind in ("any", node.kind, node.cls)


# --- measures: each vectorised function has its per-pair twin right below it ---------------------------


def _open_v(sa: SceneArrays, done: Done, ia: IntArray, ib: IntArray) -> FloatArray:
    return np.full(len(ia), 0.0 if sa.gripper_closed else math.inf)


def _open_n(sr: SceneRows, done: PairDone, a: int, b: int) -> float:
    return 0.0 if sr.gripper_closed else math.inf


def _distance_v(sa: SceneArrays, done: Done, ia: IntArray, ib: IntArray) -> FloatArray:
    x, y, z = sa.x, sa.y, sa.z  # one column at a time: a gather of a row slice is several times slower
    dx, dy, dz = x.take(ia) - x.take(ib), y.take(ia) - y.take(ib), z.take(ia) - z.take(ib)
    return np.asarray(np.sqrt(dx * dx + dy * dy + dz * dz))


def _distance_n(sr: SceneRows, done: PairDone, a: int, b: int) -> float:
    ra, rb = sr.rows[a], sr.rows[b]
    dx, dy, dz = ra.x - rb.x, ra.y - rb.y, ra.z - rb.z
    return math.sqrt(dx * dx + dy * dy + dz * dz)


def _held_v(sa: SceneArrays, done: Done, ia: IntArray, ib: IntArray) -> FloatArray:
    held: BoolArray = np.asarray(done[HOLDING].any(axis=0))
    return np.where(held[ia], math.inf, 0.0)


def _held_n(sr: SceneRows, done: PairDone, a: int, b: int) -> float:
    for _, held in done[HOLDING]:  # no generator: this runs for every candidate pair of a small cell
        if held == a:
            return math.inf
    return 0.0


def _gap_v(sa: SceneArrays, done: Done, ia: IntArray, ib: IntArray) -> FloatArray:
    return np.asarray(np.abs(sa.bottom.take(ia) - sa.top.take(ib)))


def _gap_n(sr: SceneRows, done: PairDone, a: int, b: int) -> float:
    ra, rb = sr.rows[a], sr.rows[b]
    return abs((ra.z - ra.hz) - (rb.z + rb.hz))


def _no_overlap_v(sa: SceneArrays, done: Done, ia: IntArray, ib: IntArray) -> FloatArray:
    low_x, low_y, high_x, high_y = sa.low_x, sa.low_y, sa.high_x, sa.high_y  # position -/+ half, as in the twin
    side_x = np.minimum(high_x.take(ia), high_x.take(ib)) - np.maximum(low_x.take(ia), low_x.take(ib))
    side_y = np.minimum(high_y.take(ia), high_y.take(ib)) - np.maximum(low_y.take(ia), low_y.take(ib))
    inter = np.maximum(side_x, 0.0) * np.maximum(side_y, 0.0)
    footprint = sa.footprint
    area = 4.0 * np.minimum(footprint.take(ia), footprint.take(ib))
    fraction = np.divide(inter, area, out=np.zeros_like(inter), where=area > 0)
    return np.asarray(1.0 - fraction)


def _no_overlap_n(sr: SceneRows, done: PairDone, a: int, b: int) -> float:
    ra, rb = sr.rows[a], sr.rows[b]
    side_x = min(ra.x + ra.hx, rb.x + rb.hx) - max(ra.x - ra.hx, rb.x - rb.hx)
    side_y = min(ra.y + ra.hy, rb.y + rb.hy) - max(ra.y - ra.hy, rb.y - rb.hy)
    inter = max(side_x, 0.0) * max(side_y, 0.0)
    area = 4.0 * min(ra.hx * ra.hy, rb.hx * rb.hy)
    return 1.0 - (inter / area if area > 0 else 0.0)


def _above_table_v(sa: SceneArrays, done: Done, ia: IntArray, ib: IntArray) -> FloatArray:
    return np.asarray(np.abs(sa.bottom[ia] - sa.table_z))


def _above_table_n(sr: SceneRows, done: PairDone, a: int, b: int) -> float:
    ra = sr.rows[a]
    return abs((ra.z - ra.hz) - sr.table_z)


def _outside_spot_v(sa: SceneArrays, done: Done, ia: IntArray, ib: IntArray) -> FloatArray:
    x, y, z, r = sa.x, sa.y, sa.z, sa.rotation
    dx, dy, dz = x.take(ia) - x.take(ib), y.take(ia) - y.take(ib), z.take(ia) - z.take(ib)
    in_x = r[ib, 0, 0] * dx + r[ib, 1, 0] * dy + r[ib, 2, 0] * dz  # R^T (p_o - p_s), its x and y
    in_y = r[ib, 0, 1] * dx + r[ib, 1, 1] * dy + r[ib, 2, 1] * dz
    excess_x = np.maximum(np.abs(in_x) - sa.size[ib, 0] / 2.0, 0.0)
    excess_y = np.maximum(np.abs(in_y) - sa.size[ib, 1] / 2.0, 0.0)
    return np.asarray(np.sqrt(excess_x * excess_x + excess_y * excess_y))


def _outside_spot_n(sr: SceneRows, done: PairDone, a: int, b: int) -> float:
    ra, rb = sr.rows[a], sr.rows[b]
    dx, dy, dz = ra.x - rb.x, ra.y - rb.y, ra.z - rb.z
    r = rb.rotation  # R^T (p_o - p_s), its x and y
    ex = max(abs(r[0] * dx + r[3] * dy + r[6] * dz) - rb.size[0] / 2.0, 0.0)
    ey = max(abs(r[1] * dx + r[4] * dy + r[7] * dz) - rb.size[1] / 2.0, 0.0)
    return math.sqrt(ex * ex + ey * ey)


def _xy_distance_v(sa: SceneArrays, done: Done, ia: IntArray, ib: IntArray) -> FloatArray:
    x, y = sa.x, sa.y
    dx, dy = x.take(ia) - x.take(ib), y.take(ia) - y.take(ib)
    return np.asarray(np.sqrt(dx * dx + dy * dy))


def _xy_distance_n(sr: SceneRows, done: PairDone, a: int, b: int) -> float:
    ra, rb = sr.rows[a], sr.rows[b]
    dx, dy = ra.x - rb.x, ra.y - rb.y
    return math.sqrt(dx * dx + dy * dy)


def _not_held() -> Condition:
    return Condition("not held by the gripper", _held_v, _held_n, 0.0, 0.0)


def _within(threshold: float) -> float:
    return threshold


def _overlapping(threshold: float) -> float:
    return 0.0 if threshold < 1.0 else math.inf


def _near_spot(threshold: float) -> float:
    return 1.5 * max(threshold, 0.0)  # the spot's xy rectangle grown by the threshold, rotated: within √2 of it


_REACH: Mapping[VectorMeasure, tuple[Callable[[float], float], bool]] = {
    _distance_v: (_within, False),  # the centres are within the threshold, so the boxes are too, on each axis
    _xy_distance_v: (_within, False),
    _no_overlap_v: (_overlapping, False),  # below 1 the footprints overlap
    _outside_spot_v: (_near_spot, True),  # only for a spot whose z axis is vertical: else a's centre may be far
}


def reach(condition: Condition) -> tuple[float, bool]:
    """The largest gap between the xy boxes of a and b at which ``condition`` can hold in the update.

    The gap is the larger of the x and y distances between the two world-axis-aligned boxes (0 when they
    overlap). The condition holds only while its measure is within its enter or its exit threshold, so for a
    spatial measure a pair farther apart cannot satisfy it and the update skips the pair.

    Args:
        condition: One condition of a relation.

    Returns:
        The gap in metres (``inf`` when the measure is not spatial, is a user's, or a threshold is not a
        number), and whether the bound holds only when b's z axis is vertical (a pair with a tilted b is
        always measured).
    """
    bound = _REACH.get(condition.measure)
    if bound is None or math.isnan(condition.enter) or math.isnan(condition.exit):
        return math.inf, False
    gap, upright = bound
    return gap(max(condition.enter, condition.exit)), upright


MEASURES: Mapping[str, tuple[str, VectorMeasure, PairMeasure]] = {
    "gripper_closed": ("gripper closed", _open_v, _open_n),
    "distance": ("distance between the centres", _distance_v, _distance_n),
    "xy_distance": ("xy distance between the centres", _xy_distance_v, _xy_distance_n),
    "not_held": ("not held by the gripper", _held_v, _held_n),
    "gap": ("gap between the bottom of a and the top of b", _gap_v, _gap_n),
    "no_overlap": ("1 - xy footprint overlap / smaller footprint", _no_overlap_v, _no_overlap_n),
    "height_above_table": ("height of a's bottom above the table", _above_table_v, _above_table_n),
    "outside_spot": ("distance of a's xy centre outside spot b", _outside_spot_v, _outside_spot_n),
}
"""The measures a user relation may combine, by name: ``(words, vectorised, per pair)``, each true while
``measure <= threshold``."""


_PAIR_LOCAL = frozenset(vector for _, vector, _ in MEASURES.values())


_OF_A = frozenset((_open_n, _held_n, _above_table_n))


def reads_only_a(condition: Condition) -> bool:
    """Whether the condition's per-pair measure of (a, b) reads nothing of b, so that it is one number per a.

    The per-pair evaluator takes such a measure once for each a, and skips every pair of an a it rules out.
    """
    return condition.naive in _OF_A


def is_pair_local(condition: Condition) -> bool:
    """Whether the condition's measure of (a, b) reads only what concerns the pair.

    That is the geometry of a and b, the gripper state, the table height and the relations evaluated before
    it: every measure of :data:`MEASURES` does; a user's measure may read anything. The update reuses such a
    relation's truth when none of what it reads changed, and measures it only on the pairs still in question.
    """
    return condition.measure in _PAIR_LOCAL


def measured_relation(
    name: str, kinds: tuple[str, str], measures: Sequence[tuple[str, float, float]], words: str
) -> Relation:
    """A user relation whose conditions are measures of :data:`MEASURES` with enter and exit thresholds.

    Raises:
        KeyError: A measure is not one of :data:`MEASURES`.
        ValueError: An exit threshold is below its enter threshold.
    """
    conditions = []
    for measure, enter, exit in measures:
        what, vector, naive = MEASURES[measure]
        if exit < enter:
            raise ValueError(f"exit threshold {exit} is below enter threshold {enter}")
        conditions.append(Condition(what, vector, naive, enter, exit))
    return Relation(name, kinds, tuple(conditions), words)


IS_HOLDING = Relation(
    HOLDING,
    (GRIPPER, OBJECT),
    (
        Condition("gripper closed", _open_v, _open_n, 0.0, 0.0),
        Condition("distance from the TCP to the object's centre", _distance_v, _distance_n, 0.02, 0.04),
    ),
    "{0} holds {1}",
)
IS_STACKED_ON = Relation(
    STACKED_ON,
    (OBJECT, OBJECT),
    (
        _not_held(),
        Condition("gap between the bottom of a and the top of b", _gap_v, _gap_n, 0.01, 0.02),
        Condition("1 - xy footprint overlap / smaller footprint", _no_overlap_v, _no_overlap_n, 0.8, 0.9),
    ),
    "{0} sits on {1}",
)
IS_OCCUPYING_SPOT = Relation(
    OCCUPYING_SPOT,
    (OBJECT, SPOT),
    (
        _not_held(),
        Condition("height of the object's bottom above the table", _above_table_v, _above_table_n, 0.01, 0.02),
        Condition("distance of the object's xy centre outside the spot", _outside_spot_v, _outside_spot_n, 0.0, 0.01),
    ),
    "{0} stands on {1}",
)
IS_CLOSE_TO = Relation(
    CLOSE_TO,
    (OBJECT, OBJECT),
    (Condition("xy distance between the centres", _xy_distance_v, _xy_distance_n, 0.08, 0.10),),
    "{0} is close to {1}",
)

DEFAULT_DERIVED = (
    Derived(GRIPPER_EMPTY, GRIPPER, HOLDING, 0, "{0} holds nothing"),
    Derived(SPOT_EMPTY, SPOT, OCCUPYING_SPOT, 1, "{0} is free"),
    Derived(CLEAR_FROM_TOP, OBJECT, STACKED_ON, 1, "nothing is on top of {0}"),
)


def default_predicates(close_to: bool = False) -> PredicateSet:
    """The default predicates (docs/formats.md, "Default predicates"), with ``is_close_to`` when asked for."""
    relations: tuple[Relation, ...] = (IS_HOLDING, IS_STACKED_ON, IS_OCCUPYING_SPOT)
    if close_to:
        relations = (*relations, IS_CLOSE_TO)
    return PredicateSet(relations, DEFAULT_DERIVED)


def custom_relation(
    name: str,
    kinds: tuple[str, str],
    measure: Callable[[Node, Node, SceneArrays, int, int], float],
    enter: float,
    exit: float,
    words: str = "",
) -> Relation:
    """Builds a user predicate from a per-pair measure; it is true while ``measure <= threshold``.

    Args:
        name: PDDL predicate name (lower case letters, digits and ``_``).
        kinds: The node kind or class of each argument.
        measure: ``measure(node_a, node_b, arrays, ia, ib)`` in any unit.
        enter: Threshold to become true.
        exit: Threshold to stay true; must not be below ``enter``.
        words: Plain-words template with ``{0}`` and ``{1}``.

    Returns:
        The relation, ready for :meth:`PredicateSet.with_relation`.
    """
    if exit < enter:
        raise ValueError(f"exit threshold {exit} is below enter threshold {enter}")

    def naive(sr: SceneRows, done: PairDone, a: int, b: int) -> float:
        return float(measure(sr.nodes[a], sr.nodes[b], sr.arrays, a, b))

    def vector(sa: SceneArrays, done: Done, ia: IntArray, ib: IntArray) -> FloatArray:
        pairs = zip(ia.tolist(), ib.tolist(), strict=True)
        return np.array([float(measure(sa.nodes[a], sa.nodes[b], sa, a, b)) for a, b in pairs], dtype=float)

    words = words or f"{{0}} {name.removeprefix('is_').replace('_', ' ')} {{1}}"
    return Relation(name, kinds, (Condition(name, vector, naive, enter, exit),), words)
