"""How many problems a domain could solve at best, given the kinds of skill it was taught.

A learned domain can only do what its skills do. In the independent reference model (:mod:`onedemo.study.
reference`) a domain of kinds K — the reference actions its skills translate to, e.g. pick, place and stack but
no unstack — solves a problem (init, goal) at best when the goal arrangement is reachable from the init one by
actions of K alone. :func:`reachable` searches the arrangement graph breadth-first (a move takes the top cube of
a stack, or a cube standing alone on its spot, to an empty spot or onto another stack's top; which moves are
allowed depends on K), and :func:`ceiling` is the fraction of a campaign's problems a domain of kinds K could
solve: the planning success no learner can exceed with those skills.

:func:`best_case` answers the question behind the paper's Table 4 for a domain with missing kinds: over *every*
choice of N distinct arrangements of the cell, at most how many of the N² − N problems are solvable? It is a
small 0–1 program (choose N arrangements ``x_a``; a solvable ordered pair counts when both ends are chosen,
``y_ab <= x_a``, ``y_ab <= x_b``; maximise Σ y), solved exactly with SciPy's ``milp`` (HiGHS).
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Collection, Sequence

import numpy as np

from onedemo.study.arrangement import Arrangement, arrangement_from

REFERENCE_VERBS = ("pick", "place", "stack", "unstack")
"""The reference model's four actions."""


def all_arrangements(cubes: Sequence[str], spots: Sequence[str]) -> list[Arrangement]:
    """Every arrangement of the cubes in stacks on the spots, sorted."""
    found: set[Arrangement] = set()
    for order in itertools.permutations(sorted(cubes)):
        for where in itertools.product(sorted(spots), repeat=len(order)):
            stacks: dict[str, list[str]] = {s: [] for s in spots}
            for cube, spot in zip(order, where, strict=True):
                stacks[spot].append(cube)
            found.add(arrangement_from(stacks, spots))
    return sorted(found, key=lambda a: a.stacks)


def _moves(arrangement: Arrangement, verbs: frozenset[str]) -> list[Arrangement]:
    stacks = dict(arrangement.stacks)
    spots = [s for s, _ in arrangement.stacks]
    out = []
    for source, cubes in arrangement.stacks:
        if not cubes:
            continue
        take = "pick" if len(cubes) == 1 else "unstack"
        if take not in verbs:
            continue
        for target in spots:
            if target == source:
                continue
            put = "place" if not stacks[target] else "stack"
            if put not in verbs:
                continue
            moved = {s: list(c) for s, c in arrangement.stacks}
            moved[target].append(moved[source].pop())
            out.append(arrangement_from(moved, spots))
    return out


@functools.lru_cache(maxsize=1024)
def reachable(init: Arrangement, verbs: frozenset[str]) -> frozenset[Arrangement]:
    """Every arrangement reachable from ``init`` with the reference actions ``verbs`` (``init`` included)."""
    seen = {init}
    frontier = [init]
    while frontier:
        nxt = []
        for arrangement in frontier:
            for moved in _moves(arrangement, verbs):
                if moved not in seen:
                    seen.add(moved)
                    nxt.append(moved)
        frontier = nxt
    return frozenset(seen)


def ceiling(arrangements: Sequence[Arrangement], verbs: Collection[str]) -> float:
    """The fraction of the ordered pairs (init ≠ goal) of ``arrangements`` solvable with ``verbs``."""
    kinds = frozenset(verbs)
    pairs = [(a, b) for i, a in enumerate(arrangements) for j, b in enumerate(arrangements) if i != j]
    if not pairs:
        return 0.0
    return sum(b in reachable(a, kinds) for a, b in pairs) / len(pairs)


def best_case(n: int, verbs: Collection[str], cubes: Sequence[str], spots: Sequence[str]) -> int:
    """At most how many of the n² − n problems over n distinct arrangements are solvable with ``verbs``.

    Raises:
        ValueError: There are fewer than ``n`` arrangements of the cell.
    """
    from scipy.optimize import Bounds, LinearConstraint, milp

    everything = all_arrangements(cubes, spots)
    if n > len(everything):
        raise ValueError(f"expected at most {len(everything)} distinct arrangements, found n = {n}")
    kinds = frozenset(verbs)
    index = {a: i for i, a in enumerate(everything)}
    pairs = [(index[a], index[b]) for a in everything for b in reachable(a, kinds) if b != a]
    if len(pairs) == len(everything) * (len(everything) - 1):
        return n * n - n  # the arrangement graph is strongly connected: every choice solves every pair
    m, k = len(everything), len(pairs)
    cost = np.concatenate([np.zeros(m), -np.ones(k)])
    rows = np.zeros((1 + 2 * k, m + k))
    rows[0, :m] = 1.0
    for p, (a, b) in enumerate(pairs):
        rows[1 + 2 * p, [m + p, a]] = (1.0, -1.0)
        rows[2 + 2 * p, [m + p, b]] = (1.0, -1.0)
    lower = np.concatenate([[n], np.full(2 * k, -np.inf)])
    upper = np.concatenate([[n], np.zeros(2 * k)])
    result = milp(
        cost,
        constraints=LinearConstraint(rows, lower, upper),
        integrality=np.ones(m + k),
        bounds=Bounds(0, 1),
    )
    return round(float(-result.fun))
