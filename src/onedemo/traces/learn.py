"""One action schema per label of symbolic trajectories, learned through the demonstration core.

Each transition ``(state, (name obj…), state')`` is treated as a demonstrated segment whose G_k and G_k+λ are
the two states: Π+, Π− and Π= come from :func:`onedemo.skill.diff.pi_sets`, the nodes of interest and the
grounded conditions from :func:`onedemo.skill.conditions.conditions`, and the lifting over the label from
:func:`onedemo.skill.lift.lift_labelled`. Every transition of one label is then combined by
:func:`onedemo.skill.refine.refine_labelled`. The default method adds, each as a named rule stated in the
learned domain (:data:`RULES`):

- ``labelled-objects``: every object the label names is a parameter (in the label's order) and a node of
  interest, and so are the domain's constants;
- ``repeated-objects``: an object the label repeats gives a triplet several readings; a precondition keeps
  them all (they all held), an effect keeps only what no transition contradicts, and where doubt remains the
  schema holds only where the parameters are equal, ``(= ?a ?b)``, exactly the transitions it saw;
- ``static-facts``: invariants on the nodes of interest, static facts included, are preconditions (only the
  robot cell's ``is_a_*`` facts are types);
- ``specific-types``: each parameter has the type the signature declares for it, else the most specific type
  the problems give to every object it took (the paper types each by its first object's type). Types that
  share no type but ``object`` get a declared supertype (:func:`with_supertypes`): some PDDL readers refuse
  ``object`` as an argument's type, others ``(either …)``;
- ``inequalities``: ``(not (= ?a ?b))`` only for two parameters of one type that were different objects in
  every transition (``inequalities=False`` leaves them out, for scoring);
- ``absent-facts``: the states are closed-world; a fact over distinct parameters that was false before and
  after may be a delete effect this transition could not show, so it is kept as ``(not …)`` until a
  transition shows it true before: without it a schema could miss a delete effect and the planner would
  believe a fact that no longer holds (goldminer's ``fire_laser`` destroys the gold at ``?y``, which no
  trajectory shows; a predicate that never changes in the trajectories may still be deleted);
- ``refinement``: further transitions of one label refine it; a precondition survives only if every
  transition supports it;
- ``unobserved-actions``: an action of the signature that no transition shows is written with every literal
  over its distinct parameters as a precondition and no effect, as SAM writes it: nothing is known of it, and
  so it can never mislead a planner.

``--method paper`` applies the paper's rules as written to the first transition of each label: the nodes of
interest are those of Π+ ∪ Π−, a repeated object is bound to its first position, and inequalities follow
:func:`onedemo.skill.lift.lift`'s rule.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, replace
from itertools import chain, combinations, product
from pathlib import Path

from onedemo.errors import InputError
from onedemo.frozen import FrozenMap
from onedemo.scene.network import Triplet
from onedemo.skill.conditions import PAPER, conditions
from onedemo.skill.diff import pi_sets
from onedemo.skill.lift import Binding, LabelledLift, lift_labelled, variable_names
from onedemo.skill.model import Literal, MethodName
from onedemo.skill.refine import LabelledSchema, refine_labelled
from onedemo.traces.reader import (
    OBJECT,
    Label,
    Problem,
    Signature,
    Trajectory,
    read_problem,
    read_signature,
    read_trajectory,
    type_ancestors,
)

RULES: dict[str, str] = {
    "labelled-objects": "every labelled object is a parameter, in the label's order, and a node of interest",
    "repeated-objects": "an object the label repeats is kept only where its reading is unambiguous",
    "static-facts": "static facts on the nodes of interest are kept as preconditions",
    "specific-types": "each parameter has the signature's type, else the most specific type the problems give",
    "inequalities": "(not (= ?a ?b)) only where two parameters of one type were different objects",
    "absent-facts": "a fact false before and after is kept as (not ...) until a transition shows it true before",
    "refinement": "a precondition survives only if every transition supports it",
    "unobserved-actions": "an action of the signature no transition shows requires every literal and does nothing",
    "paper": "the paper's rules as written, on the first transition of each label",
}
"""The named rules, as the learned domain states them."""

_ALONE = "\x00"
"""Stands for a repeated position under the paper's rules, so that only the first position is bound."""


@dataclass(frozen=True)
class Transition:
    """One step of a trajectory with the types of its problem's objects."""

    before: frozenset[Triplet]
    label: Label
    after: frozenset[Triplet]
    source: str
    index: int
    types: Mapping[str, str]


@dataclass(frozen=True)
class LearnedAction:
    """A learned schema with its typed parameters and the rules that shaped it."""

    name: str
    parameters: tuple[tuple[str, str], ...]
    schema: LabelledSchema
    rules: tuple[str, ...]
    notes: tuple[str, ...]


@dataclass(frozen=True)
class LearnedDomain:
    """What ``learn-traces`` writes: the declarations and one action per label."""

    name: str
    method: str
    types: Mapping[str, str]
    constants: Mapping[str, str]
    predicates: Mapping[str, tuple[str, ...]]
    actions: tuple[LearnedAction, ...]
    unobserved: tuple[str, ...]
    trajectories: int
    transitions: int


def transitions_of(
    trajectories: Sequence[Trajectory], problems: Sequence[Problem], signature: Signature | None = None
) -> list[Transition]:
    """Every transition, with its problem's types; checks the labels against the problem and the signature.

    Args:
        trajectories: The trajectories.
        problems: One problem per trajectory, in the same order, or one problem for all.
        signature: The domain's declarations, when given.

    Raises:
        InputError: The counts differ, a label names an unknown object, action or arity, or a fact an unknown
            predicate.
    """
    if len(problems) not in (1, len(trajectories)):
        raise InputError(
            "--problems", 0, f"expected one problem per trajectory ({len(trajectories)}) or one, found {len(problems)}"
        )
    out: list[Transition] = []
    for i, trajectory in enumerate(trajectories):
        problem = problems[0] if len(problems) == 1 else problems[i]
        types = {**(signature.constants if signature else {}), **problem.objects}
        for k, label in enumerate(trajectory.actions):
            _check_label(label, trajectory.path, problem, types, signature)
            out.append(Transition(trajectory.states[k], label, trajectory.states[k + 1], trajectory.path, k, types))
        if signature is not None:
            for state, line in zip(trajectory.states, trajectory.state_lines, strict=True):
                for fact in sorted(state):
                    if fact.label not in signature.predicates:
                        raise InputError(
                            trajectory.path, line, f"expected a predicate of {signature.path}, found {fact}"
                        )
    return out


def learn_files(
    trajectories: Sequence[Path],
    problems: Sequence[Path],
    signature: Path | None = None,
    method: MethodName = "default",
    inequalities: bool = True,
) -> LearnedDomain:
    """Reads the files and learns one schema per label (:func:`transitions_of`, :func:`learn_domain`).

    Args:
        trajectories: AMLGym trajectory files.
        problems: The problems typing their objects: one per trajectory, in the same order, or one for all.
        signature: A domain whose types, constants, predicates and action signatures the learned domain uses.
        method: ``default`` or ``paper``.
        inequalities: Whether to keep ``(not (= …))`` preconditions.

    Raises:
        InputError: A file does not parse, or the files do not fit together (:func:`transitions_of`).
    """
    declared = read_signature(signature) if signature is not None else None
    read = [read_trajectory(p) for p in trajectories]
    typed = [read_problem(p) for p in problems]
    return learn_domain(transitions_of(read, typed, declared), declared, method, inequalities=inequalities)


def _check_label(
    label: Label, path: str, problem: Problem, types: Mapping[str, str], signature: Signature | None
) -> None:
    for obj in label.args:
        if obj not in types:
            hint = "" if signature else " (a constant of the domain? --signature gives the constants)"
            raise InputError(path, label.line, f"expected objects of {problem.path} in {label}, found {obj!r}{hint}")
    if signature is None:
        return
    if label.name not in signature.actions:
        known = ", ".join(sorted(signature.actions)) or "none"
        raise InputError(path, label.line, f"expected an action of {signature.path} ({known}), found {label}")
    arity = len(signature.actions[label.name])
    if arity != len(label.args):
        raise InputError(path, label.line, f"expected {arity} objects for {label.name}, found {label}")


@dataclass(frozen=True)
class _Context:
    """What learning one label needs besides its transitions: the declarations and the switches."""

    signature: Signature | None
    method: MethodName
    hierarchy: Mapping[str, str]
    predicates: Mapping[str, tuple[str, ...]]
    constants: frozenset[str]
    inequalities: bool
    absent_facts: bool


def learn_domain(
    transitions: Sequence[Transition],
    signature: Signature | None = None,
    method: MethodName = "default",
    inequalities: bool = True,
    absent_facts: bool = True,
) -> LearnedDomain:
    """Learns one schema per label (module docstring).

    Args:
        transitions: The transitions (:func:`transitions_of`).
        signature: Types, constants, predicates and action signatures, when given.
        method: ``default`` (the rules above) or ``paper``.
        inequalities: Whether to keep ``(not (= …))`` preconditions.
        absent_facts: Whether the default method keeps absent facts as negative preconditions.
    """
    declared = list(signature.actions) if signature else []
    groups = _groups(transitions, method, declared)
    slots = _slot_types(transitions) if signature is None else {}
    positions = [p for name, group in groups.items() for p in _position_types(name, group, signature, method)]
    taken = {*slots, *groups, *(o for tr in transitions for o in tr.types)}
    hierarchy = with_supertypes(_hierarchy(transitions, signature), [*positions, *chain(*slots.values())], taken)
    predicates = (
        {name: tuple(t for _, t in args) for name, args in signature.predicates.items()}
        if signature is not None
        else {name: tuple(_common(sorted(s), hierarchy) for s in types) for name, types in sorted(slots.items())}
    )
    constants = frozenset(signature.constants) if signature else frozenset()
    context = _Context(signature, method, hierarchy, predicates, constants, inequalities, absent_facts)
    actions = [_learn_label(name, group, context) for name, group in groups.items()]
    unobserved = tuple(n for n in declared if n not in groups)
    if signature is not None and method == "default":
        actions += [_unobserved(n, signature.actions[n], predicates, hierarchy) for n in unobserved]
    actions.sort(key=lambda a: (declared.index(a.name) if a.name in declared else len(declared), a.name))
    return LearnedDomain(
        name=signature.name if signature else "learned",
        method=method,
        types=FrozenMap(hierarchy),
        constants=FrozenMap(dict(signature.constants) if signature else {}),
        predicates=FrozenMap(predicates),
        actions=tuple(actions),
        unobserved=unobserved,
        trajectories=len({t.source for t in transitions}),
        transitions=len(transitions),
    )


def _groups(transitions: Sequence[Transition], method: MethodName, declared: list[str]) -> dict[str, list[Transition]]:
    """The transitions each label is learned from, by label in the signature's order, else by name.

    The default method learns from every transition of a label, the paper's from its first.

    Raises:
        InputError: A label with another number of objects than its first transition.
    """
    by_label: dict[str, list[Transition]] = {}
    for tr in transitions:
        by_label.setdefault(tr.label.name, []).append(tr)
    out: dict[str, list[Transition]] = {}
    for name in sorted(by_label, key=lambda n: (declared.index(n) if n in declared else len(declared), n)):
        group = by_label[name]
        positions = len(group[0].label.args)
        odd = next((t for t in group if len(t.label.args) != positions), None)
        if odd is not None:
            raise InputError(odd.source, odd.label.line, f"expected {positions} objects for {name}, found {odd.label}")
        out[name] = group if method == "default" else group[:1]
    return out


def _position_types(
    name: str, group: Sequence[Transition], signature: Signature | None, method: MethodName
) -> list[set[str]]:
    """The types of the objects each position of a label took, where the signature does not type it."""
    if signature is not None and name in signature.actions and method == "default":
        return []
    return [{t.types[t.label.args[i]] for t in group} for i in range(len(group[0].label.args))]


def _learn_label(name: str, group: Sequence[Transition], context: _Context) -> LearnedAction:
    """One label's schema from its transitions (the rules of the module)."""
    signature, method, hierarchy = context.signature, context.method, context.hierarchy
    positions = len(group[0].label.args)
    pos_types = [_common(sorted({t.types[t.label.args[i]] for t in group}), hierarchy) for i in range(positions)]
    if signature is not None and name in signature.actions:
        variables = [v for v, _ in signature.actions[name]]
        if method == "default":  # the declared types: a narrower one would only refuse what the domain allows
            pos_types = [t for _, t in signature.actions[name]]
    else:
        variables = variable_names([t if t != OBJECT else "obj" for t in pos_types])  # "object" is a keyword
    variables = [v if v not in context.constants else f"{v}_" for v in variables]
    typed = dict(zip(variables, pos_types, strict=True))
    candidates = (
        _over_distinct(variables, typed, context.predicates, hierarchy, negated=True)
        if method == "default" and context.absent_facts
        else []
    )
    lifts = [_lift(tr, variables, candidates, context) for tr in group]
    schema = refine_labelled(lifts, [t.after for t in group], typed)
    if not context.inequalities:
        schema = replace(schema, inequalities=())
    elif method == "paper":
        schema = replace(schema, inequalities=_paper_inequalities(group[0], variables, typed))
    return _action(name, variables, pos_types, schema, group, method, context.inequalities, context.absent_facts)


def _lift(tr: Transition, variables: list[str], candidates: Sequence[Literal], context: _Context) -> LabelledLift:
    """One transition lifted over the label: the default rules, or the paper's (a repeated object bound once).

    ``candidates`` are the absent facts the transition may keep as negative preconditions (:func:`_absent`).
    """
    constants = context.constants
    if context.method == "default":
        binding = Binding(tuple(variables), tr.label.args, constants)
        cond = conditions(pi_sets(tr.before, tr.after), PAPER, labelled=(*tr.label.args, *constants))
    else:
        seen: set[str] = set()
        objects = []
        for obj in tr.label.args:
            objects.append(obj if obj not in seen else _ALONE)
            seen.add(obj)
        binding = Binding(tuple(variables), tuple(objects), constants)
        cond = conditions(pi_sets(tr.before, tr.after), PAPER)
    lift = lift_labelled(cond, binding)
    if candidates:
        lift = replace(lift, preconditions=lift.preconditions | _absent(binding, tr, candidates))
    return lift


def _action(
    name: str,
    variables: list[str],
    pos_types: list[str],
    schema: LabelledSchema,
    group: Sequence[Transition],
    method: MethodName,
    inequalities: bool,
    absent_facts: bool,
) -> LearnedAction:
    if method == "paper":
        rules: tuple[str, ...] = ("paper",)
    else:
        rules = ("labelled-objects", "static-facts", "specific-types")
        if any(len(set(t.label.args)) < len(t.label.args) for t in group):
            rules += ("repeated-objects",)
        if inequalities:
            rules += ("inequalities",)
        if absent_facts:
            rules += ("absent-facts",)
        rules += ("refinement",)
    notes = []
    for a, b in schema.equalities:
        notes.append(f"?{a} and ?{b} were one object wherever an effect needed them: kept only where equal")
    if schema.dropped:
        notes.append(f"{schema.dropped} precondition(s) of the first transition dropped: not every transition had them")
    for t in schema.unexplained:
        notes.append(f"the change {t} names an object the label does not: not learned")
    return LearnedAction(name, tuple(zip(variables, pos_types, strict=True)), schema, rules, tuple(notes))


def _unobserved(
    name: str,
    parameters: tuple[tuple[str, str], ...],
    predicates: Mapping[str, tuple[str, ...]],
    hierarchy: Mapping[str, str],
) -> LearnedAction:
    """An action of the signature no transition shows: every literal over distinct parameters, no effect."""
    variables = [v for v, _ in parameters]
    pre = _over_distinct(variables, dict(parameters), predicates, hierarchy, negated=False)
    schema = LabelledSchema(tuple(variables), tuple(sorted(pre)), (), (), (), 0, 0, ())
    note = "no transition shows it: every literal over its parameters is a precondition, and it has no effect"
    return LearnedAction(name, parameters, schema, ("unobserved-actions",), (note,))


def _paper_inequalities(tr: Transition, variables: list[str], typed: Mapping[str, str]) -> tuple[tuple[str, str], ...]:
    """The paper's lifting: two parameters of one type that were different objects (first transition)."""
    pairs = list(zip(variables, tr.label.args, strict=True))
    return tuple((a, b) for i, (a, x) in enumerate(pairs) for b, y in pairs[i + 1 :] if typed[a] == typed[b] and x != y)


def _over_distinct(
    variables: Sequence[str],
    typed: Mapping[str, str],
    predicates: Mapping[str, tuple[str, ...]],
    hierarchy: Mapping[str, str],
    negated: bool,
) -> list[Literal]:
    """Every literal over distinct parameters of fitting types (from Π=), by predicate."""
    out = []
    for label, arg_types in sorted(predicates.items()):
        choices = [[v for v in variables if arg in type_ancestors(typed[v], hierarchy)] for arg in arg_types]
        for args in product(*choices):
            if len(set(args)) == len(args):
                out.append(Literal(label, tuple(args), negated, "pi_same"))
    return out


def _absent(binding: Binding, tr: Transition, candidates: Sequence[Literal]) -> frozenset[Literal]:
    """The negated ``candidates`` (:func:`_over_distinct`) whose facts were false before and after the transition."""
    return frozenset(
        lit for lit in candidates if (ground := binding.ground(lit)) not in tr.before and ground not in tr.after
    )


def _hierarchy(transitions: Sequence[Transition], signature: Signature | None) -> dict[str, str]:
    if signature is not None:
        return dict(signature.types)
    return {t: OBJECT for tr in transitions for t in tr.types.values() if t != OBJECT}


def _common(types: Sequence[str], hierarchy: Mapping[str, str]) -> str:
    """The most specific type above every type of ``types``."""
    shared = type_ancestors(types[0], hierarchy)
    for t in types[1:]:
        above = set(type_ancestors(t, hierarchy))
        shared = [a for a in shared if a in above]
    return shared[0] if shared else OBJECT


def _slot_types(transitions: Sequence[Transition]) -> dict[str, list[set[str]]]:
    """For each predicate of the states, the types of the objects each argument took.

    Raises:
        InputError: A predicate with another number of objects than where it was first seen.
    """
    seen: dict[str, list[set[str]]] = {}
    for tr in transitions:
        for fact in (*tr.before, *tr.after):
            slots = seen.setdefault(fact.label, [set() for _ in fact.nodes])
            if len(slots) != len(fact.nodes):
                raise InputError(
                    tr.source, tr.label.line, f"expected {len(slots)} objects in {fact.label}, found {fact}"
                )
            for slot, node in zip(slots, fact.nodes, strict=True):
                slot.add(tr.types.get(node, OBJECT))
    return seen


def with_supertypes(
    hierarchy: Mapping[str, str], type_sets: Sequence[Collection[str]], taken: Collection[str] = ()
) -> dict[str, str]:
    """``hierarchy`` with a declared supertype for every set of types that has no common type but ``object``.

    A parameter or an argument that took objects of several types needs a type above them all: ``object``
    itself is refused as an argument's type by some readers (the ``pddl`` library), and ``(either …)`` by
    others (unified-planning). The types just below ``object`` of each such set are put under a new type
    named after them (``disc_or_peg``; ``taken`` names are avoided). Where two sets overlap without one
    holding the other, they are merged first, so that the types stay a tree: each type gets one parent, the
    smallest new type that holds it. A set with an untyped object (type ``object``) keeps ``object``.

    Args:
        hierarchy: Type → parent type.
        type_sets: The types each parameter and argument took.
        taken: Names a new type must not take (types are added to them).
    """
    tops = []
    for types in type_sets:
        if OBJECT not in types:
            below_object = frozenset(type_ancestors(t, hierarchy)[-2] for t in types)
            if len(below_object) > 1:
                tops.append(below_object)
    family = _laminar(tops)
    out = dict(hierarchy)
    used = {*taken, *hierarchy, *hierarchy.values()}
    names: dict[frozenset[str], str] = {}
    for group in sorted(family, key=lambda g: (len(g), sorted(g))):
        name = "_or_".join(sorted(group))
        while name in used:
            name += "_"
        used.add(name)
        names[group] = name
    for group, name in names.items():
        above = [g for g in family if g > group]
        out[name] = names[min(above, key=len)] if above else OBJECT
        for top in group:
            if not any(top in g for g in family if len(g) < len(group)):
                out[top] = name
    return out


def _laminar(sets: Sequence[frozenset[str]]) -> set[frozenset[str]]:
    """The sets with every two that overlap, neither holding the other, merged: a family that nests."""
    family = set(sets)
    while True:
        crossing = next(
            ((a, b) for a, b in combinations(sorted(family, key=sorted), 2) if a & b and not (a <= b or b <= a)),
            None,
        )
        if crossing is None:
            return family
        family = (family - set(crossing)) | {crossing[0] | crossing[1]}
