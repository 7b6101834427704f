"""Why there is no plan: relaxed reachability over the grounded domain, told in the teacher's words.

Delete relaxation over literals: a positive literal is reachable when it holds initially or a reachable
action adds it; a negative one when its atom is initially false or a reachable action deletes it; an
action is reachable when all its preconditions are. A goal literal outside this fixpoint can be reached by
no sequence of taught skills at all. For each such literal the diagnosis walks back through its achievers
(the grounded actions that would make it true, or false) to the literals that *no* grounded action makes
true (or false) — the missing skill — and groups them by predicate and polarity. Each group is explained
in words from the predicate's vocabulary (what no skill does, and which demonstration would supply it)
and in PDDL.

The walk can end without such a literal: the achievers may form a cycle (placing a cube needs holding it,
holding it needs it on a spot, and a cube that starts on another cube is on none), or every goal literal is
reachable on its own and the goals interact. Then the diagnosis looks at the objects the goal is about and
reports the relations they start in that no grounded action ever makes false — "the red cube starts on the
green one and no taught skill takes a cube off another one" is the missing skill of a domain without
unstacking. Only when there is none either does it say that the goals interact.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from onedemo.names import original_name
from onedemo.planning.grounding import GroundAction, ground
from onedemo.planning.pddl import Domain
from onedemo.planning.problem import Fact, Problem
from onedemo.scene.predicates import CLEAR_FROM_TOP, GRIPPER_EMPTY, HOLDING, OCCUPYING_SPOT, SPOT_EMPTY, STACKED_ON

PHRASES: Mapping[tuple[str, bool], tuple[str, str]] = {
    (CLEAR_FROM_TOP, True): ("makes a stacked {0} clear from the top", "taking {off}"),
    (CLEAR_FROM_TOP, False): ("puts anything on top of a {0}", "stacking an object on a {0}"),
    (STACKED_ON, True): ("puts a {0} on {1b}", "stacking a {0} on {1b}"),
    (STACKED_ON, False): ("takes a {0} off {1b}", "taking a {0} off {1b}"),
    (HOLDING, True): ("makes the gripper hold a {1}", "picking up a {1}"),
    (HOLDING, False): ("makes the gripper let go of a {1}", "putting a held {1} down"),
    (OCCUPYING_SPOT, True): ("puts a {0} down on a {1}", "putting a {0} down on a free {1}"),
    (OCCUPYING_SPOT, False): ("takes a {0} away from a {1}", "picking a {0} up from a {1}"),
    (SPOT_EMPTY, True): ("frees an occupied {0}", "picking an object up from a {0}"),
    (SPOT_EMPTY, False): ("puts anything on a free {0}", "putting an object down on a free {0}"),
    (GRIPPER_EMPTY, True): ("empties the {0}", "putting a held object down"),
    (GRIPPER_EMPTY, False): ("makes the {0} hold anything", "picking an object up"),
}
"""(predicate, made true?) → what no skill does and which demonstration supplies it, over argument classes."""


@dataclass(frozen=True)
class Missing:
    """Literals no taught skill makes true (``want``) or false, all of one predicate.

    Attributes:
        label: The predicate.
        want: ``True`` when no skill makes them true, ``False`` when none makes them false.
        literals: The grounded literals (negated when they should become false).
        words: What no taught skill does, e.g. "no taught skill makes a stacked cube clear from the top".
        demonstrate: The demonstration that would supply it, e.g. "demonstrate taking a cube off another one".
    """

    label: str
    want: bool
    literals: tuple[Fact, ...]
    words: str
    demonstrate: str

    @property
    def pddl(self) -> str:
        """The PDDL statement: no action adds (or deletes) these atoms."""
        verb = "adds" if self.want else "deletes"
        return f"no action {verb} " + " ".join(f.atom.pddl() for f in self.literals)


@dataclass(frozen=True)
class Diagnosis:
    """The goal literals out of reach and the missing skills behind them."""

    unreachable: tuple[Fact, ...]
    missing: tuple[Missing, ...]

    @property
    def reason(self) -> str:
        """One line in the teacher's words."""
        if not self.unreachable:
            return (
                "each goal fact can be reached on its own, but the taught skills cannot reach them all together "
                "(the goal facts conflict, or a needed skill undoes another's work)"
            )
        if not self.missing:
            return (
                "the goal facts "
                + " ".join(f.pddl() for f in self.unreachable)
                + " are out of reach of every taught skill"
            )
        return "; ".join(f"{m.words} — {m.demonstrate}" for m in self.missing)

    def lines(self) -> list[str]:
        """The reason in words, then the PDDL detail."""
        out = [self.reason]
        if self.unreachable:
            out.append(
                "goal facts no sequence of taught skills reaches: " + " ".join(f.pddl() for f in self.unreachable)
            )
        out += [f"PDDL: {m.pddl}" for m in self.missing]
        return out


def reachable(actions: Sequence[GroundAction], init: Iterable[Fact]) -> tuple[set[Fact], set[Fact], list[GroundAction]]:
    """The delete-relaxed fixpoint: atoms made true, atoms made false, and the reachable actions."""
    initial = frozenset(init)
    true, deleted = set(initial), set[Fact]()
    done: list[GroundAction] = []
    pending = list(actions)
    changed = True
    while changed:
        changed = False
        rest = []
        for action in pending:
            if action.pre_pos <= true and all(f not in initial or f in deleted for f in action.pre_neg):
                true |= action.add
                deleted |= action.delete
                done.append(action)
                changed = True
            else:
                rest.append(action)
        pending = rest
    return true, deleted, done


def diagnose(domain: Domain, problem: Problem, actions: Sequence[GroundAction] | None = None) -> Diagnosis:
    """Explains why ``problem`` has no plan in ``domain``.

    Args:
        domain: The assembled domain.
        problem: The problem without a plan.
        actions: The grounded actions, when already computed.
    """
    actions = list(actions) if actions is not None else ground(domain, problem)
    initial = frozenset(problem.init)
    true, deleted, _ = reachable(actions, initial)

    def reached(lit: Fact) -> bool:
        return lit.atom not in initial or lit.atom in deleted if lit.negated else lit in true

    unreachable = tuple(g for g in problem.goal if not reached(g))
    leaves: set[Fact] = set()
    seen: set[Fact] = set()
    stack = list(unreachable)
    while stack:
        lit = stack.pop()
        if lit in seen:
            continue
        seen.add(lit)
        achievers = [a for a in actions if (lit.atom in a.delete if lit.negated else lit in a.add)]
        if not achievers:
            leaves.add(lit)
        for action in achievers:
            stack += [p for p in action.pre_pos if not reached(p)]
            stack += [Fact(n.label, n.args, True) for n in action.pre_neg if not reached(Fact(n.label, n.args, True))]
    if not leaves:
        leaves = _stuck(problem, actions, unreachable or problem.goal)
    return Diagnosis(unreachable, _group(leaves, problem))


def _stuck(problem: Problem, actions: Sequence[GroundAction], goals: Iterable[Fact]) -> set[Fact]:
    """The binary relations of the goal's objects that hold initially and that no grounded action deletes."""
    initial = frozenset(problem.init)
    wanted = {g.atom for g in problem.goal if not g.negated}
    objects = {a for g in goals if (g.atom in initial) == g.negated for a in g.args}  # goals not yet true
    deletable: set[Fact] = set()
    for action in actions:
        deletable |= action.delete
    return {
        Fact(f.label, f.args, True)
        for f in initial
        if len(f.args) == 2 and objects.intersection(f.args) and f not in deletable and f not in wanted
    }


def _group(leaves: set[Fact], problem: Problem) -> tuple[Missing, ...]:
    groups: dict[tuple[str, bool, tuple[str, ...]], list[Fact]] = {}
    types = problem.object_types
    for lit in sorted(leaves):
        classes = tuple(original_name(types[a]) for a in lit.args)
        groups.setdefault((lit.label, not lit.negated, classes), []).append(lit)
    out = []
    for (label, want, classes), lits in sorted(groups.items()):
        words, demonstrate = _phrases(label, want, classes, lits[0], problem)
        out.append(Missing(label, want, tuple(lits), f"no taught skill {words}", f"demonstrate {demonstrate}"))
    return tuple(out)


def _phrases(label: str, want: bool, classes: tuple[str, ...], lit: Fact, problem: Problem) -> tuple[str, str]:
    template = PHRASES.get((label, want))
    if template is None:
        args = ", ".join(f"a {c}" for c in classes)
        state = f"{label}({args})"
        if want:
            return f"makes {state} true", f"a skill that starts without {state} and ends with it"
        return f"makes {state} false", f"a skill that starts with {state} and ends without it"
    fill = {f"{i}": c for i, c in enumerate(classes)}
    if len(classes) > 1:
        fill["1b"] = "another one" if classes[1] == classes[0] else f"a {classes[1]}"
    if classes:
        top = _covering(lit, problem) or classes[0]
        fill["off"] = f"a {top} off " + ("another one" if top == classes[0] else f"a {classes[0]}")
    return template[0].format(*classes, **fill), template[1].format(*classes, **fill)


def _covering(lit: Fact, problem: Problem) -> str | None:
    """The class of the object sitting on ``lit``'s first argument initially, if any."""
    types = problem.object_types
    for fact in problem.init:
        if fact.label == STACKED_ON and lit.args and fact.args[1] == lit.args[0]:
            return original_name(types[fact.args[0]])
    return None
