"""The topic map ``topics.yaml``: which topics and tf frames of a ROS 2 bag are which objects of the cell.

Each object of the log header (docs/formats.md) names its pose source: a tf child ``frame`` (from
``tf2_msgs/msg/TFMessage`` on the ``tf_topics``) or a ``topic`` of ``geometry_msgs/msg/PoseStamped``, or else a fixed
``pose`` in the world (static nodes such as spots). ``object2frame`` is the object's pose in the tracked frame
(default identity), so ``object2world = frame2world @ object2frame``. The gripper state comes from a
``std_msgs/msg/Bool`` topic, the buttons from a ``std_msgs/msg/String`` topic carrying ``start``, ``waypoint`` or
``stop`` (either may instead come from an events file). docs/inputs.md documents the format.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from onedemo.errors import InputError
from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.scene.model import GRIPPER, Header, Node
from onedemo.scene.yamlfile import Fields, load_yaml_map, node_from

POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
BOOL = "std_msgs/msg/Bool"
STRING = "std_msgs/msg/String"


class BagError(InputError):
    """A ROS 2 bag or its topic map is missing, unreadable, malformed or lacks a mapped topic."""


@dataclass(frozen=True)
class Source:
    """Where one object's pose comes from: a tf ``frame`` or a PoseStamped ``topic``, and the offset."""

    obj: str
    frame: str | None
    topic: str | None
    object2frame: Pose
    line: int


@dataclass(frozen=True)
class TopicMap:
    """The contents of ``topics.yaml``.

    Attributes:
        path: The file, for messages.
        header: The nodes of the cell, with fixed poses.
        sources: Pose source of every object that has one.
        world_frame: The tf frame that is the world.
        tf_topics: Topics carrying tf2_msgs/msg/TFMessage.
        gripper_topic: The std_msgs/msg/Bool gripper-state topic, if any.
        events_topic: The std_msgs/msg/String button topic, if any.
        rate_hz: Frames per second of the written log.
        lines: Line of each top-level key, for messages.
    """

    path: str
    header: Header
    sources: tuple[Source, ...]
    world_frame: str
    tf_topics: tuple[str, ...]
    gripper_topic: str | None
    events_topic: str | None
    rate_hz: float
    lines: FrozenMap[str, int]


def load_topic_map(path: Path | str) -> TopicMap:
    """Reads and validates ``topics.yaml``.

    Raises:
        BagError: The file is unreadable, not YAML, or a field is missing or malformed.
    """
    path = Path(path)
    top = Fields(load_yaml_map(path, BagError), path, BagError)
    nodes: list[Node] = []
    fixed: dict[str, Pose] = {}
    sources: list[Source] = []
    for item in top.items("objects"):
        node = node_from(item, [n.name for n in nodes])
        nodes.append(node)
        if item.has("pose"):
            fixed[node.name] = item.pose("pose")
        source = _source(item, node.name)
        if source is not None:
            sources.append(source)
        elif node.name not in fixed:
            raise item.fail(
                "frame", f"expected a tf 'frame', a PoseStamped 'topic' or a fixed 'pose' for {node.name!r}"
            )
    if sum(1 for n in nodes if n.kind == GRIPPER) != 1:
        raise top.fail("objects", "expected exactly one object of class 'gripper'")
    tf_topics = top.mapping.get("tf_topics", ["/tf", "/tf_static"])
    if not isinstance(tf_topics, list) or not all(isinstance(t, str) and t for t in tf_topics):
        raise top.fail("tf_topics", f"expected a list of topic names, found {tf_topics!r}")
    optional = {key: top.string(key) if top.has(key) else None for key in ("gripper_topic", "events_topic")}
    return TopicMap(
        str(path),
        Header(top.number("table_z", 0.0), tuple(nodes), FrozenMap(fixed)),
        tuple(sources),
        top.string("world_frame", "world"),
        tuple(tf_topics),
        optional["gripper_topic"],
        optional["events_topic"],
        top.number("rate_hz", 30.0, positive=True),
        FrozenMap(dict(top.mapping.key_lines)),
    )


def _source(item: Fields, name: str) -> Source | None:
    frame = item.string("frame") if item.has("frame") else None
    topic = item.string("topic") if item.has("topic") else None
    if frame is not None and topic is not None:
        raise item.fail("topic", f"expected either 'frame' or 'topic' for {name!r}, found both")
    if frame is None and topic is None:
        return None
    key = "frame" if frame is not None else "topic"
    return Source(name, frame, topic, item.pose("object2frame", Pose.identity()), item.line(key))
