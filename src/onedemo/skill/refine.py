"""Refining a skill with a further demonstration: keep only the preconditions every demonstration supports.

One demonstration cannot tell which of the relations that held around the skill were needed: ε_NoI(Π=) keeps
every invariant among the nodes of interest, some of them incidental (a cube that happened to stand near
another). A second demonstration of the same skill settles it. Two demonstrations show the same skill when a
renaming of parameters that keeps each parameter's type maps the new skill's effects onto the known one's
(:func:`effect_renaming`). :func:`refine` then keeps the known skill's name, parameters, frame and motion, and
its preconditions and inequalities that the new demonstration supports too (under the renaming); the others
are dropped and reported. The refined skill carries the provenance of both demonstrations, so a skill taught
N times says so. A demonstration whose effects differ is not this skill: :func:`effect_difference` says how.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from dataclasses import dataclass, replace

from onedemo.skill.model import Literal, Skill


@dataclass(frozen=True)
class Refinement:
    """The outcome of :func:`refine`.

    Attributes:
        skill: The refined skill (the known skill's name, motion and frame).
        dropped: The known skill's preconditions the new demonstration does not support.
        dropped_inequalities: Its inequalities the new demonstration does not support.
    """

    skill: Skill
    dropped: tuple[Literal, ...]
    dropped_inequalities: tuple[tuple[str, str], ...]


def effect_renaming(known: Skill, new: Skill) -> dict[str, str] | None:
    """A type-preserving map of ``new``'s parameters onto ``known``'s under which their effects are equal.

    Returns:
        New variable → known variable, or ``None`` when no renaming makes the effects equal.
    """
    if sorted(p.cls for p in known.parameters) != sorted(p.cls for p in new.parameters):
        return None
    target = _literals(known.effects, {p.var: p.var for p in known.parameters})
    for mapping in _bijections(new, known):
        if _literals(new.effects, mapping) == target:
            return mapping
    return None


def refine(known: Skill, new: Skill, mapping: dict[str, str]) -> Refinement:
    """Refines ``known`` with the demonstration ``new``, whose variables ``mapping`` maps onto ``known``'s."""
    supported = _literals(new.preconditions, mapping)
    kept = tuple(lit for lit in known.preconditions if (lit.label, lit.args, lit.negated) in supported)
    dropped = tuple(lit for lit in known.preconditions if lit not in kept)
    pairs = {frozenset((mapping[a], mapping[b])) for a, b in new.inequalities}
    unequal = tuple(pair for pair in known.inequalities if frozenset(pair) in pairs)
    skill = replace(
        known,
        preconditions=kept,
        inequalities=unequal,
        provenance=(*known.provenance, *new.provenance),
    )
    return Refinement(skill, dropped, tuple(pair for pair in known.inequalities if pair not in unequal))


def effect_difference(known: Skill, new: Skill) -> str:
    """How ``new``'s effects differ from ``known``'s, in PDDL over each skill's own variables."""
    if sorted(p.cls for p in known.parameters) != sorted(p.cls for p in new.parameters):
        kinds = ", ".join(sorted(p.cls for p in known.parameters))
        return f"it acts on other kinds of objects than {known.name} ({kinds})"
    mine = " ".join(lit.pddl() for lit in new.effects)
    theirs = " ".join(lit.pddl() for lit in known.effects)
    return f"its effects {mine} are not {known.name}'s {theirs} under any renaming of the objects"


def _literals(literals: tuple[Literal, ...], mapping: dict[str, str]) -> set[tuple[str, tuple[str, ...], bool]]:
    return {(lit.label, tuple(mapping[a] for a in lit.args), lit.negated) for lit in literals}


def _bijections(new: Skill, known: Skill) -> Iterator[dict[str, str]]:
    """Every type-preserving bijection of ``new``'s variables onto ``known``'s."""
    by_type: dict[str, tuple[list[str], list[str]]] = {}
    for p in new.parameters:
        by_type.setdefault(p.cls, ([], []))[0].append(p.var)
    for p in known.parameters:
        by_type.setdefault(p.cls, ([], []))[1].append(p.var)
    types = sorted(by_type)
    choices = [itertools.permutations(by_type[t][1]) for t in types]
    for orders in itertools.product(*choices):
        mapping: dict[str, str] = {}
        for t, order in zip(types, orders, strict=True):
            mapping.update(zip(by_type[t][0], order, strict=True))
        yield mapping
