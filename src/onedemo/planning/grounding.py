"""Grounding a domain over a problem's objects, and the plain state semantics of STRIPS with negation.

:func:`ground` instantiates every action with every tuple of objects whose types fit its parameters (an
object fits a type when the type is the object's or one of its ancestors) and drops the tuples that break
an inequality. A :class:`GroundAction` holds its positive and negative preconditions and its add and delete
lists as sets of atoms; a state is a ``frozenset`` of true atoms and :func:`apply` returns a new one
(deletes first, then adds, as PDDL prescribes). This is the reference semantics the diagnosis and the tests
reason with; the planners never see it.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from dataclasses import dataclass

from onedemo.planning.pddl import Action, Domain
from onedemo.planning.problem import Fact, Problem
from onedemo.skill.model import Literal

State = frozenset[Fact]


@dataclass(frozen=True)
class GroundAction:
    """One action applied to objects: ``name(args…)`` with its grounded conditions and effects."""

    name: str
    args: tuple[str, ...]
    pre_pos: frozenset[Fact]
    pre_neg: frozenset[Fact]
    add: frozenset[Fact]
    delete: frozenset[Fact]

    def pddl(self) -> str:
        """The step in plan form, ``(name arg…)``."""
        return "(" + " ".join((self.name, *self.args)) + ")"

    def is_applicable(self, state: State) -> bool:
        """Whether every precondition holds in ``state``."""
        return self.pre_pos <= state and not (self.pre_neg & state)


def apply(state: State, action: GroundAction) -> State:
    """The state after ``action`` (deletes first, then adds)."""
    return (state - action.delete) | action.add


def ground(domain: Domain, problem: Problem) -> list[GroundAction]:
    """Every grounding of every action of the domain over the problem's objects."""
    by_type: dict[str, list[str]] = {}
    for obj, pddl_type in problem.objects:
        for ancestor in domain.ancestors(pddl_type):
            by_type.setdefault(ancestor, []).append(obj)
    out: list[GroundAction] = []
    for action in domain.actions:
        out.extend(_ground_action(action, by_type))
    return out


def _ground_action(action: Action, by_type: dict[str, list[str]]) -> Iterable[GroundAction]:
    variables = [var for var, _ in action.parameters]
    pools = [sorted(by_type.get(pddl_type, [])) for _, pddl_type in action.parameters]
    for values in itertools.product(*pools):
        binding = dict(zip(variables, values, strict=True))
        if any(binding[a] == binding[b] for a, b in action.inequalities):
            continue
        pre = [_fact(lit, binding) for lit in action.preconditions]
        eff = [_fact(lit, binding) for lit in action.effects]
        yield GroundAction(
            action.name,
            tuple(values),
            frozenset(f for f, neg in pre if not neg),
            frozenset(f for f, neg in pre if neg),
            frozenset(f for f, neg in eff if not neg),
            frozenset(f for f, neg in eff if neg),
        )


def ground_step(action: Action, args: tuple[str, ...]) -> GroundAction | None:
    """The grounding of ``action`` on ``args``, or ``None`` when the arity is wrong or an inequality breaks."""
    if len(args) != len(action.parameters):
        return None
    binding = dict(zip((var for var, _ in action.parameters), args, strict=True))
    if any(binding[a] == binding[b] for a, b in action.inequalities):
        return None
    pre = [_fact(lit, binding) for lit in action.preconditions]
    eff = [_fact(lit, binding) for lit in action.effects]
    return GroundAction(
        action.name,
        args,
        frozenset(f for f, neg in pre if not neg),
        frozenset(f for f, neg in pre if neg),
        frozenset(f for f, neg in eff if not neg),
        frozenset(f for f, neg in eff if neg),
    )


def _fact(lit: Literal, binding: dict[str, str]) -> tuple[Fact, bool]:
    return Fact(lit.label, tuple(binding[a] for a in lit.args)), lit.negated


def holds(state: State, literal: Fact) -> bool:
    """Whether a (possibly negated) literal holds in ``state``."""
    return (literal.atom in state) != literal.negated
