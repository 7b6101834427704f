"""The request bodies of the pendant API (docs/formats.md, "The teach pendant"), as strict pydantic models.

Every model forbids unknown fields and takes numbers only as finite JSON numbers, so a misspelt field or a
string where a number belongs is refused with a 422 and one line naming the field, before the session is
touched. Scenes are checked by the scene file's own reader (:func:`onedemo.pendant.scenes.scene_from_json`),
so they carry the same messages as ``onedemo plan --init``.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field


class _Body(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, strict=False)


class Jog(_Body):
    """A jog: a world offset of the TCP in metres and a turn about the world z axis in radians."""

    dx: float = 0.0
    dy: float = 0.0
    dz: float = 0.0
    dyaw: float = 0.0


class MoveTo(_Body):
    """A straight-line move of the TCP to a pose ``[x, y, z, qx, qy, qz, qw]``."""

    pose: list[float] = Field(min_length=7, max_length=7)


class MoveAbove(_Body):
    """A move 10 cm above a node of the cell, or above the table point ``(x, y)`` when ``node`` is empty."""

    node: str = Field(default="", max_length=200)
    x: float | None = None
    y: float | None = None


class Gripper(_Body):
    """The gripper's wanted state."""

    closed: bool


class Plan(_Body):
    """A goal: PDDL facts such as ``(is_stacked_on red green)``, a scene file's JSON, or both."""

    goal_facts: str | None = Field(default=None, max_length=20000)
    goal_scene: dict[str, Any] | None = None


class Rename(_Body):
    """A new name for a skill."""

    skill: str = Field(max_length=200)
    name: str = Field(max_length=200)


class SkillRef(_Body):
    """A skill of the library."""

    skill: str = Field(max_length=200)


class Strike(_Body):
    """A precondition to strike out of a skill, in PDDL as its card shows it."""

    skill: str = Field(max_length=200)
    precondition: str = Field(max_length=2000)
