"""Reading AMLGym trajectories, PDDL problems (objects and their types) and PDDL domains (the signature).

A trajectory is ``(:trajectory (:state fact…) (:action (name obj…)) (:state fact…) …)``: states and actions
alternate, starting and ending with a state. States are closed-world (a fact not listed is false) and list the
static facts too. Each fact and each action label is a name followed by object names. A problem gives the
objects with their types (``(:objects a b - t c - u)``, untyped objects are ``object``) and, when it has one,
its initial state. A domain, read as a *signature*, gives the type hierarchy, the constants, the predicates
with their argument types and each action's typed parameters; its preconditions and effects are not read.

Only this subset of PDDL is read; anything else in those sections (``either`` types, a parameter list that
does not parse) is refused with the file and the line, as is a trajectory whose actions and states do not
alternate or whose facts are not flat.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from itertools import pairwise
from pathlib import Path

from onedemo.errors import InputError
from onedemo.frozen import FrozenMap
from onedemo.scene.network import Triplet
from onedemo.traces.sexpr import Atom, Expr, SList, describe, read_expression

OBJECT = "object"
"""The root type of PDDL."""


@dataclass(frozen=True)
class Label:
    """An action label of a trajectory: ``(name obj…)`` and the line it is on."""

    name: str
    args: tuple[str, ...]
    line: int

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"


@dataclass(frozen=True)
class Trajectory:
    """States and the actions between them: ``actions[i]`` leads from ``states[i]`` to ``states[i + 1]``.

    ``state_lines[i]`` is the line ``states[i]`` starts on.
    """

    path: str
    states: tuple[frozenset[Triplet], ...]
    actions: tuple[Label, ...]
    state_lines: tuple[int, ...]


@dataclass(frozen=True)
class Problem:
    """A PDDL problem's objects with their types."""

    path: str
    name: str
    objects: Mapping[str, str]


@dataclass(frozen=True)
class Signature:
    """What a PDDL domain declares, without its action bodies.

    Attributes:
        path: The file.
        name: The domain name.
        types: Each declared type with its parent (``object`` at the root).
        constants: Each constant with its type.
        predicates: Each predicate with its argument names and types.
        actions: Each action with its parameters as ``(name, type)``, names without ``?``.
    """

    path: str
    name: str
    types: Mapping[str, str]
    constants: Mapping[str, str]
    predicates: Mapping[str, tuple[tuple[str, str], ...]]
    actions: Mapping[str, tuple[tuple[str, str], ...]]


def read_trajectory(path: Path) -> Trajectory:
    """Reads an AMLGym trajectory file.

    Raises:
        InputError: The file is not a trajectory (with the line of the first thing wrong).
    """
    file = str(path)
    top = read_expression(path)
    if top.head() != ":trajectory":
        raise InputError(file, top.line, f"expected '(:trajectory (:state …) (:action …) …)', found {describe(top)}")
    states: list[frozenset[Triplet]] = []
    actions: list[Label] = []
    lines: list[int] = []
    for item in top.items[1:]:
        kind = item.head() if isinstance(item, SList) else None
        want = ":state" if len(states) == len(actions) else ":action"
        if kind not in (":state", ":action", ":init"):
            raise InputError(file, item.line, f"expected '({want} …)', found {describe(item)}")
        assert isinstance(item, SList)
        if (kind == ":action") != (want == ":action"):
            raise InputError(
                file, item.line, f"expected '({want} …)' (states and actions alternate), found '({kind} …)'"
            )
        if kind == ":action":
            if len(item.items) != 2 or not isinstance(item.items[1], SList):
                raise InputError(
                    file, item.line, "expected one action label '(:action (name obj…))', found another form"
                )
            name, args = _flat(item.items[1], file, "an action label (name obj…)")
            actions.append(Label(name, args, item.items[1].line))
        else:
            states.append(frozenset(_facts(item.items[1:], file)))
            lines.append(item.line)
    if not states:
        raise InputError(file, top.line, "expected at least one '(:state …)', found none")
    if len(states) == len(actions):
        raise InputError(
            file, top.line, "expected a '(:state …)' after the last action, found the end of the trajectory"
        )
    return Trajectory(file, tuple(states), tuple(actions), tuple(lines))


def read_problem(path: Path) -> Problem:
    """Reads a PDDL problem's name and typed objects.

    Raises:
        InputError: The file is not a PDDL problem, or its objects do not parse.
    """
    file = str(path)
    top = read_expression(path)
    sections = _define(top, "problem", file)
    name = _define_name(top, "problem", file)
    objects: dict[str, str] = {}
    for section in sections:
        if section.head() == ":objects":
            for obj, pddl_type, line in _typed_list(section.items[1:], file, variables=False):
                if obj in objects:
                    raise InputError(file, line, f"expected each object once, found {obj!r} again")
                objects[obj] = pddl_type
    return Problem(file, name, FrozenMap(objects))


def read_signature(path: Path) -> Signature:
    """Reads a PDDL domain's types, constants, predicates and action parameters.

    Raises:
        InputError: The file is not a PDDL domain, or one of those sections does not parse.
    """
    file = str(path)
    top = read_expression(path)
    sections = _define(top, "domain", file)
    name = _define_name(top, "domain", file)
    types: dict[str, str] = {}
    constants: dict[str, str] = {}
    predicates: dict[str, tuple[tuple[str, str], ...]] = {}
    actions: dict[str, tuple[tuple[str, str], ...]] = {}
    for section in sections:
        head = section.head()
        if head == ":types":
            for child, parent, _line in _typed_list(section.items[1:], file, variables=False):
                if child != OBJECT:
                    types[child] = parent
        elif head == ":constants":
            constants.update((c, t) for c, t, _ in _typed_list(section.items[1:], file, variables=False))
        elif head == ":predicates":
            for item in section.items[1:]:
                if not isinstance(item, SList) or item.head() is None:
                    raise InputError(
                        file, item.line, f"expected a predicate '(name ?arg - type …)', found {describe(item)}"
                    )
                args = tuple((v, t) for v, t, _ in _typed_list(item.items[1:], file, variables=True))
                predicates[item.head() or ""] = args
        elif head == ":action":
            actions.update([_action_signature(section, file)])
    for parent in sorted(set(types.values()) | set(constants.values())):
        if parent != OBJECT:
            types.setdefault(parent, OBJECT)  # a type used as a parent without a line of its own
    return Signature(file, name, FrozenMap(types), FrozenMap(constants), FrozenMap(predicates), FrozenMap(actions))


def _action_signature(section: SList, file: str) -> tuple[str, tuple[tuple[str, str], ...]]:
    if len(section.items) < 2 or not isinstance(section.items[1], Atom):
        raise InputError(file, section.line, "expected '(:action name :parameters (…) …)', found no name")
    name = section.items[1].text
    params: tuple[tuple[str, str], ...] = ()
    items = section.items[2:]
    for key, value in pairwise(items):
        if isinstance(key, Atom) and key.text == ":parameters":
            if not isinstance(value, SList):
                raise InputError(
                    file, value.line, f"expected a parameter list after :parameters, found {describe(value)}"
                )
            params = tuple((v, t) for v, t, _ in _typed_list(value.items, file, variables=True))
    return name, params


def _define(top: SList, kind: str, file: str) -> list[SList]:
    if top.head() != "define":
        raise InputError(file, top.line, f"expected '(define ({kind} name) …)', found {describe(top)}")
    sections = []
    for item in top.items[2:]:
        if not isinstance(item, SList) or item.head() is None:
            raise InputError(file, item.line, f"expected a section such as '(:objects …)', found {describe(item)}")
        sections.append(item)
    return sections


def _define_name(top: SList, kind: str, file: str) -> str:
    first = top.items[1] if len(top.items) > 1 else None
    if not isinstance(first, SList) or first.head() != kind or len(first.items) != 2:
        line = first.line if first is not None else top.line
        raise InputError(file, line, f"expected '({kind} name)' after define, found another form")
    name = first.items[1]
    if not isinstance(name, Atom):
        raise InputError(file, first.line, f"expected a {kind} name, found a list")
    return name.text


def _typed_list(items: Sequence[Expr], file: str, variables: bool) -> Iterator[tuple[str, str, int]]:
    """``a b - t c`` as ``(a, t) (b, t) (c, object)``; variables lose their ``?``."""
    pending: list[Atom] = []
    i = 0
    while i < len(items):
        item = items[i]
        if not isinstance(item, Atom):
            raise InputError(file, item.line, f"expected a name or '- type', found {describe(item)}")
        if item.text == "-":
            if not pending or i + 1 >= len(items):
                raise InputError(file, item.line, "expected 'name … - type', found a '-' without names or a type")
            pddl_type = items[i + 1]
            if not isinstance(pddl_type, Atom):
                raise InputError(file, pddl_type.line, f"expected a type name after '-', found {describe(pddl_type)}")
            for atom in pending:
                yield _name(atom, file, variables), pddl_type.text, atom.line
            pending = []
            i += 2
            continue
        pending.append(item)
        i += 1
    for atom in pending:
        yield _name(atom, file, variables), OBJECT, atom.line


def _name(atom: Atom, file: str, variable: bool) -> str:
    if variable != atom.text.startswith("?") or atom.text == "?":
        want = "a variable '?name'" if variable else "a name"
        raise InputError(file, atom.line, f"expected {want}, found {atom.text!r}")
    return atom.text.removeprefix("?")


def _facts(items: Sequence[Expr], file: str) -> Iterator[Triplet]:
    for item in items:
        if not isinstance(item, SList):
            raise InputError(file, item.line, f"expected a fact '(predicate obj…)', found {describe(item)}")
        name, args = _flat(item, file, "a fact (predicate obj…)")
        yield Triplet(name, args)


def _flat(item: SList, file: str, what: str) -> tuple[str, tuple[str, ...]]:
    if not item.items or not all(isinstance(x, Atom) for x in item.items):
        raise InputError(file, item.line, f"expected {what} of names only, found {describe(item)}")
    texts = [x.text for x in item.items if isinstance(x, Atom)]
    if texts[0] == "not" or any(t.startswith("?") or t == "-" for t in texts):
        raise InputError(file, item.line, f"expected {what} over objects, found ({' '.join(texts)})")
    return texts[0], tuple(texts[1:])


def type_ancestors(pddl_type: str, hierarchy: Mapping[str, str]) -> list[str]:
    """``pddl_type`` and every type above it in ``hierarchy`` (type → parent), up to ``object``; a cycle ends it."""
    out = [pddl_type]
    while out[-1] != OBJECT and out[-1] in hierarchy and hierarchy[out[-1]] not in out:
        out.append(hierarchy[out[-1]])
    if out[-1] != OBJECT:
        out.append(OBJECT)
    return out
