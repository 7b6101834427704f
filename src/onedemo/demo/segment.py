"""Segments of a demonstration: one per start/stop pair, with G_k, G_k+λ and the waypoints D_s.

The semantic network is run through every frame of the log with the update function (so hysteresis sees
the whole history). A segment's G_k is the network after the latest frame at or before its ``start`` (the
first frame of the segment if none precedes it) and G_k+λ the network after the latest frame at or before
its ``stop``. D_s = {(σ_i, gripper2world_i)}: each ``waypoint`` event saves the gripper pose and state of the
latest frame at or before it, and every change of the gripper state inside the segment adds a waypoint at
the frame where it happened (the paper's gripper button), so Algorithm 1 knows where to open or close.

Automatic segmentation (the paper's future work, section 4): a segment in which the gripper closes and
later opens (a whole pick-and-place) is cut between the two, just after the first waypoint that follows
the closing (the lift), else at the closing itself. Each part then gets its own Π sets and its own frame,
so "pick o" replays relative to o and "place o on n" relative to n.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Iterator
from dataclasses import dataclass, replace
from itertools import pairwise
from typing import Literal

from onedemo.demo.log import DemoLog
from onedemo.errors import LogError
from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.scene.codec import Event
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
        log_sha256: The hex SHA-256 of that log as it was read.
        header: The log's header.
        t_start_s: Time of the start event.
        t_stop_s: Time of the stop event.
        before: G_k.
        after: G_k+λ.
        waypoints: D_s in time order.
        closed_at_start: σ before the first waypoint.
        line: Line of the start event in the log.
        pieces: A non-atomic segment (one that grasps and releases) cut at its gripper events
            (:func:`split_at_gripper`); empty for an atomic one.
    """

    index: int
    source: str
    log_sha256: str
    header: Header
    t_start_s: float
    t_stop_s: float
    before: SemanticNetwork
    after: SemanticNetwork
    waypoints: tuple[Waypoint, ...]
    closed_at_start: bool
    line: int
    pieces: tuple[Segment, ...] = ()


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


def segments(log: DemoLog, predicates: PredicateSet | None = None, split: bool = False) -> list[Segment]:
    """Splits a validated log into its start/stop segments.

    Args:
        log: The validated log.
        predicates: The predicate set (defaults of docs/formats.md, "Default predicates" when omitted).
        split: Also cut each segment at its gripper events (:func:`split_at_gripper`).

    Returns:
        The segments in time order, numbered from 0.
    """
    after_frame = dict(run_network(log, predicates))
    timeline = [(log.records[i].t_s, network) for i, network in after_frame.items()]
    if split:
        pieces = [p for seg in _whole_segments(log, predicates, after_frame) for p in split_at_gripper(seg, timeline)]
        return [replace(p, index=i) for i, p in enumerate(pieces)]
    out = []
    for segment in _whole_segments(log, predicates, after_frame):
        parts = split_at_gripper(segment, timeline)
        out.append(replace(segment, pieces=tuple(parts)) if len(parts) > 1 else segment)
    return out


def _whole_segments(
    log: DemoLog, predicates: PredicateSet | None, after_frame: dict[int, SemanticNetwork]
) -> list[Segment]:
    """The start/stop segments of the log, whole."""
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
            before = _backfill(before, current, log, predicates)
            out.append(
                Segment(
                    len(out),
                    log.source,
                    log.sha256,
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


def _backfill(
    before: SemanticNetwork, after: SemanticNetwork, log: DemoLog, predicates: PredicateSet | None
) -> SemanticNetwork:
    """G_k completed with the nodes first seen during the segment, at their first observed pose.

    A node that the camera had not seen yet at k (a dropped detection) has not moved before it is seen:
    leaving it out would make its arrival look like an effect of the skill, on it and on the derived facts
    of its neighbours (a spot under it would seem to have been free).
    """
    missing = set(after.nodes) - set(before.nodes)
    if not missing:
        return before
    first: dict[str, Pose] = {}
    for record in log.records:
        if isinstance(record, Observation):
            for name in missing - set(first):
                if name in record.poses:
                    first[name] = record.poses[name]
    seen = Observation(before.t_s, FrozenMap(first), before.gripper_closed)
    return update(before, seen, log.header, predicates)


def split_at_gripper(segment: Segment, timeline: list[tuple[float, SemanticNetwork]]) -> list[Segment]:
    """Cuts a segment between consecutive gripper events; an atomic segment comes back unchanged.

    Args:
        segment: The segment.
        timeline: ``(t, G)`` after every frame of its log, in time order.

    Returns:
        The parts, in time order.
    """
    changes = [i for i, w in enumerate(segment.waypoints) if w.cause == "gripper"]
    if len(changes) < 2:
        return [segment]
    cuts: list[float] = []
    for here, after in pairwise(changes):
        between = [w for w in segment.waypoints[here + 1 : after] if w.cause == "button"]
        cuts.append(between[0].t_s if between else segment.waypoints[here].t_s)
    times = [t for t, _ in timeline]
    bounds = [segment.t_start_s, *cuts, segment.t_stop_s]
    parts: list[Segment] = []
    closed = segment.closed_at_start
    for t0, t1 in pairwise(bounds):
        before = segment.before if t0 == segment.t_start_s else timeline[max(bisect_right(times, t0) - 1, 0)][1]
        after_net = segment.after if t1 == segment.t_stop_s else timeline[max(bisect_right(times, t1) - 1, 0)][1]
        first = t0 == segment.t_start_s
        waypoints = tuple(w for w in segment.waypoints if (first and w.t_s <= t1) or (not first and t0 < w.t_s <= t1))
        parts.append(
            replace(
                segment,
                t_start_s=t0,
                t_stop_s=t1,
                before=before,
                after=after_net,
                waypoints=waypoints,
                closed_at_start=closed,
            )
        )
        if waypoints:
            closed = waypoints[-1].closed
    return parts
