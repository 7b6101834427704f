"""The JSON format of a cell's header and of one frame, shared by scene files and demonstration logs.

A header names the nodes (``docs/formats.md``); a frame gives observed poses and the gripper state. A scene
file is one header and one frame in a single object; a demonstration log (:mod:`onedemo.demo.log_codec`) is a
header line and then frames and events. This module validates each part once, at the boundary — the header
(format, version, unique names, exactly one gripper, sizes) and each frame (known objects, poses of 7 finite
numbers with a unit quaternion, a boolean gripper state) — and raises a :class:`~onedemo.errors.LogError`
naming file, line and field. :func:`header_json` and :func:`frame_json` are the inverse, giving deterministic
JSON objects.

A frame's poses are checked on a fast path first: a list of 7 floats whose position lies within bounds and
whose quaternion has a norm within the tolerance is the :class:`~onedemo.geometry.Pose` that
:func:`onedemo.geometry.check_pose` would give, computed in plain floats (the same operations, in the same
order, as :meth:`Pose.from_list`). Anything else takes :func:`~onedemo.geometry.check_pose` itself, which
accepts or refuses it with its message. A pose met again (a still object, frame after frame) is validated once
and kept as the very same object, which lets the update of the network skip what did not move.
"""

from __future__ import annotations

import json
import marshal
import math
from collections.abc import Container, Mapping, Sequence
from pathlib import Path

from onedemo.errors import LogError
from onedemo.frozen import FrozenMap
from onedemo.geometry import MAX_COORDINATE_M, QUATERNION_TOLERANCE, Pose, check_pose
from onedemo.jsonfile import JsonObject, is_number
from onedemo.scene.model import GRIPPER, Header, Node, Observation

SCENE_FORMAT = "onedemo-scene"
POSES_REMEMBERED = 4096
"""How many distinct poses a reader remembers (a still object is validated once, not in every frame)."""


def parse_header(value: Mapping[str, object], path: Path, line: int, formats: Sequence[str]) -> Header:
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
        raise LogError(*where, f"field 'objects': expected a non-empty list, found {brief(objects)}")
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
        raise LogError(*where, f"field '{field}': expected an object, found {brief(item)}")
    name = item.get("name")
    if not isinstance(name, str) or not name:
        raise LogError(*where, f"field '{field}.name': expected a non-empty string, found {brief(name)}")
    cls = item.get("class")
    if not isinstance(cls, str) or not cls:
        raise LogError(*where, f"field '{field}.class': expected a non-empty string, found {brief(cls)}")
    size = item.get("size")
    if cls == GRIPPER and size is None:
        size = [0.0, 0.0, 0.0]
    if not (isinstance(size, list) and len(size) == 3 and all(is_number(v) and v >= 0 for v in size)):
        raise LogError(*where, f"field '{field}.size': expected 3 non-negative numbers, found {brief(size)}")
    pose = None
    if "pose" in item:
        checked = check_pose(item["pose"])
        if isinstance(checked, str):
            raise LogError(*where, f"field '{field}.pose': {checked}")
        pose = checked
    sx, sy, sz = (float(v) for v in size)
    return Node(name, cls, (sx, sy, sz)), pose


def parse_frame(
    value: Mapping[str, object],
    path: Path,
    line: int,
    header: Header,
    closed: bool,
    t_s: float,
    known: Container[str] | None = None,
    seen: dict[bytes, Pose] | None = None,
) -> Observation:
    """Validates the ``poses`` and ``gripper_closed`` fields of a frame or scene.

    Args:
        value: The JSON object.
        path: The file, for messages.
        line: The line, for messages.
        header: The header the frame belongs to.
        closed: The gripper state so far (the default of ``gripper_closed``).
        t_s: The frame's time.
        known: The header's node names, when the caller has them at hand.
        seen: Poses validated before, by the exact JSON values they came from (type and bits, as
            :func:`marshal.dumps` writes them): a pose given again is the same :class:`Pose` object, not
            validated again. Bounded to :data:`POSES_REMEMBERED` entries.

    Returns:
        The observation.
    """
    where = (str(path), line)
    poses = value.get("poses")
    if not isinstance(poses, dict):
        raise LogError(*where, f"field 'poses': expected an object of name -> pose, found {brief(poses)}")
    if known is None:
        known = {n.name for n in header.nodes}
    checked: dict[str, Pose] = {}
    for name in sorted(poses):
        if name not in known:
            raise LogError(*where, f"field 'poses': expected an object of the header, found unknown {name!r}")
        checked[name] = _checked_pose(poses[name], seen, where, name)
    gripper_closed = value.get("gripper_closed", closed)
    if not isinstance(gripper_closed, bool):
        raise LogError(*where, f"field 'gripper_closed': expected true or false, found {brief(gripper_closed)}")
    return Observation(t_s, FrozenMap(checked), gripper_closed)


def header_json(header: Header, fmt: str) -> JsonObject:
    """The header as a JSON object."""
    objects: list[JsonObject] = []
    for node in header.nodes:
        item: JsonObject = {"name": node.name, "class": node.cls}
        if node.cls != GRIPPER:
            item["size"] = list(node.size_m)
        if node.name in header.fixed_poses:
            item["pose"] = header.fixed_poses[node.name].to_list()
        objects.append(item)
    out: JsonObject = {"format": fmt, "version": 1, "table_z": header.table_z, "objects": objects}
    if header.robot:
        out["robot"] = dict(header.robot)
    if header.meta:
        out["meta"] = dict(header.meta)
    return out


def frame_json(frame: Observation) -> JsonObject:
    """A frame as a JSON object."""
    poses = {name: frame.poses[name].to_list() for name in sorted(frame.poses)}
    return {"t": frame.t_s, "poses": poses, "gripper_closed": frame.gripper_closed}


def _checked_pose(raw: object, seen: dict[bytes, Pose] | None, where: tuple[str, int], name: str) -> Pose:
    """The pose of ``raw``: remembered in ``seen``, else from :func:`pose_of_floats`, else :func:`check_pose`."""
    key = marshal.dumps(raw) if seen is not None and type(raw) is list else b""
    pose = seen.get(key) if seen is not None and key else None
    if pose is not None:
        return pose
    pose = pose_of_floats(raw)
    if pose is None:
        checked = check_pose(raw)
        if isinstance(checked, str):
            raise LogError(*where, f"field 'poses.{name}': {checked}")
        pose = checked
    if seen is not None and key:
        if len(seen) >= POSES_REMEMBERED:
            seen.clear()
        seen[key] = pose
    return pose


def pose_of_floats(raw: object) -> Pose | None:
    """The pose :func:`check_pose` accepts ``raw`` as, when ``raw`` is 7 floats it accepts; else ``None``.

    The fast path of every frame: plain float arithmetic, in the order of :func:`check_pose` (the norm) and
    :meth:`Pose.from_list` (the division by it and one canonical sign), so the pose is the same to the bit.
    ``None`` leaves the value to :func:`check_pose`: an integer, a bool, a non-finite number, a position out
    of bounds or a quaternion off the unit sphere.
    """
    if type(raw) is not list or len(raw) != 7:
        return None
    x, y, z, qx, qy, qz, qw = raw
    if not (type(x) is type(y) is type(z) is type(qx) is type(qy) is type(qz) is type(qw) is float):
        return None
    if not (-MAX_COORDINATE_M <= x <= MAX_COORDINATE_M and -MAX_COORDINATE_M <= y <= MAX_COORDINATE_M):
        return None
    if not -MAX_COORDINATE_M <= z <= MAX_COORDINATE_M:
        return None
    norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if not abs(norm - 1.0) <= QUATERNION_TOLERANCE:  # false for a NaN or an infinite component too
        return None
    qx, qy, qz, qw = qx / norm, qy / norm, qz / norm, qw / norm
    if qw < 0 or (qw == 0 and next(v for v in (qx, qy, qz) if v != 0) < 0):
        qx, qy, qz, qw = -qx, -qy, -qz, -qw
    return Pose((x, y, z), (qx, qy, qz, qw))


def brief(value: object) -> str:
    """A value as a message shows it: JSON (a string quoted), cut to 50 characters."""
    text = json.dumps(value) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 50 else text[:47] + "..."
