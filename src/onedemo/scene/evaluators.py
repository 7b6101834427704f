"""The three evaluators of one relation in one update: vectorised, per pair, and naive.

Each gives the relation's truth over the current nodes with hysteresis: a pair holds when every measure is
within its *enter* threshold, or when it held before and every measure is within its *exit* threshold.

- :func:`relation_vector` measures the candidate pairs at once with numpy (the measures' ``measure`` twins).
  When a relation has a spatial condition (:func:`onedemo.scene.predicates.reach`) and there are many
  candidates, only the pairs whose xy boxes are within that condition's reach are measured, found with one
  box-gap test over the block of candidate pairs (taken with a small margin against rounding, so that no
  pair that could hold is skipped). A pair out of the running (a measure beyond its exit threshold, or its
  enter threshold when it did not hold before) is not measured any further.
- :func:`relation_pairs` walks the candidate pairs one at a time in plain Python floats (the ``naive``
  twins over :class:`~onedemo.scene.geometry_rows.SceneRows`) and stops measuring a pair as soon as it is out
  of the running; a measure that reads only a (the gripper state, "a not held", a's height) is taken once
  per a. In a cell of a few nodes this is several times faster than numpy, whose calls cost more
  than the arithmetic over a handful of pairs.
- :func:`relation_naive` measures every condition of every ordered pair of distinct nodes, checking the
  kinds pair by pair: the reference of the differential tests and of the benchmark.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from onedemo.scene.geometry_arrays import BoolArray, FloatArray, IntArray, Layout, SceneArrays
from onedemo.scene.geometry_rows import SceneRows
from onedemo.scene.predicates import PairDone, PairMeasure, Relation, is_pair_local, matches, reach, reads_only_a

PRUNE_FROM = 64
"""Candidate pairs above which the box-gap test pays for itself."""

Pairs = frozenset[tuple[int, int]]
"""A relation's truth as the index pairs (row of a, row of b) where it holds."""


@dataclass(frozen=True)
class Candidates:
    """The ordered pairs of distinct nodes whose kinds fit, and the block they lie in.

    Attributes:
        ia: Row of a of each pair.
        ib: Row of b of each pair.
        rows: The rows that may be a (the block's rows).
        cols: The rows that may be b.
        distinct: Over the block, whether the row and the column are different nodes.
        involved: Every row in a pair.
    """

    ia: IntArray
    ib: IntArray
    rows: IntArray
    cols: IntArray
    distinct: BoolArray
    involved: frozenset[int]

    @cached_property
    def by_row(self) -> tuple[tuple[int, tuple[int, ...]], ...]:
        """The pairs as Python ints, grouped by a: ``(a, (b, …))`` for each a with a pair (made when first read)."""
        rows = self.rows.tolist()
        cols = self.cols.tolist()
        return tuple((a, tuple(b for b in cols if b != a)) for a in rows if len(cols) > (a in cols))


def candidates(kinds: tuple[str, str], layout: Layout) -> Candidates:
    """The candidate pairs of ``kinds`` over the layout (made once per layout)."""
    key = ("pairs", kinds)
    found = layout.cache.get(key)
    if isinstance(found, Candidates):
        return found
    first = np.array([matches(kinds[0], node) for node in layout.nodes], dtype=bool)
    second = np.array([matches(kinds[1], node) for node in layout.nodes], dtype=bool)
    mask = np.outer(first, second)
    np.fill_diagonal(mask, False)
    ia, ib = np.nonzero(mask)
    rows, cols = np.nonzero(first)[0], np.nonzero(second)[0]
    involved = frozenset(rows.tolist()) | frozenset(cols.tolist())
    made = Candidates(ia, ib, rows, cols, np.asarray(rows[:, None] != cols[None, :]), involved)
    layout.cache[key] = made
    return made


Test = tuple[PairMeasure, float, float]
"""A per-pair measure with its enter and exit thresholds."""


@dataclass(frozen=True, eq=False)
class Prepared:
    """A relation made ready for one layout (remembered in the layout, per relation object).

    Attributes:
        relation: The relation.
        found: Its candidate pairs.
        local: Which of its conditions are pair-local (:func:`onedemo.scene.predicates.is_pair_local`).
        of_a: The per-pair tests of the conditions that read only a.
        of_pair: The per-pair tests of the other conditions.
        bounds: The finite reach of each spatial condition (:func:`onedemo.scene.predicates.reach`), none when
            the candidates are too few for the box-gap test to pay.
    """

    relation: Relation
    found: Candidates
    local: tuple[bool, ...]
    of_a: tuple[Test, ...]
    of_pair: tuple[Test, ...]
    bounds: tuple[tuple[float, bool], ...]


def prepared(relation: Relation, layout: Layout) -> Prepared:
    """``relation`` made ready for ``layout`` (made once per layout and relation)."""
    key = ("prepared", id(relation))
    found = layout.cache.get(key)
    if isinstance(found, Prepared) and found.relation is relation:
        return found
    conditions = relation.conditions
    found = candidates(relation.kinds, layout)
    bounds = tuple(bound for bound in map(reach, conditions) if bound[0] < math.inf)
    made = Prepared(
        relation,
        found,
        tuple(map(is_pair_local, conditions)),
        tuple((c.naive, c.enter, c.exit) for c in conditions if reads_only_a(c)),
        tuple((c.naive, c.enter, c.exit) for c in conditions if not reads_only_a(c)),
        bounds if len(found.ia) > PRUNE_FROM else (),
    )
    layout.cache[key] = made
    return made


def relation_vector(
    ready: Prepared,
    arrays: SceneArrays,
    done: Mapping[str, BoolArray],
    before: BoolArray,
    gaps: dict[tuple[str, str], FloatArray],
) -> BoolArray:
    """The relation over its near candidate pairs, measured with numpy, as an (N, N) truth matrix.

    The pair-local measures are taken only on the pairs still in the running (the same numbers, pair by
    pair); any other measure on all.
    """
    n = len(arrays.nodes)
    ia, ib = _near_pairs(ready, arrays, gaps)
    enter = np.ones(len(ia), dtype=bool)
    stay = before[ia, ib]
    for condition, is_local in zip(ready.relation.conditions, ready.local, strict=True):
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


def relation_pairs(ready: Prepared, rows: SceneRows, done: PairDone, before: Pairs) -> Pairs:
    """The relation over its candidate pairs, measured one pair at a time in plain floats.

    The measures that read nothing of b (:func:`onedemo.scene.predicates.reads_only_a`) are taken once per a,
    on its first pair; an a they put out of the running has none of its pairs measured.
    """
    of_a, of_pair = ready.of_a, ready.of_pair
    out = []
    for a, bs in ready.found.by_row:
        enter_a, stay_a = True, True
        for measure, enter_at, exit_at in of_a:
            value = measure(rows, done, a, bs[0])
            enter_a = enter_a and value <= enter_at
            stay_a = stay_a and value <= exit_at
        if not (enter_a or stay_a):
            continue
        for b in bs:
            enter, stay = enter_a, stay_a and (a, b) in before
            for measure, enter_at, exit_at in of_pair:
                if not (enter or stay):
                    break
                value = measure(rows, done, a, b)
                enter = enter and value <= enter_at
                stay = stay and value <= exit_at
            if enter or stay:
                out.append((a, b))
    return frozenset(out)


def relation_naive(ready: Prepared, rows: SceneRows, done: PairDone, before: Pairs) -> Pairs:
    """The relation over every ordered pair of distinct nodes, every measure taken: the reference."""
    relation, nodes = ready.relation, rows.nodes
    out = set()
    for a in range(len(nodes)):
        for b in range(len(nodes)):
            if a == b:
                continue
            if not (matches(relation.kinds[0], nodes[a]) and matches(relation.kinds[1], nodes[b])):
                continue
            measures = [(c.naive(rows, done, a, b), c) for c in relation.conditions]
            enter = all(m <= c.enter for m, c in measures)
            stay = all(m <= c.exit for m, c in measures)
            if enter or ((a, b) in before and stay):
                out.add((a, b))
    return frozenset(out)


def _near_pairs(
    ready: Prepared, arrays: SceneArrays, gaps: dict[tuple[str, str], FloatArray]
) -> tuple[IntArray, IntArray]:
    """The candidate pairs of the relation that are near enough for its spatial conditions."""
    found = ready.found
    if not ready.bounds:
        return found.ia, found.ib
    kinds = ready.relation.kinds
    gap = gaps.get(kinds)
    if gap is None:
        gap = gaps[kinds] = _box_gap(arrays, found)
    slack = 1e-9 + 1e-12 * arrays.xy_extent  # rounding in the gap: never skip a pair that could hold
    near = found.distinct.copy()
    for margin, upright in ready.bounds:
        within = gap <= margin + slack
        if upright:
            rotation = arrays.rotation[found.cols]
            within |= ~((rotation[:, 0, 2] == 0.0) & (rotation[:, 1, 2] == 0.0))[None, :]
        near &= within
    r, c = np.nonzero(near)
    return found.rows[r], found.cols[c]


def _box_gap(arrays: SceneArrays, found: Candidates) -> FloatArray:
    """For each pair of the block, the larger of the x and y gaps between the two xy boxes (< 0: overlapping)."""
    rows, cols = found.rows, found.cols
    gaps = []
    for low, high in ((arrays.low_x, arrays.high_x), (arrays.low_y, arrays.high_y)):
        low_r, low_c, high_r, high_c = low.take(rows), low.take(cols), high.take(rows), high.take(cols)
        gaps.append(np.maximum(low_r[:, None], low_c[None, :]) - np.minimum(high_r[:, None], high_c[None, :]))
    return np.asarray(np.maximum(gaps[0], gaps[1]))
