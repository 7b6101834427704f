r"""Grounding a lifted skill on objects and applying it to a state (STRIPS semantics).

A binding maps each parameter variable to an object. The grounded skill is applicable in a state (a set
of triplets) when every positive precondition is in it, every negated one is not, and the parameters that
must differ are bound to different objects; applying it removes the delete effects and adds the add
effects: s' = (s \ del) ∪ add. This is the meaning the planner gives a skill, and the check the executor
makes against the live semantic network before and after each step.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence, Set

from onedemo.scene.network import Triplet
from onedemo.skill.model import Literal, Skill


def binding(skill: Skill, args: Sequence[str]) -> dict[str, str]:
    """Maps the skill's parameter variables to ``args`` in order."""
    if len(args) != len(skill.parameters):
        raise ValueError(f"{skill.name} takes {len(skill.parameters)} objects, got {len(args)}")
    return {p.var: a for p, a in zip(skill.parameters, args, strict=True)}


def ground(lit: Literal, bound: Mapping[str, str]) -> Triplet:
    """The triplet of a literal under a binding (the negation flag is dropped)."""
    return Triplet(lit.label, tuple(bound[a] for a in lit.args))


def unmet_preconditions(state: Set[Triplet], skill: Skill, args: Sequence[str]) -> list[str]:
    """The preconditions that do not hold in ``state``, in PDDL over the objects; empty when applicable."""
    bound = binding(skill, args)
    unmet = _unmet(state, skill.preconditions, bound)
    unmet += [f"(not (= {bound[a]} {bound[b]}))" for a, b in skill.inequalities if bound[a] == bound[b]]
    return unmet


def apply(state: Set[Triplet], skill: Skill, args: Sequence[str]) -> frozenset[Triplet]:
    r"""The state after the grounded skill: ``(state \ delete) ∪ add``."""
    bound = binding(skill, args)
    delete = {ground(lit, bound) for lit in skill.effects if lit.negated}
    add = {ground(lit, bound) for lit in skill.effects if not lit.negated}
    return frozenset((set(state) - delete) | add)


def unmet_effects(state: Set[Triplet], skill: Skill, args: Sequence[str]) -> list[str]:
    """The effects that do not hold in ``state`` after the step, in PDDL over the objects."""
    return _unmet(state, skill.effects, binding(skill, args))


def _unmet(state: Set[Triplet], literals: Sequence[Literal], bound: Mapping[str, str]) -> list[str]:
    """The literals that do not hold in ``state`` under ``bound``, in PDDL."""
    unmet = []
    for lit in literals:
        fact = ground(lit, bound)
        if (fact in state) == lit.negated:
            unmet.append(f"(not {fact})" if lit.negated else str(fact))
    return unmet
