"""The skill record: a lifted PDDL action with the motion that executes it, and where each part came from.

A :class:`Skill` holds typed parameters (each remembering the demonstrated node it was lifted from),
preconditions and effects as :class:`Literal` s over the parameters (each remembering whether it came from
Π+, Π− or Π=), inequalities between parameters of one type, the reference frame chosen by the decision tree
of Fig. 5, the waypoints in that frame, where each moved object ends up relative to the frame, and the
provenance of the demonstration. :meth:`Skill.to_json` and :func:`skill_from_json` are the on-disk form.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any
from typing import Literal as TypingLiteral

from onedemo.geometry import Pose

Origin = TypingLiteral["pi_plus", "pi_minus", "pi_same"]
Branch = TypingLiteral["released", "grasped", "held_near", "world", "nearest"]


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


def _frame(frame: dict[str, Any]) -> FrameChoice:
    return FrameChoice(
        branch=frame["branch"],
        var=frame["var"],
        node=frame["node"],
        instant=str(frame["instant"]),
        t_s=frame["t"],
        reason=str(frame["reason"]),
        facts=tuple(str(f) for f in frame["facts"]),
        frame2world=Pose.from_list(frame["frame2world"]),
    )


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


def skill_from_json(value: dict[str, Any]) -> Skill:
    """Rebuilds a skill from :meth:`Skill.to_json` output (raises ``KeyError``/``TypeError``/``ValueError``)."""
    skill = Skill(
        name=str(value["name"]),
        parameters=tuple(Parameter(str(p["var"]), str(p["type"]), str(p["node"])) for p in value["parameters"]),
        preconditions=tuple(_literal(v) for v in value["preconditions"]),
        effects=tuple(_literal(v) for v in value["effects"]),
        inequalities=tuple((str(a), str(b)) for a, b in value["inequalities"]),
        frame=_frame(value["frame"]),
        waypoints=tuple(
            FramedWaypoint(
                float(w["t"]),
                bool(w["closed"]),
                Pose.from_list(w["gripper2frame"]),
                Pose.from_list(w["gripper2world"]),
                str(w["cause"]),
                int(w.get("part", 0)),
            )
            for w in value["waypoints"]
        ),
        moved=tuple(MovedObject(str(m["var"]), Pose.from_list(m["object2frame"])) for m in value["moved"]),
        closed_at_start=bool(value["closed_at_start"]),
        provenance=tuple(
            Provenance(
                str(p["log"]),
                str(p["log_sha256"]),
                int(p["segment"]),
                float(p["t_start"]),
                float(p["t_stop"]),
                float(p["t_k"]),
                float(p["t_k_lambda"]),
                int(p["line"]),
            )
            for p in value["provenance"]
        ),
        classes=tuple(str(c) for c in value.get("classes", ())),
        parts=tuple(_frame(f) for f in value.get("parts", ())),
        method=str(value.get("method", "paper")),
        warnings=tuple(str(w) for w in value.get("warnings", ())),
    )
    if any(not 0 <= w.part < len(skill.frames) for w in skill.waypoints):
        raise ValueError(f"expected every waypoint's part below {len(skill.frames)}, found another")
    return skill


def _literal(value: dict[str, Any]) -> Literal:
    origin = value["from"]
    if origin not in ("pi_plus", "pi_minus", "pi_same"):
        raise ValueError(f"expected from to be pi_plus, pi_minus or pi_same, found {origin!r}")
    return Literal(str(value["label"]), tuple(str(a) for a in value["args"]), bool(value["negated"]), origin)
