"""The teacher's edits of a skill: striking a precondition out, renaming, and keeping both through learning.

An edit lives in the skill's record (:attr:`onedemo.skill.model.Skill.edits`), oldest first, stamped with the
time in UTC and the tool. :func:`strike` removes a precondition from the skill and appends a ``strike`` edit
holding it; :func:`rename` gives the skill a new name and appends a ``rename`` edit holding the old one.

Learning builds a skill afresh from a demonstration, so it would bring a struck precondition back. Wherever a
skill is learned again from its own demonstration or refined by a further one, :func:`apply_edits` carries the
known skill's edits onto the result: every edit is appended unless the skill has it already, and every
precondition equal to a struck literal (same label, arguments and sign; its Π origin does not matter) is
removed. A strike over a variable the new skill does not have (the same segment learned with another method)
cannot apply and is dropped. The function is idempotent, and a skill without edits comes out unchanged.
"""

from __future__ import annotations

import datetime
from collections.abc import Sequence
from dataclasses import replace

from onedemo.skill.model import Literal, Skill, UserEdit

TEACH_TOOL = "onedemo teach"
"""The tool name the teach pendant stamps its edits with."""


def utc_now() -> str:
    """The time now, ISO-8601 in UTC to the second (``2026-12-15T03:30:00Z``)."""
    return datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def struck(skill: Skill) -> tuple[UserEdit, ...]:
    """The skill's ``strike`` edits, oldest first."""
    return tuple(e for e in skill.edits if e.kind == "strike" and e.literal is not None)


def strike(skill: Skill, literal: Literal, tool: str, time: str | None = None) -> Skill:
    """The skill without the precondition ``literal``, the strike recorded as an edit.

    Args:
        skill: The skill; ``literal`` is one of its preconditions.
        literal: The precondition struck out.
        tool: The tool the edit is made with.
        time: When (ISO-8601 UTC; now when omitted).
    """
    return apply_edits(skill, (UserEdit("strike", time or utc_now(), tool, literal=literal),))


def rename(skill: Skill, name: str, tool: str, time: str | None = None) -> Skill:
    """The skill named ``name``, the rename recorded as an edit (none when the name is unchanged)."""
    if name == skill.name:
        return skill
    edit = UserEdit("rename", time or utc_now(), tool, previous_name=skill.name)
    return replace(skill, name=name, edits=(*skill.edits, edit))


def apply_edits(skill: Skill, edits: Sequence[UserEdit]) -> Skill:
    """The skill with ``edits`` carried over: struck preconditions removed, the edits appended (module docstring)."""
    declared = {p.var for p in skill.parameters}
    kept = list(skill.edits)
    for edit in edits:
        if edit in kept or (edit.literal is not None and not set(edit.literal.args) <= declared):
            continue
        kept.append(edit)
    gone = {e.literal.key for e in kept if e.kind == "strike" and e.literal is not None}
    preconditions = tuple(lit for lit in skill.preconditions if lit.key not in gone)
    if preconditions == skill.preconditions and len(kept) == len(skill.edits):
        return skill
    return replace(skill, preconditions=preconditions, edits=tuple(kept))
