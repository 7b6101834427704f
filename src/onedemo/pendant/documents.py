"""The documents the session answers with, as typed dictionaries: the state, the live state, the info, a drag.

They are plain dictionaries at run time (the live stream sends them as JSON as they are); the types let the
checker hold the session to the fields docs/formats.md lists, and :mod:`onedemo.pendant.responses` declares the
same fields to FastAPI and the OpenAPI page.
"""

from __future__ import annotations

from typing import TypedDict

from onedemo.pendant.recording import Step


class StateDoc(TypedDict):
    """``GET /api/state`` and the answer of every motion and button (docs/formats.md, "The teach pendant")."""

    t_s: float
    gripper_closed: bool
    gripper_pose: list[float]
    poses: dict[str, list[float]]
    facts: list[list[str]]
    recording: bool
    waypoints: int
    held: str | None
    next: Step
    skills: int
    seq: int
    joints_deg: list[float] | None
    arm: list[list[float]]


NodeDoc = TypedDict("NodeDoc", {"kind": str, "class": str, "size": list[float]})
"""A node of the live document, by name."""


class LiveDoc(StateDoc):
    """A document of the live stream: the state, its wall-clock time, the segment's waypoints, the drawing."""

    wall_ms: float
    segment: list[list[float]]
    nodes: dict[str, NodeDoc]
    layout: dict[str, list[float]]


InfoNode = TypedDict("InfoNode", {"name": str, "kind": str, "class": str, "size": list[float]})
"""A node of ``GET /api/info``."""


class ArmInfo(TypedDict):
    """The arm as the page draws it: its joints, their limits, its reach, its base."""

    joints: list[str]
    limits_deg: list[float]
    reach_m: float
    base: list[float]
    points: list[str]


class InfoDoc(TypedDict):
    """``GET /api/info``: what the page needs once."""

    library: str
    plan_folder: str
    nodes: list[InfoNode]
    table_z: float
    predicates: dict[str, str]
    render: bool
    mode: str
    render_note: str | None
    arm: ArmInfo | None


class LimitDoc(TypedDict):
    """What stopped a drag short of its point (:class:`onedemo.pendant.arm.Limit`)."""

    kind: str
    joint: int | None
    value: float
    limit: float


class DragDoc(StateDoc):
    """``POST /api/drag``: the state after the drag, whether the arm reached the point, and why not."""

    reached: bool
    message: str
    limit: LimitDoc | None
