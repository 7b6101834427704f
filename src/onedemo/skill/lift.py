"""Lifting a grounded skill to a PDDL action (the paper's section 2.2, last paragraph).

Each node of interest becomes a parameter typed by its class; the static ``is_a_*`` facts are then
expressed by the types and left out of the literals. Parameters are ordered by role — the gripper, then
objects, then spots; within a kind the object the gripper acts on comes first, then by first appearance in
the sorted changed triplets — and named after their class (``?cube``, or ``?cube1``, ``?cube2`` when a class
has several). Two parameters of one type that were different objects get ``(not (= ?a ?b))``.

An action label of a symbolic trajectory fixes the parameters instead (:func:`lift_labelled`): one per
position of the label, in the label's order, each bound to the object at that position (:class:`Binding`).
A node a label repeats (``load … level0 level1 level0 level1``) is bound to several parameters, so a triplet
over it has several *readings*, one per choice of parameter; :func:`lift_labelled` keeps them all, and the
refinement (:func:`onedemo.skill.refine.refine_labelled`) keeps a reading only where the transitions leave no
doubt. Static facts are no type facts there: every invariant on the nodes of interest stays a precondition.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from itertools import combinations, product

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


@dataclass(frozen=True)
class Binding:
    """An action label's objects by position: ``variables[i]`` is bound to ``objects[i]``.

    Attributes:
        variables: The parameter of each position, in the label's order.
        objects: The object at each position (one object may fill several).
        constants: The domain's constants: a node that no position names but that is a constant stays itself.
    """

    variables: tuple[str, ...]
    objects: tuple[str, ...]
    constants: frozenset[str] = frozenset()

    def readings(self, triplet: Triplet, negated: bool = False, origin: Origin = "pi_same") -> frozenset[Literal]:
        """Every lifting of ``triplet``: each node by any parameter bound to it, or kept when it is a constant.

        Returns:
            The readings; empty when a node is neither labelled nor a constant.
        """
        choices = []
        for node in triplet.nodes:
            options = [v for v, o in zip(self.variables, self.objects, strict=True) if o == node]
            if not options and node in self.constants:
                options = [node]
            if not options:
                return frozenset()
            choices.append(options)
        return frozenset(Literal(triplet.label, args, negated, origin) for args in product(*choices))

    @cached_property
    def _object_of(self) -> Mapping[str, str]:
        """Variable → the object bound to it, built once (:meth:`ground` runs per literal and transition)."""
        return dict(zip(self.variables, self.objects, strict=True))

    def ground(self, lit: Literal) -> Triplet:
        """The triplet a lifted literal stands for under this binding (constants stay themselves)."""
        of = self._object_of
        return Triplet(lit.label, tuple(of.get(a, a) for a in lit.args))


@dataclass(frozen=True)
class LabelledLift:
    """One transition lifted over its label: every reading of each grounded literal.

    Attributes:
        binding: The label's binding.
        preconditions: Every reading of every precondition (Π− and ε_NoI(Π=)), all kept: a conjunction of readings
            that all held is as safe as the one intended.
        add: Each triplet of Π+ with its readings.
        delete: Each triplet of Π− with its readings.
        unequal: Pairs of parameters that were different objects.
        unliftable: Triplets of Π± over a node the label does not name (no parameter can stand for it).
    """

    binding: Binding
    preconditions: frozenset[Literal]
    add: tuple[tuple[Triplet, frozenset[Literal]], ...]
    delete: tuple[tuple[Triplet, frozenset[Literal]], ...]
    unequal: frozenset[tuple[str, str]]
    unliftable: tuple[Triplet, ...]


def lift_labelled(cond: Conditions, binding: Binding) -> LabelledLift:
    """Lifts grounded conditions over an action label's parameters (every reading of each literal)."""
    pre = frozenset(lit for t in cond.pre_from_minus for lit in binding.readings(t, False, "pi_minus"))
    pre |= frozenset(lit for t in cond.pre_from_same for lit in binding.readings(t, False, "pi_same"))
    add = tuple((t, binding.readings(t, False, "pi_plus")) for t in sorted(cond.add))
    delete = tuple((t, binding.readings(t, True, "pi_minus")) for t in sorted(cond.delete))
    unliftable = tuple(t for t, readings in (*add, *delete) if not readings)
    pairs = zip(binding.variables, binding.objects, strict=True)
    unequal = frozenset((a, b) for (a, x), (b, y) in combinations(pairs, 2) if x != y)
    return LabelledLift(
        binding,
        pre,
        tuple(r for r in add if r[1]),
        tuple(r for r in delete if r[1]),
        unequal,
        unliftable,
    )


def variable_names(classes: list[str]) -> list[str]:
    """Variables named after classes (``?floor1``, ``?floor2``, ``?passenger``), one per entry, in order."""
    keys = [str(i) for i in range(len(classes))]
    out = _variables(keys, {k: Node(k, c) for k, c in zip(keys, classes, strict=True)})
    return [out[k] for k in keys]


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
