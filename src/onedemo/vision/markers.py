"""The markers file ``markers.yaml``: which ArUco marker sits where on which object.

Each object of the cell (the header nodes of the log, docs/formats.md) carries zero or more markers. A marker's
``marker2object`` is its pose in the object's frame (the object frame's origin is the object's centre), so the
object's pose follows from a detected marker as ``object2camera = marker2camera @ inverse(marker2object)``. A tag
centred on the top face of a cube of side 0.05 m has ``marker2object = [0, 0, 0.025, 0, 0, 0, 1]``. The marker frame
is OpenCV's: origin at the centre of the black square, x to the right and y up as the tag is printed, z out of the
tag. Objects without markers must have a fixed ``pose`` in the world (spots, typically). docs/inputs.md documents
the format.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from onedemo.errors import VisionError
from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.scene.model import GRIPPER, Header, Node
from onedemo.scene.yamlfile import Fields, load_yaml_map, node_from

DICTIONARIES = (
    "DICT_4X4_50",
    "DICT_4X4_100",
    "DICT_4X4_250",
    "DICT_4X4_1000",
    "DICT_5X5_50",
    "DICT_5X5_100",
    "DICT_5X5_250",
    "DICT_5X5_1000",
    "DICT_6X6_50",
    "DICT_6X6_100",
    "DICT_6X6_250",
    "DICT_6X6_1000",
    "DICT_7X7_50",
    "DICT_7X7_100",
    "DICT_7X7_250",
    "DICT_7X7_1000",
    "DICT_ARUCO_ORIGINAL",
    "DICT_APRILTAG_16h5",
    "DICT_APRILTAG_25h9",
    "DICT_APRILTAG_36h10",
    "DICT_APRILTAG_36h11",
)
"""The predefined OpenCV dictionaries a markers file may name."""


@dataclass(frozen=True)
class Marker:
    """One ArUco marker fixed to an object.

    Attributes:
        marker_id: The marker's id in the dictionary.
        obj: The name of the object carrying it.
        length_m: Side of the black square in metres.
        marker2object: The marker's pose in the object's frame.
    """

    marker_id: int
    obj: str
    length_m: float
    marker2object: Pose


@dataclass(frozen=True)
class MarkerMap:
    """The contents of ``markers.yaml``.

    Attributes:
        dictionary: Name of the OpenCV predefined dictionary (``DICT_4X4_50``, …).
        header: The nodes of the cell, with the fixed poses of marker-less objects.
        markers: Marker id → marker.
    """

    dictionary: str
    header: Header
    markers: FrozenMap[int, Marker]


def load_markers(path: Path | str) -> MarkerMap:
    """Reads and validates ``markers.yaml``.

    Raises:
        VisionError: The file is unreadable, not YAML, or a field is missing, malformed or inconsistent.
    """
    path = Path(path)
    top = Fields(load_yaml_map(path, VisionError), path, VisionError)
    dictionary = top.string("dictionary", "DICT_4X4_50")
    if dictionary not in DICTIONARIES:
        raise top.fail("dictionary", f"expected one of {', '.join(DICTIONARIES)}, found {dictionary!r}")
    default_length = top.number("marker_length", 0.0) if top.has("marker_length") else None
    if default_length is not None and default_length <= 0:
        raise top.fail("marker_length", f"expected a positive number of metres, found {default_length}")
    nodes: list[Node] = []
    fixed: dict[str, Pose] = {}
    markers: dict[int, Marker] = {}
    for item in top.items("objects"):
        node = node_from(item, [n.name for n in nodes])
        nodes.append(node)
        if item.has("pose"):
            fixed[node.name] = item.pose("pose")
        found = _markers(item, node.name, default_length, markers)
        if not found and node.name not in fixed:
            raise item.fail("markers", f"expected markers or a fixed 'pose' for object {node.name!r}, found neither")
    grippers = [n.name for n in nodes if n.kind == GRIPPER]
    if len(grippers) != 1:
        raise top.fail("objects", f"expected exactly one object of class 'gripper', found {len(grippers)}")
    header = Header(top.number("table_z", 0.0), tuple(nodes), FrozenMap(fixed))
    return MarkerMap(dictionary, header, FrozenMap(markers))


def _markers(item: Fields, obj: str, default_length: float | None, taken: dict[int, Marker]) -> list[Marker]:
    if not item.has("markers"):
        return []
    out = []
    for entry in item.items("markers"):
        marker_id = entry.integer("id")
        if marker_id in taken:
            raise entry.fail("id", f"expected each marker id once, found {marker_id} on {taken[marker_id].obj!r} too")
        if entry.has("length") or default_length is None:
            length = entry.number("length", positive=True)
        else:
            length = default_length
        marker = Marker(marker_id, obj, length, entry.pose("marker2object", Pose.identity()))
        taken[marker_id] = marker
        out.append(marker)
    return out
