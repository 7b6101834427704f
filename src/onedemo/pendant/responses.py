"""The answers of the pendant API (docs/formats.md, "The teach pendant") as pydantic models.

Each route declares its answer as one of these, so the OpenAPI page (``/docs``, ``/openapi.json``) documents
every field of every endpoint, and FastAPI checks each answer against its model before it leaves.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field


class _Answer(BaseModel):
    model_config = ConfigDict(populate_by_name=True)


class State(_Answer):
    """The cell now (``GET /api/state``, and the answer of every motion and button)."""

    t_s: float = Field(description="simulated time of the cell in seconds")
    gripper_closed: bool
    gripper_pose: list[float] = Field(description="the TCP as [x, y, z, qx, qy, qz, qw]")
    poses: dict[str, list[float]] = Field(description="every node's pose, by name")
    facts: list[list[str]] = Field(description="the semantic network's facts, [label, node…], sorted")
    recording: bool = Field(description="whether a demonstration is in progress")
    waypoints: int = Field(description="waypoints of the demonstration in progress")
    held: str | None = Field(description="the object in the gripper, if any")
    next: str = Field(description="the step the page's strip lights: start, move, waypoint, gripper, stop, plan, run")
    skills: int = Field(description="how many skills the library holds")
    seq: int = Field(description="the number of the latest state document streamed (this one's, or the one before)")
    joints_deg: list[float] | None = Field(
        description="the arm's joint position in degrees, joint 1 to 6 (posj order); null for a real cell"
    )
    arm: list[list[float]] = Field(
        description="the arm's points [x, y, z] (base, shoulder, elbow, wrist, flange, tcp) by forward kinematics; "
        "empty for a real cell"
    )


class DragLimit(_Answer):
    """What stopped a drag short of its point."""

    kind: str = Field(description="workspace, reach, joint_limit or singularity")
    joint: int | None = Field(description="the joint (1 to 6) for a joint limit or a jump, else null")
    value: float = Field(description="the joint's angle (°), the point's distance from the base (m), or 0")
    limit: float = Field(description="the joint's limit (± °), the reach (m), or 0")


class DragAnswer(State):
    """The cell after a drag of the TCP, whether the arm reached the point, and why not."""

    reached: bool = Field(description="whether the TCP reached the dragged point")
    message: str = Field(description="one line for the teacher when it did not (empty when it did)")
    limit: DragLimit | None = Field(description="what stopped the arm, if a limit did (null for a contact)")


class Node(_Answer):
    """A node of the cell."""

    name: str
    kind: str = Field(description="gripper, object or spot")
    cls: str = Field(alias="class", description="its class, the PDDL type")
    size: list[float] = Field(description="its box in metres")


class ArmInfo(_Answer):
    """The simulated arm: its joints, their limits, its reach and its base."""

    joints: list[str]
    limits_deg: list[float] = Field(description="each joint's position limit, ± degrees")
    reach_m: float = Field(description="the flange's farthest distance from the shoulder")
    base: list[float] = Field(description="the base's position [x, y, z]")
    points: list[str] = Field(description="the names of the state's arm points, in order")


class Info(_Answer):
    """What the page needs once (``GET /api/info``)."""

    library: str
    plan_folder: str
    nodes: list[Node]
    table_z: float
    predicates: dict[str, str] = Field(description="each predicate's plain-words template")
    render: bool = Field(description="whether there is a live image")
    mode: str = Field(description="simulation or camera")
    render_note: str | None = Field(description="why there is no live image, if there is none")
    arm: ArmInfo | None = Field(description="the simulated arm, for the page's drawing; null for a real cell")


class FrameCard(_Answer):
    """Which frame a skill's motion is replayed in, and why."""

    branch: str
    reason: str
    facts: list[str]
    sentence: str = Field(description="the decision as one sentence in the demonstration's names")


class Card(_Answer):
    """A skill as the page shows it: the API's skill fields, the words, support and strikes."""

    name: str
    parameters: list[list[str]] = Field(description="[variable, class] of each parameter")
    preconditions: list[str] = Field(description="PDDL, as domain.pddl has them")
    effects: list[str]
    frame: FrameCard
    warnings: list[str]
    preconditions_words: list[str] = Field(description="the preconditions in the teacher's words")
    effects_words: list[str]
    inequalities: list[str]
    parameters_words: list[str]
    needs: list[str] = Field(description="each precondition with the demonstration's object names")
    afterwards: list[str] = Field(description="each effect with the demonstration's object names")
    takes: list[str] = Field(description="each parameter with the object it was in the demonstration")
    demonstrations: int
    method: str
    struck: list[str] = Field(description="the preconditions struck out by the teacher, in PDDL")
    struck_words: list[str] = Field(description="the same, in the demonstration's names")
    pddl: str = Field(description="the skill's :action exactly as domain.pddl has it")
    outcome: str | None = Field(default=None, description="after a stop: new, replaced, refined or known")


class Library(_Answer):
    """Every skill as a card, the domain's text, the demonstration logs."""

    skills: list[Card]
    domain: str
    logs: list[str]


class Learned(_Answer):
    """What the stop button taught."""

    skills: list[Card]
    log: str
    download: str


class PlanStep(_Answer):
    """A step of a plan."""

    skill: str
    args: list[str]


class PlanAnswer(_Answer):
    """A plan in words, or why there is none."""

    status: str = Field(description="solved, unsolvable, timeout, invalid_goal or error")
    steps: list[PlanStep]
    reason: str
    words: list[str] = Field(description="each step in words")
    diagnosis: list[str]
    goal: list[str]
    downloads: list[str]


class RunStep(_Answer):
    """An executed step and how it ended."""

    skill: str
    args: list[str]
    step: str
    status: str
    failed: list[str]


class RunAnswer(_Answer):
    """A run of the last plan in the live cell, every step checked."""

    goal_reached: bool
    replanned: bool = Field(description="whether the cell had changed and the goal was planned again first")
    status: str
    reason: str
    unmet: list[str]
    steps: list[RunStep]
    final: dict[str, Any] | None = Field(description="the cell at the end, as a scene file")
    plan: PlanAnswer | None = Field(default=None, description="the new plan when planning again found none")


class Refusal(_Answer):
    """A refused request: one line."""

    error: str
