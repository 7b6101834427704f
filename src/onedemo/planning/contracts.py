"""A step's contract in ``plan.json``: the action schema the executor checks, written and read back.

Each step of ``plan.json`` carries the whole contract of its skill, so that a plan folder is checked by
exactly what was planned with, without the library at hand::

    "contract": {"parameters": [["gripper", "gripper"], ["cube1", "cube"]],
                 "preconditions": ["(is_gripper_empty ?gripper)", "(not (is_holding ?gripper ?cube1))"],
                 "effects": ["(is_holding ?gripper ?cube1)", "(not (is_gripper_empty ?gripper))"],
                 "inequalities": [["cube1", "cube2"]]}

:func:`contract_json` writes an :class:`~onedemo.planning.pddl.Action` in that form; :func:`contract_from_json`
validates one read from disk before anything runs on it: parameter variables and types are PDDL names, every
literal is ``(label ?var…)`` or ``(not (label ?var…))`` over the parameters, every inequality names two of them.
A bad field raises an :class:`~onedemo.errors.InputError` of the caller's class naming it.
"""

from __future__ import annotations

import re

from onedemo.errors import InputError
from onedemo.jsonfile import JsonObject
from onedemo.planning.pddl import Action
from onedemo.skill.model import Literal

_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")
_ATOM = re.compile(r"^\(([A-Za-z][A-Za-z0-9_-]*)((?:\s+\?[A-Za-z][A-Za-z0-9_-]*)*)\)$")


def contract_json(action: Action) -> JsonObject:
    """The contract of an action schema as JSON."""
    return {
        "parameters": [[var, pddl_type] for var, pddl_type in action.parameters],
        "preconditions": [lit.pddl() for lit in action.preconditions],
        "effects": [lit.pddl() for lit in action.effects],
        "inequalities": [[a, b] for a, b in action.inequalities],
    }


def contract_from_json(
    name: str, value: object, source: str, field: str, error: type[InputError] = InputError
) -> Action:
    """Validates a contract read from disk.

    Args:
        name: The skill's name.
        value: The JSON value of the contract.
        source: The file, for errors.
        field: The contract's field path, for errors (e.g. ``steps[2].contract``).
        error: The error class to raise.

    Raises:
        InputError: A field is missing or malformed.
    """
    if not _NAME.match(name):
        raise error(source, 0, f"field '{field}': expected a skill named by a PDDL name, found {name!r}")
    if not isinstance(value, dict):
        raise error(source, 0, f"field '{field}': expected an object, found {type(value).__name__}")
    params = value.get("parameters")
    if not isinstance(params, list) or not all(_is_pair(p) for p in params):
        raise error(source, 0, f"field '{field}.parameters': expected a list of [variable, type] names")
    parameters = tuple((str(p[0]), str(p[1])) for p in params)
    variables = [var for var, _ in parameters]
    if len(set(variables)) != len(variables):
        raise error(source, 0, f"field '{field}.parameters': expected distinct variables, found {variables}")
    literals = {}
    for key in ("preconditions", "effects"):
        items = value.get(key)
        if not isinstance(items, list):
            raise error(source, 0, f"field '{field}.{key}': expected a list of PDDL literals")
        literals[key] = tuple(
            _literal(item, variables, source, f"{field}.{key}[{i}]", error) for i, item in enumerate(items)
        )
    pairs = value.get("inequalities", [])
    if not isinstance(pairs, list) or not all(_is_pair(p) and p[0] in variables and p[1] in variables for p in pairs):
        raise error(source, 0, f"field '{field}.inequalities': expected a list of [variable, variable] parameters")
    inequalities = tuple((str(p[0]), str(p[1])) for p in pairs)
    return Action(name, parameters, literals["preconditions"], inequalities, literals["effects"])


def _is_pair(item: object) -> bool:
    return isinstance(item, list) and len(item) == 2 and all(isinstance(x, str) and _NAME.match(x) for x in item)


def _literal(item: object, variables: list[str], source: str, field: str, error: type[InputError]) -> Literal:
    text = item.strip() if isinstance(item, str) else ""
    negated = text.startswith("(not ") and text.endswith(")")
    match = _ATOM.match(text[5:-1].strip() if negated else text)
    if match is None:
        raise error(source, 0, f"field '{field}': expected a literal such as (label ?a ?b), found {item!r}")
    args = tuple(a.removeprefix("?") for a in match.group(2).split())
    unknown = [a for a in args if a not in variables]
    if unknown:
        raise error(source, 0, f"field '{field}': expected parameters of the skill, found ?{unknown[0]} in {item!r}")
    return Literal(match.group(1), args, negated)
