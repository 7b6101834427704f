"""The skill model: a lifted PDDL action with the motion that executes it, and where each part came from.

A :class:`Skill` holds typed parameters (each remembering the demonstrated node it was lifted from),
preconditions and effects as :class:`Literal` s over the parameters (each remembering whether it came from
Π+, Π− or Π=), inequalities between parameters of one type, the reference frame chosen by the decision tree
of Fig. 5, the waypoints in that frame, where each moved object ends up relative to the frame, the
provenance of the demonstration, and the teacher's edits of it (:class:`UserEdit`: a precondition struck out,
a rename), which learning keeps (:func:`onedemo.skill.edits.apply_edits`). The values are frozen dataclasses;
their on-disk form is written here (:func:`skill_to_json`, :meth:`Skill.to_json`: a JSON object with
``format`` and ``version`` fields) and read back and validated by :func:`onedemo.skill.record.skill_from_json`,
which builds on this module and never the other way round.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass, field
from typing import Any
from typing import Literal as TypingLiteral

from onedemo.geometry import Pose

Origin = TypingLiteral["pi_plus", "pi_minus", "pi_same"]
Branch = TypingLiteral["released", "grasped", "held_near", "world", "nearest"]

ORIGINS: tuple[Origin, ...] = ("pi_plus", "pi_minus", "pi_same")
BRANCHES: tuple[Branch, ...] = ("released", "grasped", "held_near", "world", "nearest")
INSTANTS = ("k", "k+lambda", "world")
CAUSES = ("button", "gripper", "synthesised")
MethodName = TypingLiteral["default", "paper"]
"""The two methods a skill is learned by: onedemo's ``default`` and the ``paper``'s rules as written (the one
spelling of them everywhere: the record's ``method``, ``learn --method``, ``learn-traces --method``)."""
METHOD_NAMES: tuple[MethodName, ...] = ("default", "paper")
EDIT_KINDS = ("strike", "rename")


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

    def pddl(self, constants: Collection[str] = ()) -> str:
        """The literal in PDDL with ``?`` variables.

        Args:
            constants: Arguments that are constants of the domain, written without ``?``.
        """
        atom = "(" + " ".join((self.label, *(a if a in constants else f"?{a}" for a in self.args))) + ")"
        return f"(not {atom})" if self.negated else atom

    @property
    def key(self) -> tuple[str, tuple[str, ...], bool]:
        """The literal without its Π origin: label, arguments, negated (the same condition, whatever Π gave it)."""
        return (self.label, self.args, self.negated)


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


CONTACTS = ("grasp", "release")
"""The kinds of a :class:`Contact`."""


@dataclass(frozen=True)
class Contact:
    """Where a grasp or a release touches, relative to the sizes it was taught with (:mod:`onedemo.skill.frames`).

    Attributes:
        kind: ``grasp`` (the gripper closes on ``var``) or ``release`` (it opens, setting ``var`` down).
        var: The part grasped or released.
        waypoint: The index of the waypoint at which the gripper switches.
        part_height_m: The part's height in the demonstration.
        grasp_m: How far the TCP was above the part's centre while it held it.
        support_top_m: For a release, the support's top above its pose (an object's half height, a spot's 0).
        gap_m: For a release, the part's bottom above the support's top when the gripper opened.
    """

    kind: str
    var: str
    waypoint: int
    part_height_m: float
    grasp_m: float
    support_top_m: float = 0.0
    gap_m: float = 0.0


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
class UserEdit:
    """A change the teacher made to a learned skill, with when and with which tool.

    Attributes:
        kind: ``strike`` (a precondition struck out: the skill no longer asks for it) or ``rename``.
        time: When, ISO-8601 in UTC (``2026-12-15T03:30:00Z``).
        tool: The tool the edit was made with, e.g. ``onedemo teach``.
        literal: With ``strike``: the precondition struck out, over the skill's parameters.
        previous_name: With ``rename``: the skill's name before.
    """

    kind: str
    time: str
    tool: str
    literal: Literal | None = None
    previous_name: str | None = None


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
    method: MethodName = "paper"
    warnings: tuple[str, ...] = field(default=())
    edits: tuple[UserEdit, ...] = field(default=())
    contacts: tuple[Contact, ...] = field(default=())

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
        """The record as JSON (sorted where order carries no meaning): :func:`skill_to_json`."""
        return skill_to_json(self)


def skill_to_json(skill: Skill) -> dict[str, Any]:
    """The record of a skill as JSON (sorted where order carries no meaning)."""
    return {
        "format": "onedemo-skill",
        "version": 1,
        "name": skill.name,
        "parameters": [{"var": p.var, "type": p.cls, "node": p.node} for p in skill.parameters],
        "preconditions": [_literal_json(lit) for lit in skill.preconditions],
        "effects": [_literal_json(lit) for lit in skill.effects],
        "inequalities": [list(pair) for pair in skill.inequalities],
        "method": skill.method,
        "frame": _frame_json(skill.frame),
        "closed_at_start": skill.closed_at_start,
        "waypoints": [
            {
                "t": w.t_s,
                "closed": w.closed,
                "gripper2frame": w.gripper2frame.to_list(),
                "gripper2world": w.gripper2world.to_list(),
                "cause": w.cause,
                **({"part": w.part} if skill.parts else {}),
            }
            for w in skill.waypoints
        ],
        **({"parts": [_frame_json(f) for f in skill.parts]} if skill.parts else {}),
        "warnings": list(skill.warnings),
        "moved": [{"var": m.var, "object2frame": m.object2frame.to_list()} for m in skill.moved],
        "classes": list(skill.classes),
        "provenance": [_provenance_json(p) for p in skill.provenance],
        **({"edits": [_edit_json(e) for e in skill.edits]} if skill.edits else {}),
        **({"contacts": [_contact_json(c) for c in skill.contacts]} if skill.contacts else {}),
    }


def _contact_json(contact: Contact) -> dict[str, object]:
    return {
        "kind": contact.kind,
        "var": contact.var,
        "waypoint": contact.waypoint,
        "part_height_m": contact.part_height_m,
        "grasp_m": contact.grasp_m,
        **({"support_top_m": contact.support_top_m, "gap_m": contact.gap_m} if contact.kind == "release" else {}),
    }


def _edit_json(edit: UserEdit) -> dict[str, object]:
    return {
        "kind": edit.kind,
        "time": edit.time,
        "tool": edit.tool,
        **({"literal": _literal_json(edit.literal)} if edit.literal is not None else {}),
        **({"previous_name": edit.previous_name} if edit.previous_name is not None else {}),
    }


def _frame_json(frame: FrameChoice) -> dict[str, object]:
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


def _literal_json(lit: Literal) -> dict[str, object]:
    return {
        "pddl": lit.pddl(),
        "label": lit.label,
        "args": list(lit.args),
        "negated": lit.negated,
        "from": lit.origin,
    }


def _provenance_json(p: Provenance) -> dict[str, object]:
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
