"""The skill record: a lifted PDDL action with the motion that executes it, and where each part came from.

A :class:`Skill` holds typed parameters (each remembering the demonstrated node it was lifted from),
preconditions and effects as :class:`Literal` s over the parameters (each remembering whether it came from
Π+, Π− or Π=), inequalities between parameters of one type, the reference frame chosen by the decision tree
of Fig. 5, the waypoints in that frame, where each moved object ends up relative to the frame, and the
provenance of the demonstration. :meth:`Skill.to_json` and :func:`skill_from_json` are the on-disk form.

A record on disk may have been edited by hand or by an attacker, and parts of it reach generated PDDL and robot
code. :func:`skill_from_json` therefore checks every field once, at this boundary, with small ``check_*``
validators that return the cleaned value or raise :class:`RecordError` naming the field (``frame.branch``) with
what was expected and what was found: enums are members of their enum; the skill name and the parameter
variables are identifiers as :func:`onedemo.names.code_identifier` makes them, and literal labels predicate
names, so neither can carry code; every variable a literal, an inequality, a frame or a moved object uses is a
declared parameter, and every waypoint's part exists; numbers are finite (no NaN, no integer beyond a float);
booleans are JSON booleans; poses are 7 finite numbers with a unit quaternion
(:func:`onedemo.geometry.check_pose`); and the free text that generated code may quote (reasons, facts,
warnings) holds no control or line-separator character, so a ``#`` comment stays one line. User names of nodes
and classes may hold anything: they are encoded wherever they reach PDDL or code.
"""

from __future__ import annotations

import json
import keyword
import math
import re
import sys
import unicodedata
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, TypeVar
from typing import Literal as TypingLiteral

from onedemo.geometry import Pose, check_pose
from onedemo.names import CODE_RESERVED

Origin = TypingLiteral["pi_plus", "pi_minus", "pi_same"]
Branch = TypingLiteral["released", "grasped", "held_near", "world", "nearest"]

ORIGINS: tuple[Origin, ...] = ("pi_plus", "pi_minus", "pi_same")
BRANCHES: tuple[Branch, ...] = ("released", "grasped", "held_near", "world", "nearest")
INSTANTS = ("k", "k+lambda", "world")
CAUSES = ("button", "gripper")
METHODS = ("default", "paper")

_CODE_NAME = re.compile(r"[a-z][a-z0-9_]*")
_CODE_AVOIDED = frozenset({"posx", "movel", "wait", "user", "ref"})
"""The names :func:`onedemo.names.code_identifier` never returns (besides Python keywords)."""
_PDDL_CONNECTIVES = frozenset({"and", "or", "not", "imply", "exists", "forall", "when", "either"})
_SHA256 = re.compile(r"[0-9a-f]{64}")
_UNSAFE_CATEGORIES = frozenset({"Cc", "Cf", "Cs", "Zl", "Zp"})
"""Control, format, surrogate and line or paragraph separator characters: they can end a comment's line."""
_LARGEST_FLOAT = sys.float_info.max
_MISSING = object()
_T = TypeVar("_T")
_Choice = TypeVar("_Choice", bound=str)


@dataclass(frozen=True, order=True)
class Parameter:
    """A lifted node: variable name (without ``?``), its class (the PDDL type) and the demonstrated node."""

    var: str
    cls: str
    node: str


@dataclass(frozen=True, order=True)
class Literal:
    """``label(args…)`` over parameter variables, possibly negated, with its Π set."""

    label: str
    args: tuple[str, ...]
    negated: bool = False
    origin: Origin = "pi_same"

    def pddl(self) -> str:
        """The literal in PDDL with ``?`` variables."""
        atom = "(" + " ".join((self.label, *(f"?{a}" for a in self.args))) + ")"
        return f"(not {atom})" if self.negated else atom


@dataclass(frozen=True)
class FrameChoice:
    """The outcome of the Fig. 5 decision tree.

    Attributes:
        branch: ``released`` (released on or near the node, its pose at k+λ), ``grasped`` (the grasped
            object at k), ``held_near`` (held throughout and near the node at the end, k+λ) or ``world``.
        var: The parameter whose pose is the frame, or ``None`` for the world.
        node: The demonstrated node of that parameter.
        instant: ``k``, ``k+lambda`` or ``world``.
        t_s: Time of the instant whose pose was used.
        reason: Why the branch fired, in words.
        facts: The grounded triplets that made it fire, in PDDL.
        frame2world: The frame A at demonstration time.
    """

    branch: Branch
    var: str | None
    node: str | None
    instant: str
    t_s: float | None
    reason: str
    facts: tuple[str, ...]
    frame2world: Pose


@dataclass(frozen=True)
class FramedWaypoint:
    """(σ_i, gripper2frame_i): a waypoint expressed in the reference frame of its part of the motion.

    ``part`` indexes :attr:`Skill.parts`: 0 for a skill stored in one frame.
    """

    t_s: float
    closed: bool
    gripper2frame: Pose
    gripper2world: Pose
    cause: str
    part: int = 0


@dataclass(frozen=True)
class MovedObject:
    """Where a moved object ends up relative to the frame (so a program can predict poses after a step)."""

    var: str
    object2frame: Pose


@dataclass(frozen=True)
class Provenance:
    """Which demonstration a skill was learned from."""

    log: str
    log_sha256: str
    segment: int
    t_start_s: float
    t_stop_s: float
    t_k: float
    t_k_lambda: float
    line: int


@dataclass(frozen=True)
class Skill:
    """A learned skill: a PDDL action plus its motion, with provenance."""

    name: str
    parameters: tuple[Parameter, ...]
    preconditions: tuple[Literal, ...]
    effects: tuple[Literal, ...]
    inequalities: tuple[tuple[str, str], ...]
    frame: FrameChoice
    waypoints: tuple[FramedWaypoint, ...]
    moved: tuple[MovedObject, ...]
    closed_at_start: bool
    provenance: tuple[Provenance, ...]
    classes: tuple[str, ...] = field(default=())
    parts: tuple[FrameChoice, ...] = field(default=())
    method: str = "paper"
    warnings: tuple[str, ...] = field(default=())

    def parameter(self, var: str) -> Parameter:
        """The parameter with variable ``var``."""
        return next(p for p in self.parameters if p.var == var)

    @property
    def frames(self) -> tuple[FrameChoice, ...]:
        """The frame of each part of the motion: :attr:`parts` when piecewise, else the one :attr:`frame`."""
        return self.parts or (self.frame,)

    def frame_of(self, waypoint: FramedWaypoint) -> FrameChoice:
        """The reference frame a waypoint is expressed in."""
        return self.frames[waypoint.part]

    def to_json(self) -> dict[str, Any]:
        """The record as JSON (sorted where order carries no meaning)."""
        return {
            "format": "onedemo-skill",
            "version": 1,
            "name": self.name,
            "parameters": [{"var": p.var, "type": p.cls, "node": p.node} for p in self.parameters],
            "preconditions": [_literal_json(lit) for lit in self.preconditions],
            "effects": [_literal_json(lit) for lit in self.effects],
            "inequalities": [list(pair) for pair in self.inequalities],
            "method": self.method,
            "frame": _frame_json(self.frame),
            "closed_at_start": self.closed_at_start,
            "waypoints": [
                {
                    "t": w.t_s,
                    "closed": w.closed,
                    "gripper2frame": w.gripper2frame.to_list(),
                    "gripper2world": w.gripper2world.to_list(),
                    "cause": w.cause,
                    **({"part": w.part} if self.parts else {}),
                }
                for w in self.waypoints
            ],
            **({"parts": [_frame_json(f) for f in self.parts]} if self.parts else {}),
            "warnings": list(self.warnings),
            "moved": [{"var": m.var, "object2frame": m.object2frame.to_list()} for m in self.moved],
            "classes": list(self.classes),
            "provenance": [_provenance_json(p) for p in self.provenance],
        }


def _frame_json(frame: FrameChoice) -> dict[str, Any]:
    return {
        "branch": frame.branch,
        "var": frame.var,
        "node": frame.node,
        "instant": frame.instant,
        "t": frame.t_s,
        "reason": frame.reason,
        "facts": list(frame.facts),
        "frame2world": frame.frame2world.to_list(),
    }


def _literal_json(lit: Literal) -> dict[str, Any]:
    return {
        "pddl": lit.pddl(),
        "label": lit.label,
        "args": list(lit.args),
        "negated": lit.negated,
        "from": lit.origin,
    }


def _provenance_json(p: Provenance) -> dict[str, Any]:
    return {
        "log": p.log,
        "log_sha256": p.log_sha256,
        "segment": p.segment,
        "line": p.line,
        "t_start": p.t_start_s,
        "t_stop": p.t_stop_s,
        "t_k": p.t_k,
        "t_k_lambda": p.t_k_lambda,
    }


class RecordError(ValueError):
    """A field of a skill record that is not what onedemo writes.

    Args:
        field: The field's path in the record, e.g. ``frame.branch`` or ``waypoints[2].closed``.
        message: What was expected and what was found.
    """

    def __init__(self, field: str, message: str) -> None:
        self.field = field
        super().__init__(f"field {field!r}: {message}" if field else message)


def check_object(value: object, field: str) -> dict[str, Any]:
    """A JSON object."""
    if not isinstance(value, dict):
        raise RecordError(field, f"expected an object, found {_describe(value)}")
    return value


def check_list(value: object, field: str) -> list[Any]:
    """A JSON list."""
    if not isinstance(value, list):
        raise RecordError(field, f"expected a list, found {_describe(value)}")
    return value


def check_choice(value: object, field: str, choices: tuple[_Choice, ...]) -> _Choice:
    """One of ``choices``, exactly."""
    for choice in choices:
        if isinstance(value, str) and value == choice:
            return choice
    raise RecordError(field, f"expected one of {', '.join(map(str, choices))}, found {_describe(value)}")


def check_text(value: object, field: str) -> str:
    """A string that stays one line wherever it is printed: no control, format or line-separator character."""
    if not isinstance(value, str):
        raise RecordError(field, f"expected a string, found {_describe(value)}")
    if any(unicodedata.category(c) in _UNSAFE_CATEGORIES for c in value):
        raise RecordError(field, f"expected one line of text without control characters, found {_describe(value)}")
    return value


def check_node(value: object, field: str) -> str:
    """A user's name of a node or class: any non-empty string (encoded wherever it reaches PDDL or code)."""
    if not isinstance(value, str) or not value:
        raise RecordError(field, f"expected a non-empty string, found {_describe(value)}")
    return value


def check_code_name(value: object, field: str, reserved: frozenset[str] = _CODE_AVOIDED) -> str:
    """A name onedemo generates for code (:func:`onedemo.names.code_identifier`), not one of ``reserved``."""
    if not (isinstance(value, str) and _CODE_NAME.fullmatch(value)) or keyword.iskeyword(value) or value in reserved:
        raise RecordError(
            field, f"expected an identifier [a-z][a-z0-9_]*, not a keyword or built-in, found {_describe(value)}"
        )
    return value


def check_label(value: object, field: str) -> str:
    """A PDDL predicate name as onedemo's predicates have them: ``[a-z][a-z0-9_]*``, not a connective."""
    if not (isinstance(value, str) and _CODE_NAME.fullmatch(value)) or value in _PDDL_CONNECTIVES:
        raise RecordError(field, f"expected a predicate name [a-z][a-z0-9_]*, found {_describe(value)}")
    return value


def check_var(value: object, field: str, declared: Sequence[str]) -> str:
    """One of the skill's declared parameters."""
    if not isinstance(value, str) or value not in declared:
        raise RecordError(field, f"expected a parameter of the skill ({', '.join(declared)}), found {_describe(value)}")
    return value


def check_number(value: object, field: str) -> float:
    """A finite JSON number (not a boolean, not NaN or infinite, not an integer beyond a float)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise RecordError(field, f"expected a number, found {_describe(value)}")
    if (isinstance(value, int) and abs(value) > _LARGEST_FLOAT) or not math.isfinite(value):
        raise RecordError(field, f"expected a finite number, found {_describe(value)}")
    return float(value)


def check_count(value: object, field: str) -> int:
    """A whole number from 0 to 2**63 - 1."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < 2**63:
        raise RecordError(field, f"expected a whole number from 0 to 2**63 - 1, found {_describe(value)}")
    return value


def check_bool(value: object, field: str) -> bool:
    """A JSON boolean: ``"false"`` and ``0`` are not."""
    if not isinstance(value, bool):
        raise RecordError(field, f"expected true or false, found {_describe(value)}")
    return value


def check_record_pose(value: object, field: str) -> Pose:
    """Seven finite numbers with a unit quaternion (:func:`onedemo.geometry.check_pose`)."""
    if isinstance(value, list):
        for i, number in enumerate(value):
            check_number(number, f"{field}[{i}]")
    pose = check_pose(value)
    if isinstance(pose, str):
        raise RecordError(field, pose)
    return pose


def _optional(value: object, field: str, check: Callable[[object, str], _T]) -> _T | None:
    return None if value is None else check(value, field)


def _describe(value: object) -> str:
    """A value as it reads in JSON, on one line and short."""
    if value is _MISSING:
        return "no value"
    if value is None or isinstance(value, bool):
        return json.dumps(value)
    if isinstance(value, int) and abs(value) > _LARGEST_FLOAT:
        return f"a {len(str(abs(value)))}-digit integer"
    if isinstance(value, list | dict):
        return "a list" if isinstance(value, list) else "an object"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


class _Object:
    """The fields of one JSON object of a record, each read with its path in the record."""

    def __init__(self, value: object, where: str) -> None:
        self.values = check_object(value, where)
        self.where = where

    def __call__(self, key: str, default: object = _MISSING) -> tuple[object, str]:
        return self.values.get(key, default), f"{self.where}.{key}" if self.where else key

    def each(self, key: str, required: bool = True) -> list[tuple[object, str]]:
        value, field = self(key, _MISSING if required else [])
        return [(item, f"{field}[{i}]") for i, item in enumerate(check_list(value, field))]


def skill_from_json(value: object) -> Skill:
    """Rebuilds a skill from :meth:`Skill.to_json` output, checking every field on the way.

    Raises:
        RecordError: A field is missing or is not what onedemo writes; the message names the field.
    """
    record = _Object(value, "")
    kind, _ = record("format")
    if kind != "onedemo-skill":
        found = "no 'format'" if kind is _MISSING else f"format {_describe(kind)}"
        raise RecordError("", f"expected a skill record (format 'onedemo-skill'), found {found}")
    version, field = record("version")
    if type(version) is not int or version != 1:
        raise RecordError(field, f"expected 1, found {_describe(version)}")
    parameters = _parameters(record)
    declared = [p.var for p in parameters]
    frame = _frame(*record("frame"), declared)
    parts = tuple(_frame(item, field, declared) for item, field in record.each("parts", required=False))
    return Skill(
        name=check_code_name(*record("name"), reserved=_CODE_AVOIDED | CODE_RESERVED),
        parameters=parameters,
        preconditions=tuple(_literal(item, field, declared) for item, field in record.each("preconditions")),
        effects=tuple(_literal(item, field, declared) for item, field in record.each("effects")),
        inequalities=tuple(_inequality(item, field, declared) for item, field in record.each("inequalities")),
        frame=frame,
        waypoints=tuple(_waypoint(item, field, len(parts) or 1) for item, field in record.each("waypoints")),
        moved=tuple(_moved(item, field, declared) for item, field in record.each("moved")),
        closed_at_start=check_bool(*record("closed_at_start")),
        provenance=tuple(_provenance(item, field) for item, field in record.each("provenance")),
        classes=tuple(check_node(item, field) for item, field in record.each("classes", required=False)),
        parts=parts,
        method=check_choice(*record("method", "paper"), METHODS),
        warnings=tuple(check_text(item, field) for item, field in record.each("warnings", required=False)),
    )


def _parameters(record: _Object) -> tuple[Parameter, ...]:
    parameters: list[Parameter] = []
    for item, where in record.each("parameters"):
        fields = _Object(item, where)
        var, field = fields("var")
        if var in [p.var for p in parameters]:
            raise RecordError(field, f"expected a variable not declared before, found {_describe(var)}")
        parameters.append(
            Parameter(check_code_name(var, field), check_node(*fields("type")), check_node(*fields("node")))
        )
    return tuple(parameters)


def _literal(value: object, where: str, declared: Sequence[str]) -> Literal:
    fields = _Object(value, where)
    literal = Literal(
        check_label(*fields("label")),
        tuple(check_var(arg, field, declared) for arg, field in fields.each("args")),
        check_bool(*fields("negated")),
        check_choice(*fields("from"), ORIGINS),
    )
    pddl, field = fields("pddl")
    if pddl != literal.pddl():
        raise RecordError(field, f"expected {literal.pddl()!r}, found {_describe(pddl)}")
    return literal


def _inequality(value: object, field: str, declared: Sequence[str]) -> tuple[str, str]:
    pair = check_list(value, field)
    if len(pair) != 2:
        raise RecordError(field, f"expected a pair of parameters, found {len(pair)} values")
    return check_var(pair[0], f"{field}[0]", declared), check_var(pair[1], f"{field}[1]", declared)


def _frame(value: object, where: str, declared: Sequence[str]) -> FrameChoice:
    fields = _Object(value, where)
    var, var_field = fields("var")
    node, node_field = fields("node")
    if (var is None) != (node is None):
        raise RecordError(node_field, f"expected null exactly when 'var' is null, found {_describe(node)}")
    return FrameChoice(
        branch=check_choice(*fields("branch"), BRANCHES),
        var=None if var is None else check_var(var, var_field, declared),
        node=_optional(node, node_field, check_node),
        instant=check_choice(*fields("instant"), INSTANTS),
        t_s=_optional(*fields("t"), check_number),
        reason=check_text(*fields("reason")),
        facts=tuple(check_text(fact, field) for fact, field in fields.each("facts")),
        frame2world=check_record_pose(*fields("frame2world")),
    )


def _waypoint(value: object, where: str, parts: int) -> FramedWaypoint:
    fields = _Object(value, where)
    part, field = fields("part", 0)
    index = check_count(part, field)
    if index >= parts:
        raise RecordError(field, f"expected an index below {parts}, the number of parts, found {index}")
    return FramedWaypoint(
        t_s=check_number(*fields("t")),
        closed=check_bool(*fields("closed")),
        gripper2frame=check_record_pose(*fields("gripper2frame")),
        gripper2world=check_record_pose(*fields("gripper2world")),
        cause=check_choice(*fields("cause"), CAUSES),
        part=index,
    )


def _moved(value: object, where: str, declared: Sequence[str]) -> MovedObject:
    fields = _Object(value, where)
    return MovedObject(check_var(*fields("var"), declared), check_record_pose(*fields("object2frame")))


def _provenance(value: object, where: str) -> Provenance:
    fields = _Object(value, where)
    sha, field = fields("log_sha256")
    if not (isinstance(sha, str) and _SHA256.fullmatch(sha)):
        raise RecordError(field, f"expected 64 hex digits, found {_describe(sha)}")
    return Provenance(
        log=check_node(*fields("log")),
        log_sha256=sha,
        segment=check_count(*fields("segment")),
        t_start_s=check_number(*fields("t_start")),
        t_stop_s=check_number(*fields("t_stop")),
        t_k=check_number(*fields("t_k")),
        t_k_lambda=check_number(*fields("t_k_lambda")),
        line=check_count(*fields("line")),
    )
