"""Goals that can never hold, caught before any planner runs, with the reason in the teacher's words.

Two sound tests, each of which proves that no sequence of the taught skills reaches the goal:

1. **A fact about one object twice.** Every relation of the predicate set relates two different nodes (a cube
   cannot sit on itself, a gripper cannot hold itself), so a goal fact such as ``(is_stacked_on red red)`` never
   holds, whatever is taught.
2. **Facts that exclude each other.** The h² heuristic (Haslum and Geffner, 2000) computes, from the initial state,
   an over-approximation of the pairs of atoms that can be true together in some reachable state: a pair is
   reachable when both atoms hold initially, or when some grounded action, applicable as far as pairs can tell,
   adds both, or adds one while the other already held with its preconditions and is not deleted. Negative
   preconditions are dropped, which only enlarges the approximation. A pair of goal atoms outside it cannot hold
   together in any state the skills reach: for instance two cubes standing on one spot when every placing skill
   needs a free spot, or a cube standing on a spot and sitting on another cube. The test runs over the grounded
   task (:func:`onedemo.planning.grounding.ground`) and is skipped for tasks with more than :data:`MAX_ATOMS`
   atoms, where it would cost more than it saves.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping

from onedemo.names import original_name
from onedemo.planning.grounding import GroundAction, ground
from onedemo.planning.problem import Fact
from onedemo.planning.task import PlanningTask

MAX_ATOMS = 400
"""Above this many atoms the pairwise test is skipped."""

Pair = frozenset[Fact]


def impossible_goal(task: PlanningTask, words: Mapping[str, str]) -> str | None:
    """Why the task's goal can never hold, in words with the PDDL beside it; ``None`` when no test proves it."""
    goal = [g for g in task.problem.goal if not g.negated]
    for fact in goal:
        if len(fact.args) == 2 and fact.args[0] == fact.args[1]:
            return f"{_say(fact, words)} can never hold: {fact.label} relates two different things ({fact.pddl()})"
    actions = ground(task.domain, task.problem)
    atoms = {*task.problem.init, *(f for a in actions for f in (*a.pre_pos, *a.add))}
    if len(atoms) > MAX_ATOMS or len(goal) < 2:
        return None
    singles, pairs = reachable_pairs(frozenset(task.problem.init), actions)
    for a, b in itertools.combinations(sorted(goal), 2):
        if a in singles and b in singles and frozenset((a, b)) not in pairs:
            return (
                f"{_say(a, words)} and {_say(b, words)} can never hold together: no sequence of the taught skills "
                f"from this scene makes both true ({a.pddl()} {b.pddl()})"
            )
    return None


def reachable_pairs(init: frozenset[Fact], actions: list[GroundAction]) -> tuple[set[Fact], set[Pair]]:
    """The h² fixpoint: the atoms and the pairs of atoms that may hold together in a reachable state."""
    singles = set(init)
    pairs: set[Pair] = {frozenset((a, b)) for a in init for b in init}
    changed = True
    while changed:
        changed = False
        for action in actions:
            pre = action.pre_pos
            if not pre <= singles or any(frozenset((p, q)) not in pairs for p in pre for q in pre):
                continue
            new = {frozenset((p, q)) for p in action.add for q in action.add}
            for q in singles - action.delete - action.add:
                if frozenset((q, q)) in pairs and all(frozenset((q, p)) in pairs for p in pre):
                    new.update(frozenset((p, q)) for p in action.add)
            if not action.add <= singles or not new <= pairs:
                singles |= action.add
                pairs |= new
                changed = True
    return singles, pairs


def _say(fact: Fact, words: Mapping[str, str]) -> str:
    names = [repr(original_name(a)) for a in fact.args]
    template = words.get(fact.label)
    return template.format(*names) if template else f"{fact.label}({', '.join(names)})"
