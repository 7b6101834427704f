"""The JSON format of demonstration logs and scene files: header, frames and button events.

A log is JSON Lines: a header naming the nodes, then frames (observed poses and the gripper state) and the
events ``start``, ``waypoint`` and ``stop`` in time order; a scene file is one header and one frame in a
single object (``docs/formats.md``). This module owns that format for every reader and writer: it validates
each part once, at the boundary — the header (format, version, unique names, exactly one gripper, sizes),
each frame (known objects, poses of 7 finite numbers with a unit quaternion, a boolean gripper state) and
the structure of the events (:func:`check_events`: no stop without start, no start inside a segment, no
waypoint outside one, no segment without frames, none left open) — and raises an
:class:`~onedemo.errors.InputError` naming file, line and field. :func:`header_json` and :func:`frame_json`
are the inverse, giving deterministic JSON objects.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from onedemo.errors import InputError, LogError
from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose, check_pose
from onedemo.jsonfile import is_number, parse_json_line, read_text
from onedemo.scene.model import GRIPPER, Header, Node, Observation

DEMO_FORMAT = "onedemo-demo"
SCENE_FORMAT = "onedemo-scene"
EVENTS = ("start", "waypoint", "stop")
EventKind = Literal["start", "waypoint", "stop"]


@dataclass(frozen=True)
class Event:
    """A button press: ``start``, ``waypoint`` or ``stop`` at ``t_s``."""

    t_s: float
    kind: EventKind


Record = Observation | Event


def read_records(path: Path | str) -> tuple[Header, tuple[Record, ...], tuple[int, ...], str]:
    """Reads and validates a demonstration log: its header, records, the file line of each record and its SHA-256.

    Args:
        path: The ``.jsonl`` file.

    Returns:
        The header, the frames and events in file order, the 1-based line of each, and the hex SHA-256 of the
        file's bytes (computed from the bytes read, so it is the hash of exactly what was parsed).

    Raises:
        LogError: The file is unreadable or malformed; the message names line and field.
    """
    path = Path(path)
    text = read_text(path, LogError)
    rows = [(n, line) for n, line in enumerate(text.splitlines(), start=1) if line.strip()]
    if not rows:
        raise LogError(str(path), 1, "expected a header line, found an empty file")
    first_line, first = rows[0]
    header = parse_header(parse_json_line(first, path, first_line, LogError), path, first_line, (DEMO_FORMAT,))
    records: list[Record] = []
    lines: list[int] = []
    closed = False
    last_t = -float("inf")
    for n, line in rows[1:]:
        record = parse_record(parse_json_line(line, path, n, LogError), path, n, header, closed)
        if record.t_s < last_t:
            raise LogError(str(path), n, f"field 't': t went backwards, expected at least {last_t}, found {record.t_s}")
        last_t = record.t_s
        if isinstance(record, Observation):
            closed = record.gripper_closed
        records.append(record)
        lines.append(n)
    check_events(records, lines, str(path))
    return header, tuple(records), tuple(lines), hashlib.sha256(text.encode("utf-8")).hexdigest()


def parse_header(value: dict[str, Any], path: Path, line: int, formats: Sequence[str]) -> Header:
    """Validates a header object (of a log or a scene file)."""
    where = (str(path), line)
    if value.get("format") not in formats:
        expected = " or ".join(repr(f) for f in formats)
        raise LogError(*where, f"field 'format': expected {expected}, found {value.get('format')!r}")
    if value.get("version") != 1:
        raise LogError(*where, f"field 'version': expected 1, found {value.get('version')!r}")
    table_z = value.get("table_z", 0.0)
    if not is_number(table_z):
        raise LogError(*where, f"field 'table_z': expected a number, found {table_z!r}")
    objects = value.get("objects")
    if not isinstance(objects, list) or not objects:
        raise LogError(*where, f"field 'objects': expected a non-empty list, found {_brief(objects)}")
    nodes: list[Node] = []
    fixed: dict[str, Pose] = {}
    for i, item in enumerate(objects):
        node, pose = _parse_object(item, i, where)
        if any(n.name == node.name for n in nodes):
            raise LogError(*where, f"field 'objects[{i}].name': expected a unique name, found {node.name!r} twice")
        nodes.append(node)
        if pose is not None:
            fixed[node.name] = pose
    grippers = [n.name for n in nodes if n.kind == GRIPPER]
    if len(grippers) != 1:
        raise LogError(*where, f"field 'objects': expected exactly one gripper, found {len(grippers)}")
    robot = value.get("robot", {})
    meta = value.get("meta", {})
    if not isinstance(robot, dict) or not isinstance(meta, dict):
        raise LogError(*where, "fields 'robot' and 'meta': expected JSON objects")
    return Header(float(table_z), tuple(nodes), FrozenMap(fixed), FrozenMap(robot), FrozenMap(meta))


def _parse_object(item: object, i: int, where: tuple[str, int]) -> tuple[Node, Pose | None]:
    field = f"objects[{i}]"
    if not isinstance(item, dict):
        raise LogError(*where, f"field '{field}': expected an object, found {_brief(item)}")
    name = item.get("name")
    if not isinstance(name, str) or not name:
        raise LogError(*where, f"field '{field}.name': expected a non-empty string, found {_brief(name)}")
    cls = item.get("class")
    if not isinstance(cls, str) or not cls:
        raise LogError(*where, f"field '{field}.class': expected a non-empty string, found {_brief(cls)}")
    size = item.get("size")
    if cls == GRIPPER and size is None:
        size = [0.0, 0.0, 0.0]
    if not (isinstance(size, list) and len(size) == 3 and all(is_number(v) and v >= 0 for v in size)):
        raise LogError(*where, f"field '{field}.size': expected 3 non-negative numbers, found {_brief(size)}")
    pose = None
    if "pose" in item:
        checked = check_pose(item["pose"])
        if isinstance(checked, str):
            raise LogError(*where, f"field '{field}.pose': {checked}")
        pose = checked
    sx, sy, sz = (float(v) for v in size)
    return Node(name, cls, (sx, sy, sz)), pose


def parse_record(value: dict[str, Any], path: Path, line: int, header: Header, closed: bool) -> Record:
    """Validates one line after the header: an event, or a frame (``closed`` is the gripper state so far)."""
    where = (str(path), line)
    t = value.get("t")
    if not isinstance(t, int | float) or not is_number(t):
        raise LogError(*where, f"field 't': expected a finite number of seconds, found {_brief(t)}")
    if "event" in value:
        kind = value["event"]
        if kind not in EVENTS:
            raise LogError(*where, f"field 'event': expected one of start, waypoint, stop, found {_brief(kind)}")
        return Event(float(t), kind)
    return parse_frame(value, path, line, header, closed, float(t))


def parse_frame(value: dict[str, Any], path: Path, line: int, header: Header, closed: bool, t_s: float) -> Observation:
    """Validates the ``poses`` and ``gripper_closed`` fields of a frame or scene."""
    where = (str(path), line)
    poses = value.get("poses")
    if not isinstance(poses, dict):
        raise LogError(*where, f"field 'poses': expected an object of name -> pose, found {_brief(poses)}")
    known = {n.name for n in header.nodes}
    checked: dict[str, Pose] = {}
    for name in sorted(poses):
        if name not in known:
            raise LogError(*where, f"field 'poses': expected an object of the header, found unknown {name!r}")
        pose = check_pose(poses[name])
        if isinstance(pose, str):
            raise LogError(*where, f"field 'poses.{name}': {pose}")
        checked[name] = pose
    gripper_closed = value.get("gripper_closed", closed)
    if not isinstance(gripper_closed, bool):
        raise LogError(*where, f"field 'gripper_closed': expected true or false, found {_brief(gripper_closed)}")
    return Observation(t_s, FrozenMap(checked), gripper_closed)


def check_events(
    records: Sequence[Record],
    lines: Sequence[int],
    source: str,
    error: type[InputError] = LogError,
    frames_between: bool = True,
) -> None:
    """Checks the start/stop structure of a log's records, or of button presses alone.

    Starts and stops alternate, a waypoint falls inside a segment, every segment is closed and, when
    ``frames_between``, holds at least one frame.

    Args:
        records: Frames and events in time order (frames may be absent).
        lines: The file line of each record, for messages.
        source: The file, for messages.
        error: The error to raise.
        frames_between: Whether a segment must hold a frame.

    Raises:
        InputError: Of class ``error``, naming the offending event's line.
    """
    open_line = 0
    frames = 0
    for record, line in zip(records, lines, strict=True):
        if isinstance(record, Observation):
            frames += 1
            continue
        if record.kind == "start":
            if open_line:
                raise error(source, line, f"field 'event': start inside the segment started at line {open_line}")
            open_line, frames = line, 0
        elif record.kind == "stop":
            if not open_line:
                raise error(source, line, "field 'event': stop without start")
            if frames_between and frames == 0:
                raise error(source, line, f"field 'event': the segment started at line {open_line} has no frames")
            open_line = 0
        elif not open_line:
            raise error(source, line, "field 'event': waypoint outside a segment")
    if open_line:
        raise error(source, open_line, "field 'event': expected a stop for this start, found the end of the file")


def event_json(event: Event) -> dict[str, Any]:
    """An event as a JSON object."""
    return {"event": event.kind, "t": event.t_s}


def header_json(header: Header, fmt: str) -> dict[str, Any]:
    """The header as a JSON object."""
    objects: list[dict[str, Any]] = []
    for node in header.nodes:
        item: dict[str, Any] = {"name": node.name, "class": node.cls}
        if node.cls != GRIPPER:
            item["size"] = list(node.size_m)
        if node.name in header.fixed_poses:
            item["pose"] = header.fixed_poses[node.name].to_list()
        objects.append(item)
    out: dict[str, Any] = {"format": fmt, "version": 1, "table_z": header.table_z, "objects": objects}
    if header.robot:
        out["robot"] = dict(header.robot)
    if header.meta:
        out["meta"] = dict(header.meta)
    return out


def frame_json(frame: Observation) -> dict[str, Any]:
    """A frame as a JSON object."""
    poses = {name: frame.poses[name].to_list() for name in sorted(frame.poses)}
    return {"t": frame.t_s, "poses": poses, "gripper_closed": frame.gripper_closed}


def _brief(value: object) -> str:
    text = json.dumps(value) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 50 else text[:47] + "..."
