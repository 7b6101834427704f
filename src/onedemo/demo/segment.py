"""Segments of a demonstration: one per start/stop pair, with G_k, G_k+λ and the waypoints D_s.

The semantic network is run through every frame of the log with the update function (so hysteresis sees
the whole history). A segment's G_k is the network after the latest frame at or before its ``start`` (the
first frame of the segment if none precedes it) and G_k+λ the network after the latest frame at or before
its ``stop``. D_s = {(σ_i, gripper2world_i)}: each ``waypoint`` event saves the gripper pose and state of the
latest frame at or before it, and every change of the gripper state inside the segment adds a waypoint at
the frame where it happened (the paper's gripper button), so Algorithm 1 knows where to open or close.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Literal

from onedemo.demo.log import DemoLog, Event
from onedemo.errors import LogError
from onedemo.geometry import Pose
from onedemo.scene.model import Header, Observation
from onedemo.scene.network import SemanticNetwork
from onedemo.scene.predicates import PredicateSet
from onedemo.scene.update import initial_network, update


@dataclass(frozen=True)
class Waypoint:
    """One element (σ_i, gripper2world_i) of D_s.

    Attributes:
        t_s: Time of the frame the pose comes from.
        gripper2world: The TCP pose.
        closed: σ_i, the gripper state at the waypoint.
        cause: ``button`` (a waypoint event) or ``gripper`` (the gripper state changed).
    """

    t_s: float
    gripper2world: Pose
    closed: bool
    cause: Literal["button", "gripper"]


@dataclass(frozen=True)
class Segment:
    """A demonstrated skill before extraction.

    Attributes:
        index: 0-based position of the segment in its log.
        source: The log it came from.
        header: The log's header.
        t_start: Time of the start event.
        t_stop: Time of the stop event.
        before: G_k.
        after: G_k+λ.
        waypoints: D_s in time order.
        closed_at_start: σ before the first waypoint.
        line: Line of the start event in the log.
    """

    index: int
    source: str
    header: Header
    t_start: float
    t_stop: float
    before: SemanticNetwork
    after: SemanticNetwork
    waypoints: tuple[Waypoint, ...]
    closed_at_start: bool
    line: int


def run_network(log: DemoLog, predicates: PredicateSet | None = None) -> Iterator[tuple[int, SemanticNetwork]]:
    """Yields ``(record index, G)`` after each frame of the log."""
    network = initial_network(log.header)
    for i, record in enumerate(log.records):
        if isinstance(record, Observation):
            network = update(network, record, log.header, predicates)
            yield i, network


def network_at(log: DemoLog, t_s: float, predicates: PredicateSet | None = None) -> SemanticNetwork:
    """The network after the latest frame at or before ``t_s`` (the first frame if ``t_s`` precedes all)."""
    chosen: SemanticNetwork | None = None
    for i, network in run_network(log, predicates):
        if chosen is None or log.records[i].t_s <= t_s:
            chosen = network
        else:
            break
    if chosen is None:
        raise LogError(log.source, 0, "expected at least one frame, found none")
    return chosen


def segments(log: DemoLog, predicates: PredicateSet | None = None) -> list[Segment]:
    """Splits a validated log into its start/stop segments."""
    after_frame = dict(run_network(log, predicates))
    out: list[Segment] = []
    current: SemanticNetwork | None = None
    start: tuple[float, int, SemanticNetwork | None, bool] | None = None
    waypoints: list[Waypoint] = []
    closed = False
    gripper = log.header.gripper.name
    for i, record in enumerate(log.records):
        if isinstance(record, Observation):
            network = after_frame[i]
            if start is not None and network.gripper_closed != closed and gripper in network.poses:
                waypoints.append(Waypoint(record.t_s, network.poses[gripper], network.gripper_closed, "gripper"))
            if start is not None and start[2] is None:
                start = (start[0], start[1], network, closed)
            current, closed = network, network.gripper_closed
            continue
        assert isinstance(record, Event)
        if record.kind == "start":
            start = (record.t_s, log.lines[i], current, closed)
            waypoints = []
        elif record.kind == "waypoint" and current is not None and gripper in current.poses:
            waypoints.append(Waypoint(record.t_s, current.poses[gripper], current.gripper_closed, "button"))
        elif record.kind == "stop" and start is not None and current is not None:
            t_start, line, before, closed_at_start = start
            assert before is not None  # read_log guarantees a frame inside every segment
            out.append(
                Segment(
                    len(out),
                    log.source,
                    log.header,
                    t_start,
                    record.t_s,
                    before,
                    current,
                    tuple(waypoints),
                    closed_at_start,
                    line,
                )
            )
            start = None
    return out
