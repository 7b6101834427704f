"""The request bodies of the pendant API (docs/formats.md, "The teach pendant"), as strict pydantic models.

Every model forbids unknown fields and is strict: a number must be a finite JSON number (``"0.01"`` and
``true`` are refused), a boolean a JSON boolean (``"yes"`` is refused), so a misspelt field or a value of the
wrong kind is refused with a 422 and one line naming the field, before the session is touched (duplicate keys
and ``NaN`` are refused earlier, by :mod:`onedemo.pendant.guard`). Coordinates and quaternion components are
bounded (:data:`MAX_COORDINATE`), so no norm overflows; goal facts nest at most :data:`MAX_NESTING` parentheses
deep. Scenes are checked by the scene file's own reader (:func:`onedemo.pendant.scenes.scene_from_json`), so
they carry the same messages as ``onedemo plan --init``.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, field_validator

MAX_COORDINATE = 1e3
"""The largest magnitude of a coordinate (m) or a quaternion component in a request."""
MAX_NESTING = 64
"""The deepest nesting of parentheses goal facts may have (a conjunction of facts needs two)."""

Coordinate = Annotated[float, Field(ge=-MAX_COORDINATE, le=MAX_COORDINATE)]


class _Body(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, strict=True)


class Jog(_Body):
    """A jog: a world offset of the TCP in metres and a turn about the world z axis in radians."""

    dx: Coordinate = 0.0
    dy: Coordinate = 0.0
    dz: Coordinate = 0.0
    dyaw: Coordinate = 0.0


class MoveTo(_Body):
    """A straight-line move of the TCP to a pose ``[x, y, z, qx, qy, qz, qw]``."""

    pose: list[Coordinate] = Field(min_length=7, max_length=7)


class MoveAbove(_Body):
    """A move 10 cm above a node of the cell, or above the table point ``(x, y)`` when ``node`` is empty."""

    node: str = Field(default="", max_length=200)
    x: Coordinate | None = None
    y: Coordinate | None = None


class Drag(_Body):
    """A drag of the TCP towards the point ``(x, y, z)`` of the world, in metres (its orientation kept)."""

    x: Coordinate
    y: Coordinate
    z: Coordinate


class Gripper(_Body):
    """The gripper's wanted state."""

    closed: bool


def nesting(text: str) -> int:
    """The deepest nesting of parentheses in ``text``."""
    depth = deepest = 0
    for char in text:
        if char == "(":
            depth += 1
            deepest = max(deepest, depth)
        elif char == ")":
            depth -= 1
    return deepest


class PlanRequest(_Body):
    """A goal: PDDL facts such as ``(is_stacked_on red green)``, a scene file's JSON, or both."""

    goal_facts: str | None = Field(default=None, max_length=20000)
    goal_scene: dict[str, Any] | None = None

    @field_validator("goal_facts")
    @classmethod
    def _shallow(cls, value: str | None) -> str | None:
        if value is not None and (deep := nesting(value)) > MAX_NESTING:
            raise ValueError(f"expected facts nested at most {MAX_NESTING} parentheses deep, found {deep}")
        return value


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
