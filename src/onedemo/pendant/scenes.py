"""The scenes a session starts from, receives and compares.

:func:`read_start_scene` is the cell a session opens: a scene file or log (``--scene``), or the built-in cell of
``onedemo demo`` (the paper's Fig. 6 layout). :func:`scene_from_json` reads a scene from a request body with the
scene file's own parsers, so it is checked field by field as ``onedemo plan --init`` checks a file.
:func:`same_state` says whether two scenes of one cell agree to within a tolerance (a plan made from one still
fits the other).
"""

from __future__ import annotations

from pathlib import Path

from onedemo.errors import LogError
from onedemo.frozen import FrozenMap
from onedemo.jsonfile import is_number
from onedemo.scene.cells import paper_cell
from onedemo.scene.codec import SCENE_FORMAT, parse_frame, parse_header
from onedemo.scene.files import Scene, read_scene
from onedemo.scene.model import Observation


def read_start_scene(path: Path | None) -> Scene:
    """The scene a session starts from: ``path`` (a scene file or a log), or the built-in cell of ``onedemo demo``.

    Raises:
        LogError: The file is unreadable or malformed.
    """
    if path is not None:
        return read_scene(path)
    header, poses = paper_cell()
    seen = {n: p for n, p in poses.items() if n not in header.fixed_poses}
    return Scene("<built-in cell>", header, Observation(0.0, FrozenMap(seen), False))


def scene_from_json(value: object, source: str = "request body") -> Scene:
    """A scene from the JSON of a request body, checked as a scene file is.

    Raises:
        LogError: The document is not a scene.
    """
    path = Path(source)
    if not isinstance(value, dict):
        raise LogError(source, 1, f"expected a scene as one JSON object, found {type(value).__name__}")
    header = parse_header(value, path, 1, (SCENE_FORMAT,))
    t = value.get("t", 0.0)
    if not is_number(t):
        raise LogError(source, 1, f"field 't': expected a number, found {t!r}")
    return Scene(source, header, parse_frame(value, path, 1, header, False, float(t)))


def same_state(a: Scene, b: Scene, tolerance_m: float = 0.002) -> bool:
    """Whether two scenes of one cell agree: every pose within ``tolerance_m``, the same gripper state."""
    if a.observation.gripper_closed != b.observation.gripper_closed:
        return False
    pa, pb = a.observation.poses, b.observation.poses
    return set(pa) == set(pb) and all(pa[n].distance_to(pb[n]) <= tolerance_m for n in pa)
