"""Scene files: one header and one frame in a single JSON object (docs/formats.md).

:func:`scene_from_value` checks a parsed scene document and :func:`format_scene` writes one; reading a scene
from a path, which may also be a demonstration log, is :func:`onedemo.demo.log.read_scene`, above the log's
format. :func:`scene_network` grounds a scene
with the very update function that grounds demonstrations, starting from the empty network, so init and
goal states of planning problems mean exactly what they mean in a demonstration.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from onedemo.errors import LogError
from onedemo.jsonfile import (
    JsonObject,
    dumps,
    is_number,
    write_atomic,
)
from onedemo.scene.codec import SCENE_FORMAT, frame_json, header_json, parse_frame, parse_header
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


def scene_json(scene: Scene) -> JsonObject:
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
