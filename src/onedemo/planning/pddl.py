"""Deterministic PDDL text for a library of skills.

The domain declares the types (every object class under ``item``; ``gripper`` and ``spot`` apart), every
predicate of the predicate set and every label the skills use, with argument types, and one action per
skill. The requirements are computed from the content: ``:typing`` always, ``:negative-preconditions``
when a precondition is negated, ``:equality`` when parameters must differ. Every user-given name goes
through :mod:`onedemo.names`; variables are our own identifiers. Output is sorted and byte-stable.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from onedemo.names import type_name
from onedemo.scene.model import GRIPPER, OBJECT, SPOT
from onedemo.scene.predicates import PredicateSet
from onedemo.skill.model import Skill

ITEM = "item"
"""The supertype of every object class (the paper's ``is_an_object``)."""


def domain_types(classes: Iterable[str]) -> dict[str, str]:
    """PDDL type → parent type for the given node classes."""
    out = {ITEM: "object", GRIPPER: "object", SPOT: "object"}
    for cls in classes:
        if cls not in (GRIPPER, SPOT):
            out[type_name(cls)] = ITEM
    return out


def kind_type(kind: str) -> str:
    """The PDDL type of a relation argument given as a node kind or a class."""
    if kind == OBJECT:
        return ITEM
    if kind == "any":
        return "object"
    return type_name(kind)


def predicate_signatures(skills: Sequence[Skill], predicates: PredicateSet) -> dict[str, tuple[str, ...]]:
    """Every predicate name with the PDDL types of its arguments."""
    out: dict[str, tuple[str, ...]] = {}
    for relation in predicates.relations:
        out[relation.name] = tuple(kind_type(k) for k in relation.kinds)
    for derived in predicates.derived:
        out[derived.name] = (kind_type(derived.kind),)
    for skill in skills:
        for lit in (*skill.preconditions, *skill.effects):
            if lit.label not in out:
                out[lit.label] = tuple(type_name(skill.parameter(a).cls) for a in lit.args)
    return out


def format_domain(skills: Sequence[Skill], predicates: PredicateSet, name: str = "onedemo") -> str:
    """The PDDL domain of the given skills."""
    classes = sorted({c for s in skills for c in s.classes} | {p.cls for s in skills for p in s.parameters})
    types = domain_types(classes)
    requirements = [":strips", ":typing"]
    if any(lit.negated for s in skills for lit in s.preconditions):
        requirements.append(":negative-preconditions")
    if any(s.inequalities for s in skills):
        requirements.append(":equality")
    lines = [f"(define (domain {name})", f"  (:requirements {' '.join(requirements)})", "  (:types"]
    by_parent: dict[str, list[str]] = {}
    for child, parent in types.items():
        by_parent.setdefault(parent, []).append(child)
    for parent in sorted(by_parent):
        lines.append(f"    {' '.join(sorted(by_parent[parent]))} - {parent}")
    lines.append("  )")
    lines.append("  (:predicates")
    for label, arg_types in sorted(predicate_signatures(skills, predicates).items()):
        args = " ".join(f"?{chr(ord('a') + i)} - {t}" for i, t in enumerate(arg_types))
        lines.append(f"    ({label} {args})")
    lines.append("  )")
    for skill in sorted(skills, key=lambda s: s.name):
        lines.extend(format_action(skill))
    lines.append(")")
    return "\n".join(lines) + "\n"


def format_action(skill: Skill) -> list[str]:
    """The lines of one ``:action`` block."""
    params = " ".join(f"?{p.var} - {type_name(p.cls)}" for p in skill.parameters)
    pre = [lit.pddl() for lit in skill.preconditions]
    pre += [f"(not (= ?{a} ?{b}))" for a, b in skill.inequalities]
    effects = [lit.pddl() for lit in skill.effects]
    return [
        f"  (:action {skill.name}",
        f"    :parameters ({params})",
        f"    :precondition {_conjunction(pre)}",
        f"    :effect {_conjunction(effects)}",
        "  )",
    ]


def _conjunction(literals: list[str]) -> str:
    if not literals:
        return "(and)"
    return "(and " + " ".join(literals) + ")"
