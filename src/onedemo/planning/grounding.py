r"""The one STRIPS semantics of onedemo: grounding an action on objects, applicability, the successor state.

A binding maps each parameter variable of an action schema to an object, in parameter order.
:func:`ground_step` grounds one schema on given objects; :func:`ground` grounds every schema of a domain
on every tuple of a problem's objects whose types fit its parameters (an object fits a type when the type is
the object's or one of its ancestors), leaving out tuples that break an inequality. A grounded action is
applicable in a state (a ``frozenset`` of true atoms) when every positive precondition is in it, no negated
one is, and no two parameters that must differ are bound to the same object; :meth:`GroundAction.missing`
names what fails, in the schema's order. :func:`apply` returns the successor ``(state \ delete) ∪ add``
(deletes first, then adds, as PDDL prescribes), and :meth:`GroundAction.unmet_effects` names the effects a
state observed after the step does not show.

Atoms are :class:`~onedemo.planning.problem.Fact` values over any names: PDDL object names when the planner's
problem is checked (plan validation, the diagnosis), the cell's original names when the executor checks a
step against the live semantic network (:func:`facts_of`). The same functions serve the central property
(every learned skill, grounded on its demonstration's objects, maps the observed start to the observed end).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import cached_property

from onedemo.planning.pddl import Action, Domain
from onedemo.planning.problem import Fact, Problem
from onedemo.scene.network import Triplet
from onedemo.skill.model import Literal

State = frozenset[Fact]


@dataclass(frozen=True)
class GroundAction:
    """One action applied to objects: ``name(args…)`` with its grounded conditions and effects.

    Attributes:
        name: The action's name.
        args: The objects, in parameter order.
        preconditions: The grounded precondition literals, in the schema's order.
        effects: The grounded effect literals, in the schema's order (negated: deleted).
        clashes: The pairs of objects bound to parameters that must differ, when the binding breaks an inequality.
    """

    name: str
    args: tuple[str, ...]
    preconditions: tuple[Fact, ...]
    effects: tuple[Fact, ...]
    clashes: tuple[tuple[str, str], ...] = ()

    @cached_property
    def pre_pos(self) -> frozenset[Fact]:
        """The atoms that must hold."""
        return frozenset(f for f in self.preconditions if not f.negated)

    @cached_property
    def pre_neg(self) -> frozenset[Fact]:
        """The atoms that must not hold."""
        return frozenset(f.atom for f in self.preconditions if f.negated)

    @cached_property
    def add(self) -> frozenset[Fact]:
        """The atoms the action makes true."""
        return frozenset(f for f in self.effects if not f.negated)

    @cached_property
    def delete(self) -> frozenset[Fact]:
        """The atoms the action makes false."""
        return frozenset(f.atom for f in self.effects if f.negated)

    def pddl(self) -> str:
        """The step in plan form, ``(name arg…)``."""
        return "(" + " ".join((self.name, *self.args)) + ")"

    def is_applicable(self, state: State) -> bool:
        """Whether every precondition holds in ``state`` and no inequality is broken."""
        return not self.clashes and self.pre_pos <= state and not (self.pre_neg & state)

    def missing(self, state: State) -> list[Fact]:
        """What keeps the action from applying in ``state``: the failed literals, then each broken inequality.

        A broken inequality is the literal ``(not (= a b))``, which fails because both parameters are ``a``.
        """
        failed = [f for f in self.preconditions if not holds(state, f)]
        return failed + [Fact("=", pair, True) for pair in self.clashes]

    def unmet_effects(self, state: State) -> list[Fact]:
        """The effect literals that do not hold in ``state`` (a state observed after the step)."""
        return [f for f in self.effects if not holds(state, f)]


def apply(state: State, action: GroundAction) -> State:
    """The state after ``action`` (deletes first, then adds)."""
    return (state - action.delete) | action.add


def holds(state: State, literal: Fact) -> bool:
    """Whether a (possibly negated) literal holds in ``state``."""
    return (literal.atom in state) != literal.negated


def ground_step(action: Action, args: Sequence[str]) -> GroundAction:
    """The grounding of ``action`` on ``args`` (a broken inequality is recorded in ``clashes``).

    Raises:
        ValueError: ``args`` has not one object per parameter.
    """
    if len(args) != len(action.parameters):
        raise ValueError(f"{action.name} takes {len(action.parameters)} objects, got {len(args)}")
    binding = {var: arg for (var, _), arg in zip(action.parameters, args, strict=True)}
    clashes = tuple((binding[a], binding[b]) for a, b in action.inequalities if binding[a] == binding[b])
    return GroundAction(
        action.name,
        tuple(args),
        tuple(_fact(lit, binding) for lit in action.preconditions),
        tuple(_fact(lit, binding) for lit in action.effects),
        clashes,
    )


def ground(domain: Domain, problem: Problem) -> list[GroundAction]:
    """Every grounding of every action of the domain over the problem's objects that keeps its inequalities."""
    by_type: dict[str, list[str]] = {}
    for obj, pddl_type in problem.objects:
        for ancestor in domain.ancestors(pddl_type):
            by_type.setdefault(ancestor, []).append(obj)
    out: list[GroundAction] = []
    for action in domain.actions:
        pools = [sorted(by_type.get(pddl_type, [])) for _, pddl_type in action.parameters]
        for values in itertools.product(*pools):
            grounded = ground_step(action, values)
            if not grounded.clashes:
                out.append(grounded)
    return out


def facts_of(triplets: Iterable[Triplet]) -> State:
    """A semantic network's facts as a state over the cell's own names."""
    return frozenset(Fact(t.label, t.nodes) for t in triplets)


def _fact(lit: Literal, binding: dict[str, str]) -> Fact:
    return Fact(lit.label, tuple(binding[a] for a in lit.args), lit.negated)
