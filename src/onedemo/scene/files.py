"""Scene files: one header and one frame in a single JSON object (docs/formats.md).

Wherever a scene is expected a demonstration log is accepted too; its scene is the state after its last
frame (each node at its last observed pose, the last gripper state). :func:`scene_network` grounds a scene
with the very update function that grounds demonstrations, starting from the empty network, so init and
goal states of planning problems mean exactly what they mean in a demonstration.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from onedemo.errors import LogError
from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.jsonfile import (
    FILE_MAX_BYTES,
    LOG_MAX_BYTES,
    check_input_file,
    dumps,
    is_number,
    loads_checked,
    read_text,
    write_atomic,
)
from onedemo.scene.codec import (
    DEMO_FORMAT,
    SCENE_FORMAT,
    frame_json,
    header_json,
    parse_frame,
    parse_header,
    read_records,
)
from onedemo.scene.model import Header, Observation
from onedemo.scene.network import SemanticNetwork
from onedemo.scene.predicates import PredicateSet
from onedemo.scene.update import initial_network, update


@dataclass(frozen=True)
class Scene:
    """A cell at one instant: its nodes and what is observed of them."""

    source: str
    header: Header
    observation: Observation


def read_scene(path: Path | str) -> Scene:
    """Reads a scene file, or the final state of a demonstration log.

    Raises:
        LogError: The file is unreadable or malformed.
    """
    path = Path(path)
    check_input_file(path, LogError, LOG_MAX_BYTES)
    with path.open("rb") as handle:
        head = handle.read(4096).decode("utf-8", errors="replace")
    first = head.lstrip("\ufeff \t\r\n").split("\n", 1)[0]
    if DEMO_FORMAT not in first:  # not a log's header line: the file must be one scene document
        return scene_from_value(loads_checked(read_text(path, LogError, FILE_MAX_BYTES), path, LogError), path)
    header, records, _, _ = read_records(path)
    poses: dict[str, Pose] = {}
    closed, t = False, 0.0
    for frame in records:
        if isinstance(frame, Observation):
            poses.update(frame.poses)
            closed, t = frame.gripper_closed, frame.t_s
    return Scene(str(path), header, Observation(t, FrozenMap(poses), closed))


def scene_from_value(value: object, path: Path) -> Scene:
    """A scene from one parsed scene document, checked field by field; messages name ``path``.

    Raises:
        LogError: The value is not a scene.
    """
    if not isinstance(value, dict):
        raise LogError(str(path), 1, f"expected a scene as one JSON object, found {type(value).__name__}")
    header = parse_header(value, path, 1, (SCENE_FORMAT,))
    t = value.get("t", 0.0)
    if not is_number(t):
        raise LogError(str(path), 1, f"field 't': expected a number, found {t!r}")
    return Scene(str(path), header, parse_frame(value, path, 1, header, False, float(t)))


def scene_json(scene: Scene) -> dict[str, Any]:
    """The JSON value of a scene file: its header fields and its one frame."""
    value = header_json(scene.header, SCENE_FORMAT)
    value.update(frame_json(scene.observation))
    return value


def format_scene(scene: Scene) -> str:
    """Deterministic JSON text of a scene file."""
    return dumps(scene_json(scene))


def write_scene(path: Path | str, scene: Scene) -> None:
    """Writes a scene file atomically."""
    write_atomic(Path(path), format_scene(scene))


def scene_network(scene: Scene, predicates: PredicateSet | None = None) -> SemanticNetwork:
    """Grounds a scene: h applied once to the empty network (enter thresholds only)."""
    return update(initial_network(scene.header), scene.observation, scene.header, predicates)
