"""What each step of a program must find and leave: skill contracts bound to a plan's objects, and the goal.

A :class:`Contract` is the checkable part of a skill — its parameter variables, preconditions, effects and
inequalities. It comes from the skill record (:func:`contract_of`) or, when only a plan folder is at hand, from
the ``# pre:`` and ``# effect:`` comments that :func:`onedemo.codegen.drl.drl_function` writes at the top of every
skill function (:func:`contracts_from_drl`; the parameter order is the ``def``'s). A :class:`StepBinding` binds
a contract to one plan step's objects (original names, parameter *i* ↦ argument *i*); :func:`bindings_from_plan`
reads them from ``plan.json`` (``{"steps": [{"skill": …, "args": […]}]}``, DESIGN.md §7), and
:func:`goal_from_plan` the goal literals it records (PDDL names, decoded with :func:`onedemo.names.original_name`).

The convention between ``onedemo plan`` and the executor: the *i*-th call of a function named like a step's
skill, in execution order, is step *i* of ``plan.json``.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from onedemo.errors import ProgramError
from onedemo.jsonfile import read_text
from onedemo.names import original_name
from onedemo.scene.network import Triplet
from onedemo.skill.model import Literal, Skill

_DEF = re.compile(r"^def\s+([A-Za-z_]\w*)\s*\(([^)]*)\)\s*:")
_CONDITION = re.compile(r"^\s+#\s*(pre|effect):\s*(.+?)\s*$")
_ATOM = re.compile(r"^\(([^()\s]+)((?:\s+[^()\s]+)*)\)$")


@dataclass(frozen=True)
class Contract:
    """The checkable part of a skill: parameter variables, preconditions, effects, inequalities."""

    name: str
    parameters: tuple[str, ...]
    preconditions: tuple[Literal, ...]
    effects: tuple[Literal, ...]
    inequalities: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class StepBinding:
    """A plan step: a contract and the objects bound to its parameters, in parameter order (original names)."""

    contract: Contract
    objects: tuple[str, ...]

    @classmethod
    def of(cls, skill: Skill, objects: Sequence[str]) -> StepBinding:
        """The binding of a skill record to objects."""
        return cls(contract_of(skill), tuple(objects))

    @property
    def name(self) -> str:
        """The skill name."""
        return self.contract.name

    def fact(self, literal: Literal) -> Triplet:
        """The literal's atom grounded with this step's objects."""
        index = {var: i for i, var in enumerate(self.contract.parameters)}
        return Triplet(literal.label, tuple(self.objects[index[a]] for a in literal.args))

    def same_objects(self) -> list[tuple[str, str]]:
        """Inequalities this binding violates, as object pairs."""
        index = {var: i for i, var in enumerate(self.contract.parameters)}
        pairs = [(self.objects[index[a]], self.objects[index[b]]) for a, b in self.contract.inequalities]
        return [(a, b) for a, b in pairs if a == b]

    def pddl(self) -> str:
        """The step as ``(skill obj…)`` with the original names."""
        return "(" + " ".join((self.name, *self.objects)) + ")"


def contract_of(skill: Skill) -> Contract:
    """The contract of a skill record."""
    return Contract(
        skill.name,
        tuple(p.var for p in skill.parameters),
        skill.preconditions,
        skill.effects,
        skill.inequalities,
    )


def contracts_from_drl(text: str, source: str = "<program>") -> dict[str, Contract]:
    """The contracts written as ``# pre:`` / ``# effect:`` comments in the skill functions of a DRL file.

    Raises:
        ProgramError: A condition comment is not a PDDL literal over the function's parameters.
    """
    found: dict[str, tuple[tuple[str, ...], list[Literal], list[Literal]]] = {}
    current: str | None = None
    for number, line in enumerate(text.splitlines(), start=1):
        head = _DEF.match(line)
        if head:
            current = head.group(1)
            params = tuple(p.strip() for p in head.group(2).split(",") if p.strip())
            found[current] = (params, [], [])
            continue
        if line and not line[0].isspace():
            current = None
        condition = _CONDITION.match(line)
        if condition and current is not None:
            params, pre, eff = found[current]
            literal = _literal(condition.group(2), params, source, number)
            (pre if condition.group(1) == "pre" else eff).append(literal)
    return {
        name: Contract(name, params, tuple(pre), tuple(eff)) for name, (params, pre, eff) in found.items() if pre or eff
    }


def _literal(text: str, params: Sequence[str], source: str, line: int) -> Literal:
    negated = text.startswith("(not ") and text.endswith(")")
    atom = text[5:-1].strip() if negated else text
    match = _ATOM.match(atom)
    if match is None:
        raise ProgramError(source, line, f"expected a PDDL literal such as (label ?a ?b), found {text!r}")
    args = tuple(a.removeprefix("?") for a in match.group(2).split())
    unknown = [a for a in args if a not in params]
    if unknown:
        raise ProgramError(source, line, f"expected parameters of the function, found {unknown[0]!r} in {text!r}")
    return Literal(match.group(1), args, negated)


def read_plan(path: Path | str) -> dict[str, Any]:
    """Reads ``plan.json``.

    Raises:
        ProgramError: The file is unreadable or not a JSON object with a ``steps`` list.
    """
    path = Path(path)
    try:
        value = json.loads(read_text(path, ProgramError))
    except json.JSONDecodeError as err:
        raise ProgramError(str(path), err.lineno, f"expected a plan as JSON, found invalid JSON ({err.msg})") from err
    if not isinstance(value, dict) or not isinstance(value.get("steps"), list):
        raise ProgramError(str(path), 1, "field 'steps': expected a list of {skill, args}")
    return value


def bindings_from_plan(path: Path | str, contracts: Mapping[str, Contract]) -> list[StepBinding]:
    """The steps of ``plan.json`` bound to their contracts.

    Raises:
        ProgramError: The file is malformed, names an unknown skill or gives the wrong number of objects.
    """
    value = read_plan(path)
    out: list[StepBinding] = []
    for i, item in enumerate(value["steps"]):
        name = item.get("skill") if isinstance(item, dict) else None
        args = item.get("args") if isinstance(item, dict) else None
        if not isinstance(name, str) or not isinstance(args, list) or not all(isinstance(a, str) for a in args):
            raise ProgramError(str(path), 0, f"field 'steps[{i}]': expected {{'skill': name, 'args': [names]}}")
        if name not in contracts:
            raise ProgramError(
                str(path), 0, f"field 'steps[{i}].skill': expected a skill of the program, found {name!r}"
            )
        contract = contracts[name]
        if len(args) != len(contract.parameters):
            raise ProgramError(
                str(path),
                0,
                f"field 'steps[{i}].args': {name} takes {len(contract.parameters)} objects, found {len(args)}",
            )
        out.append(StepBinding(contract, tuple(args)))
    return out


def goal_from_plan(path: Path | str) -> list[tuple[Triplet, bool]] | None:
    """The goal literals recorded in ``plan.json`` as ``(fact over original names, must hold)``, if any."""
    value = read_plan(path)
    goal = value.get("goal")
    if not isinstance(goal, list) or not all(isinstance(g, str) for g in goal):
        return None
    out = []
    for i, text in enumerate(goal):
        negated = text.startswith("(not ")
        match = _ATOM.match(text[5:-1].strip() if negated else text)
        if match is None:
            raise ProgramError(str(path), 0, f"field 'goal[{i}]': expected a PDDL literal, found {text!r}")
        args = tuple(original_name(a) for a in match.group(2).split())
        out.append((Triplet(match.group(1), args), not negated))
    return out
