"""Conversion of a ROS 2 bag (sqlite3 or mcap storage) into a demonstration log (docs/formats.md).

The bag is read with ``rosbags``' ``AnyReader`` (message definitions from the bag, ROS 2 Humble types as the
fallback). First every topic the map names is checked to exist with the right type. Then the messages are replayed
in bag (receive) time order, with ``t_s`` measured from the bag's start:

- ``tf2_msgs/msg/TFMessage`` updates a :class:`~onedemo.rosbag.tf.TfBuffer`; after each one, every tf-tracked
  object whose chain reaches the world frame gets a new pose ``frame2world @ object2frame``;
- ``geometry_msgs/msg/PoseStamped`` gives its object's pose in its ``header.frame_id`` (the world when that is empty
  or the world frame, else placed through tf);
- ``std_msgs/msg/Bool`` on the gripper topic sets the gripper state; ``std_msgs/msg/String`` on the events topic
  presses a button (``start``, ``waypoint`` or ``stop``).

The pose updates are then resampled to ``rate_hz``: frame ``k`` at ``t = k / rate_hz`` holds every object updated
since the previous frame, at its latest pose (objects not updated are left out and keep their state). Buttons and
gripper state are merged in as for camera recordings (:func:`onedemo.demo.events.merge`); an events file, when
given, replaces the button topic, and its gripper lines, if any, replace the gripper topic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.interfaces import Connection
from rosbags.rosbag2 import ReaderError
from rosbags.typesys import Stores, get_typestore

from onedemo.demo.events import EventScript, GripperChange, merge
from onedemo.demo.log_codec import EVENTS, Event, Record, check_events
from onedemo.errors import VisionError
from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose, check_pose
from onedemo.rosbag.tf import TfBuffer
from onedemo.rosbag.topics import BOOL, POSE_STAMPED, STRING, TF_MESSAGE, BagError, TopicMap
from onedemo.scene.model import Header


@dataclass(frozen=True)
class BagImport:
    """The imported log and what was skipped.

    Attributes:
        header: The log header.
        records: Frames and events.
        messages: Messages read.
        skipped: Pose messages that could not be used (bad quaternion, frame not reachable through tf).
    """

    header: Header
    records: tuple[Record, ...]
    messages: int
    skipped: int


@dataclass
class _Replay:
    """What the replay collects: pose updates, gripper changes, button presses."""

    updates: list[tuple[float, str, Pose]] = field(default_factory=list)
    gripper: list[GripperChange] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    tf: TfBuffer = field(default_factory=TfBuffer)
    messages: int = 0
    skipped: int = 0


def import_bag(bag: Path, topics: TopicMap, script: EventScript | None = None) -> BagImport:
    """Reads a bag and builds the log.

    Raises:
        BagError: The bag is unreadable or lacks a mapped topic; a button message is not a known button.
        VisionError: The buttons do not form start/stop segments with frames.
    """
    try:
        with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
            connections = _check_topics(reader, bag, topics, script)
            replay = _Replay()
            for connection, timestamp, raw in reader.messages(connections=connections):
                t_s = (timestamp - reader.start_time) / 1e9
                _apply(replay, topics, connection.topic, t_s, reader.deserialize(raw, connection.msgtype), bag)
            duration = (reader.end_time - reader.start_time) / 1e9
    except (AnyReaderError, ReaderError, OSError) as err:
        raise BagError(str(bag), 0, f"expected a readable ROS 2 bag (sqlite3 or mcap), found {err}") from err
    events = _buttons(replay, bag, topics, script)
    frames = _resample(replay.updates, topics.rate_hz, duration)
    records = merge(frames, events)
    header = topics.header
    meta = FrozenMap({"source": "ros2 bag", "bag": bag.name})
    return BagImport(
        Header(header.table_z, header.nodes, header.fixed_poses, header.robot, meta),
        tuple(records),
        replay.messages,
        replay.skipped,
    )


def _check_topics(reader: AnyReader, bag: Path, topics: TopicMap, script: EventScript | None) -> list[Connection]:
    present = {c.topic: c.msgtype for c in reader.connections}
    wanted: list[tuple[str, str, int]] = []
    for source in topics.sources:
        if source.topic is not None:
            wanted.append((source.topic, POSE_STAMPED, source.line))
    if any(s.frame is not None for s in topics.sources):
        tf_present = [t for t in topics.tf_topics if present.get(t) == TF_MESSAGE]
        if not tf_present:
            line = topics.lines.get("tf_topics", topics.lines.get("objects", 0))
            raise BagError(
                topics.path,
                line,
                f"field 'tf_topics': expected one of {list(topics.tf_topics)} "
                f"({TF_MESSAGE}) in {bag}, found {_listing(present)}",
            )
        wanted.extend((t, TF_MESSAGE, 0) for t in tf_present)
    if topics.gripper_topic is not None:
        wanted.append((topics.gripper_topic, BOOL, topics.lines["gripper_topic"]))
    if topics.events_topic is not None and script is None:
        wanted.append((topics.events_topic, STRING, topics.lines["events_topic"]))
    for topic, msgtype, line in wanted:
        if present.get(topic) != msgtype:
            found = f"type {present[topic]}" if topic in present else _listing(present)
            raise BagError(topics.path, line, f"expected topic {topic} ({msgtype}) in {bag}, found {found}")
    names = {topic for topic, _, _ in wanted}
    return [c for c in reader.connections if c.topic in names]


def _listing(present: dict[str, str]) -> str:
    if not present:
        return "no topics"
    return "only " + ", ".join(f"{t} ({m})" for t, m in sorted(present.items()))


def _apply(replay: _Replay, topics: TopicMap, topic: str, t_s: float, msg: Any, bag: Path) -> None:
    replay.messages += 1
    if topic == topics.gripper_topic:
        closed = bool(msg.data)
        if not replay.gripper or replay.gripper[-1].closed != closed:
            replay.gripper.append(GripperChange(t_s, closed))
    elif topic == topics.events_topic:
        kind = str(msg.data).strip()
        if kind not in EVENTS:
            raise BagError(
                str(bag), 0, f"expected start, waypoint or stop on {topic} at t = {t_s:.3f} s, found {kind!r}"
            )
        replay.events.append(Event(t_s, kind))
    elif topic in topics.tf_topics:
        for transform in msg.transforms:
            pose = _pose(transform.transform.translation, transform.transform.rotation)
            if pose is None:
                replay.skipped += 1
                continue
            replay.tf.set(transform.header.frame_id, transform.child_frame_id, pose)
        for source in topics.sources:
            frame2world = replay.tf.lookup(source.frame, topics.world_frame) if source.frame else None
            if frame2world is not None:
                replay.updates.append((t_s, source.obj, frame2world @ source.object2frame))
    else:
        _apply_pose(replay, topics, topic, t_s, msg)


def _apply_pose(replay: _Replay, topics: TopicMap, topic: str, t_s: float, msg: Any) -> None:
    pose = _pose(msg.pose.position, msg.pose.orientation)
    frame = str(msg.header.frame_id).lstrip("/")
    parent2world = Pose.identity() if frame in ("", topics.world_frame) else replay.tf.lookup(frame, topics.world_frame)
    if pose is None or parent2world is None:
        replay.skipped += 1
        return
    for source in topics.sources:
        if source.topic == topic:
            replay.updates.append((t_s, source.obj, parent2world @ pose @ source.object2frame))


class _Vector(Protocol):
    """A ROS ``geometry_msgs`` vector or point."""

    x: float
    y: float
    z: float


class _Quaternion(_Vector, Protocol):
    """A ROS ``geometry_msgs/Quaternion``."""

    w: float


def _pose(position: _Vector, rotation: _Quaternion) -> Pose | None:
    values = [float(position.x), float(position.y), float(position.z)]
    values += [float(rotation.x), float(rotation.y), float(rotation.z), float(rotation.w)]
    checked = check_pose(values)
    return None if isinstance(checked, str) else checked


def _buttons(replay: _Replay, bag: Path, topics: TopicMap, script: EventScript | None) -> EventScript:
    gripper = tuple(replay.gripper)
    if script is not None:
        return EventScript(script.source, script.events, script.gripper or gripper, script.lines)
    source = f"{bag} {topics.events_topic}" if topics.events_topic else str(bag)
    lines = tuple(range(1, len(replay.events) + 1))
    check_events(replay.events, lines, source, VisionError, frames_between=False)
    return EventScript(source, tuple(replay.events), gripper, lines)


def _resample(
    updates: list[tuple[float, str, Pose]], rate_hz: float, duration_s: float
) -> list[tuple[float, dict[str, Pose]]]:
    step = 1.0 / rate_hz
    count = math.floor(duration_s * rate_hz + 1e-9) + 1
    if updates and updates[-1][0] > (count - 1) * step:
        count += 1
    frames: list[tuple[float, dict[str, Pose]]] = [(round(k * step, 9), {}) for k in range(count)]
    for t_s, obj, pose in updates:
        k = min(count - 1, math.ceil(t_s * rate_hz - 1e-9))
        frames[k][1][obj] = pose
    return frames
