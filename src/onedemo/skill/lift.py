"""Lifting a grounded skill to a PDDL action (the paper's section 2.2, last paragraph).

Each node of interest becomes a parameter typed by its class; the static ``is_a_*`` facts are then
expressed by the types and left out of the literals. Parameters are ordered by role — the gripper, then
objects, then spots; within a kind the object the gripper acts on comes first, then by first appearance in
the sorted changed triplets — and named after their class (``?cube``, or ``?cube1``, ``?cube2`` when a class
has several). Two parameters of one type that were different objects get ``(not (= ?a ?b))``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from itertools import combinations

from onedemo.names import code_identifier
from onedemo.scene.model import GRIPPER, OBJECT, Node
from onedemo.scene.network import Triplet
from onedemo.scene.predicates import is_static
from onedemo.skill.conditions import Conditions
from onedemo.skill.model import Literal, Origin, Parameter

_KIND_RANK = {GRIPPER: 0, OBJECT: 1}


@dataclass(frozen=True)
class Lifted:
    """Parameters, literals and inequalities of a lifted skill, and the node → variable map."""

    parameters: tuple[Parameter, ...]
    preconditions: tuple[Literal, ...]
    effects: tuple[Literal, ...]
    inequalities: tuple[tuple[str, str], ...]
    var_of: Mapping[str, str]


def lift(cond: Conditions, nodes: Mapping[str, Node], focus: str | None) -> Lifted:
    """Lifts grounded conditions over the nodes of interest.

    Args:
        cond: The grounded conditions.
        nodes: Every node of the demonstration, by name.
        focus: The object the gripper acts on, listed first among objects (or ``None``).

    Returns:
        The lifted skill body.
    """
    changed = sorted(cond.add | cond.delete)
    first_seen: dict[str, int] = {}
    for i, triplet in enumerate(changed):
        for node in triplet.nodes:
            first_seen.setdefault(node, i)

    def rank(name: str) -> tuple[int, int, str, int, str]:
        node = nodes[name]
        return (
            _KIND_RANK.get(node.kind, 2),
            0 if name == focus else 1,
            node.cls,
            first_seen.get(name, 0),
            name,
        )

    ordered = sorted(cond.noi, key=rank)
    var_of = _variables(ordered, nodes)
    params = tuple(Parameter(var_of[name], nodes[name].cls, name) for name in ordered)
    pre = [_literal(t, var_of, False, "pi_minus") for t in cond.pre_from_minus]
    pre += [_literal(t, var_of, False, "pi_same") for t in cond.pre_from_same if not is_static(t.label)]
    eff = [_literal(t, var_of, False, "pi_plus") for t in cond.add]
    eff += [_literal(t, var_of, True, "pi_minus") for t in cond.delete]
    unequal = tuple((a.var, b.var) for a, b in combinations(params, 2) if a.cls == b.cls and a.node != b.node)
    return Lifted(params, tuple(sorted(pre)), tuple(sorted(eff, key=_effect_order)), unequal, var_of)


def _effect_order(lit: Literal) -> tuple[bool, str, tuple[str, ...]]:
    return (lit.negated, lit.label, lit.args)


def _variables(ordered: list[str], nodes: Mapping[str, Node]) -> dict[str, str]:
    by_class: dict[str, list[str]] = {}
    for name in ordered:
        by_class.setdefault(code_identifier(nodes[name].cls), []).append(name)
    out: dict[str, str] = {}
    used: set[str] = set()
    for base, names in by_class.items():
        for i, name in enumerate(names, start=1):
            var = base if len(names) == 1 else f"{base}{i}"
            while var in used:
                var += "_"
            used.add(var)
            out[name] = var
    return out


def _literal(triplet: Triplet, var_of: Mapping[str, str], negated: bool, origin: Origin) -> Literal:
    return Literal(triplet.label, tuple(var_of[n] for n in triplet.nodes), negated, origin)
