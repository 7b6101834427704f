"""The on-disk form of a skill (``LIB/skills/<skill>.json``): written from the model, read back and validated.

:func:`skill_to_json` (defined beside the model, in :mod:`onedemo.skill.model`, which needs nothing of this
module) writes a :class:`onedemo.skill.model.Skill` as a JSON object with ``format`` and
``version`` fields, lists kept in the model's order (sorted where order carries no meaning), and the ``part`` of
each waypoint and the ``parts`` list only for a skill stored piecewise, and the ``edits`` list only for a skill
the teacher edited. :func:`skill_from_json` is its inverse
and the boundary check: it reads the record top-down, each object through a small field reader that knows its
path in the record, and checks every field with the validators of :mod:`onedemo.skill.record_checks`, raising
:class:`RecordError` naming the first bad field. Beyond each field on its own it checks what holds between
fields: the parameters are declared once, and every variable a literal, an inequality, a frame or a moved object
uses is one of them; a literal's ``pddl`` text is what its label and arguments make; a frame has a node exactly
when it has a variable; every waypoint's part exists; the provenance names its log by a SHA-256; a strike edit
holds a literal over the parameters that is no longer among the preconditions, and a rename edit the name before.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from typing import TypeVar

from onedemo.names import CODE_AVOIDED, CODE_RESERVED
from onedemo.skill.model import (
    BRANCHES,
    CAUSES,
    CONTACTS,
    EDIT_KINDS,
    INSTANTS,
    METHOD_NAMES,
    ORIGINS,
    Contact,
    FrameChoice,
    FramedWaypoint,
    Literal,
    MovedObject,
    Parameter,
    Provenance,
    Skill,
    UserEdit,
    skill_to_json,
)
from onedemo.skill.record_checks import (
    MISSING,
    RecordError,
    check_bool,
    check_choice,
    check_code_name,
    check_count,
    check_label,
    check_list,
    check_node,
    check_number,
    check_object,
    check_record_pose,
    check_text,
    check_utc_time,
    check_var,
    describe,
)

__all__ = ["RecordError", "skill_from_json", "skill_to_json"]

_SHA256 = re.compile(r"[0-9a-f]{64}")
_T = TypeVar("_T")


def _contact(value: object, where: str, declared: Sequence[str], waypoints: int) -> Contact:
    fields = _Object(value, where)
    index, field = fields("waypoint")
    waypoint = check_count(index, field)
    if waypoint >= waypoints:
        raise RecordError(field, f"expected a waypoint index below {waypoints}, found {waypoint}")
    height, field = fields("part_height_m")
    if check_number(height, field) <= 0:
        raise RecordError(field, f"expected a height above 0, found {describe(height)}")
    return Contact(
        kind=check_choice(*fields("kind"), CONTACTS),
        var=check_var(*fields("var"), declared),
        waypoint=waypoint,
        part_height_m=check_number(height, field),
        grasp_m=check_number(*fields("grasp_m")),
        support_top_m=check_number(*fields("support_top_m", 0.0)),
        gap_m=check_number(*fields("gap_m", 0.0)),
    )


def _optional(value: object, field: str, check: Callable[[object, str], _T]) -> _T | None:
    return None if value is None else check(value, field)


class _Object:
    """The fields of one JSON object of a record, each read with its path in the record."""

    def __init__(self, value: object, where: str) -> None:
        self.values = check_object(value, where)
        self.where = where

    def __call__(self, key: str, default: object = MISSING) -> tuple[object, str]:
        return self.values.get(key, default), f"{self.where}.{key}" if self.where else key

    def each(self, key: str, required: bool = True) -> list[tuple[object, str]]:
        value, field = self(key, MISSING if required else [])
        return [(item, f"{field}[{i}]") for i, item in enumerate(check_list(value, field))]


def skill_from_json(value: object) -> Skill:
    """Rebuilds a skill from :func:`skill_to_json` output, checking every field on the way.

    Raises:
        RecordError: A field is missing or is not what onedemo writes; the message names the field.
    """
    record = _Object(value, "")
    kind, _ = record("format")
    if kind != "onedemo-skill":
        found = "no 'format'" if kind is MISSING else f"format {describe(kind)}"
        raise RecordError("", f"expected a skill record (format 'onedemo-skill'), found {found}")
    version, field = record("version")
    if type(version) is not int or version != 1:
        raise RecordError(field, f"expected 1, found {describe(version)}")
    parameters = _parameters(record)
    declared = [p.var for p in parameters]
    frame = _frame(*record("frame"), declared)
    parts = tuple(_frame(item, field, declared) for item, field in record.each("parts", required=False))
    preconditions = tuple(_literal(item, field, declared) for item, field in record.each("preconditions"))
    return Skill(
        name=check_code_name(*record("name"), reserved=CODE_AVOIDED | CODE_RESERVED),
        parameters=parameters,
        preconditions=preconditions,
        effects=tuple(_literal(item, field, declared) for item, field in record.each("effects")),
        inequalities=tuple(_inequality(item, field, declared) for item, field in record.each("inequalities")),
        frame=frame,
        waypoints=tuple(_waypoint(item, field, len(parts) or 1) for item, field in record.each("waypoints")),
        moved=tuple(_moved(item, field, declared) for item, field in record.each("moved")),
        closed_at_start=check_bool(*record("closed_at_start")),
        provenance=tuple(_provenance(item, field) for item, field in record.each("provenance")),
        classes=tuple(check_node(item, field) for item, field in record.each("classes", required=False)),
        parts=parts,
        method=check_choice(*record("method", "paper"), METHOD_NAMES),
        warnings=tuple(check_text(item, field) for item, field in record.each("warnings", required=False)),
        edits=tuple(
            _edit(item, field, declared, preconditions) for item, field in record.each("edits", required=False)
        ),
        contacts=tuple(
            _contact(item, field, declared, len(record.each("waypoints")))
            for item, field in record.each("contacts", required=False)
        ),
    )


def _parameters(record: _Object) -> tuple[Parameter, ...]:
    parameters: list[Parameter] = []
    for item, where in record.each("parameters"):
        fields = _Object(item, where)
        var, field = fields("var")
        if var in [p.var for p in parameters]:
            raise RecordError(field, f"expected a variable not declared before, found {describe(var)}")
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
        raise RecordError(field, f"expected {literal.pddl()!r}, found {describe(pddl)}")
    return literal


def _edit(value: object, where: str, declared: Sequence[str], preconditions: Sequence[Literal]) -> UserEdit:
    fields = _Object(value, where)
    kind = check_choice(*fields("kind"), EDIT_KINDS)
    time, tool = check_utc_time(*fields("time")), check_text(*fields("tool"))
    if kind == "rename":
        return UserEdit(kind, time, tool, previous_name=check_code_name(*fields("previous_name")))
    value, field = fields("literal")
    literal = _literal(value, field, declared)
    if any(lit.key == literal.key for lit in preconditions):
        raise RecordError(field, f"expected a precondition struck out, found {literal.pddl()!r} still among them")
    return UserEdit(kind, time, tool, literal=literal)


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
        raise RecordError(node_field, f"expected null exactly when 'var' is null, found {describe(node)}")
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
        raise RecordError(field, f"expected 64 hex digits, found {describe(sha)}")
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
