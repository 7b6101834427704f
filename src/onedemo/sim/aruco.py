"""ArUco-tagged objects in the physics cell: the tag layout, its textures, its MJCF plates and its markers file.

With :attr:`onedemo.sim.mjcf.CellConfig.aruco` set, every object of the cell carries printed ArUco tags the way the
paper's cubes do (section 4: a 1280x720 camera locates the parts through ArUco tags). A tag is a thin visual-only
plate (a box of ``thickness_m``, no contacts, no mass) glued onto a face of the object's box, protruding by its
thickness so it never z-fights with the face. The plate's outer face shows a PNG texture generated at model-build
time with ``cv2.aruco.generateImageMarker``: the tag with its black border and a white quiet zone of one cell.
MuJoCo maps a 2D texture onto the ``+z`` face of a box with the image's top row towards ``+y`` and its left column
towards ``-x``, i.e. exactly in the ArUco marker frame (x right, y up, z out of the tag), so a plate placed at
``marker2object`` shows the tag at ``marker2object`` with no further flip.

Ids are deterministic: ``0`` for the gripper's tag (on a bracket on the wrist, facing the tool's ``+x``), then
``1, 2, …`` for the objects in header order and, within an object, for its faces in :attr:`ArucoConfig.faces`
order (a cylinder is tagged on its top only). :func:`tag_placements` lists them; the same list builds the plates
(:func:`add_tag_plates`), the textures (:func:`tag_assets`), the in-memory :class:`~onedemo.vision.markers.MarkerMap`
(:func:`marker_map`) and the text of ``markers.yaml`` (:func:`format_markers`), so the file always matches the
rendered cell. :func:`add_camera` adds the fixed camera that looks at the tags, placed as
:mod:`onedemo.sim.aruco_camera` describes (which also derives its calibration).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import cv2
import numpy as np
import yaml

from onedemo.frozen import FrozenMap
from onedemo.geometry import FloatArray, Pose
from onedemo.scene.model import GRIPPER, OBJECT, SPOT, Header, Node
from onedemo.vision.detect import aruco_dictionary
from onedemo.vision.markers import DICTIONARIES, Marker, MarkerMap

GRIPPER_TAG_ID = 0
RIM_M = 0.001
"""Coloured rim left between a plate and the edge of its face."""

_FACE_AXES: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "+z": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    "+x": ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    "-x": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
    "+y": ((-1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "-y": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
}
"""The tag's x and y axes in the object frame for each face (z, out of the face, is x × y); y points up on sides."""


@dataclass(frozen=True)
class ArucoConfig:
    """Tags on the objects and the fixed camera that sees them.

    Attributes:
        dictionary: OpenCV predefined dictionary of the tags.
        marker_length_m: Side of a tag's black square (shrunk on faces too small for it).
        faces: The faces of each box that carry a tag: ``+z`` (top), ``+x``, ``-x``, ``+y``, ``-y``.
        thickness_m: Thickness of a tag plate (how far it stands out of the face).
        pixels_per_cell: Texture resolution: pixels per tag cell.
        camera: Name of the MJCF camera.
        width: Image width in pixels.
        height: Image height in pixels.
        fovy_deg: Vertical field of view of the camera (MuJoCo's ``fovy``).
        distance_m: Distance from the camera to its target.
        elevation_deg: Angle of the line of sight below the horizontal.
        azimuth_deg: Direction from the target to the camera, about world z from ``+x``.
        target_height_m: Height above the table of the point the camera looks at (over the table's centre).
        samples: Multisampling of the offscreen buffer (``0``: none; it does not change the detected poses and
            costs twice the time with a software OpenGL).
    """

    dictionary: str = "DICT_4X4_50"
    marker_length_m: float = 0.036
    faces: tuple[str, ...] = ("+z", "+x", "-x", "+y", "-y")
    thickness_m: float = 0.0005
    pixels_per_cell: int = 32
    camera: str = "aruco"
    width: int = 1280
    height: int = 720
    fovy_deg: float = 35.0
    distance_m: float = 0.56
    elevation_deg: float = 45.0
    azimuth_deg: float = 0.0
    target_height_m: float = 0.1
    samples: int = 0

    def __post_init__(self) -> None:
        if self.dictionary not in DICTIONARIES:
            raise ValueError(f"expected one of {', '.join(DICTIONARIES)}, got {self.dictionary!r}")
        unknown = [face for face in self.faces if face not in _FACE_AXES]
        if unknown:
            raise ValueError(f"expected faces among {', '.join(_FACE_AXES)}, got {unknown}")


@dataclass(frozen=True)
class TagPlacement:
    """One tag: its id, the node carrying it, the side of its black square and its pose on the node."""

    marker_id: int
    obj: str
    length_m: float
    marker2object: Pose


def tag_placements(header: Header, config: ArucoConfig) -> list[TagPlacement]:
    """Every tag of the cell, by id (the gripper's first).

    Raises:
        ValueError: The dictionary has too few ids for the cell's tags.
    """
    cells = _cells(config.dictionary)
    out = [TagPlacement(GRIPPER_TAG_ID, header.gripper.name, config.marker_length_m, gripper_tag_pose(config))]
    for node in (n for n in header.nodes if n.kind == OBJECT):
        for face in _faces_of(node, config):
            length, pose = _face_tag(node, face, config, cells)
            out.append(TagPlacement(len(out), node.name, length, pose))
    size = aruco_dictionary(config.dictionary).bytesList.shape[0]
    if len(out) > size:
        raise ValueError(f"expected at most {size} tags for {config.dictionary}, the cell needs {len(out)}")
    return out


def gripper_tag_pose(config: ArucoConfig) -> Pose:
    """The gripper tag's pose in the TCP frame: upright on the wrist, 0.13 m above the TCP, facing the tool's +x."""
    return _pose_from_axes((0.0265 + config.thickness_m, 0.0, -0.13), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0))


def plate_side_m(length_m: float, dictionary: str) -> float:
    """Side of the plate of a tag: the black square plus a one-cell white quiet zone on each side."""
    cells = _cells(dictionary)
    return length_m * (cells + 2) / cells


def texture_name(marker_id: int) -> str:
    """The MJCF texture and material name of a tag."""
    return f"aruco_{marker_id}"


def tag_png(dictionary: str, marker_id: int, pixels_per_cell: int) -> bytes:
    """The PNG of a tag with its one-cell quiet zone, RGB (MuJoCo's texture loader wants colour)."""
    d = aruco_dictionary(dictionary)
    cells = d.markerSize + 2
    tag = cv2.aruco.generateImageMarker(d, marker_id, cells * pixels_per_cell, borderBits=1)
    pad = pixels_per_cell
    padded = cv2.copyMakeBorder(tag, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=255)
    ok, encoded = cv2.imencode(".png", cv2.cvtColor(padded, cv2.COLOR_GRAY2BGR))
    if not ok:
        raise RuntimeError(f"could not encode the texture of tag {marker_id}")
    return bytes(encoded.tobytes())


def tag_assets(header: Header, config: ArucoConfig) -> dict[str, bytes]:
    """The texture files of every tag, by the file name the MJCF refers to."""
    return {
        f"{texture_name(t.marker_id)}.png": tag_png(config.dictionary, t.marker_id, config.pixels_per_cell)
        for t in tag_placements(header, config)
    }


def add_tag_assets(asset: ET.Element, header: Header, config: ArucoConfig) -> None:
    """Declares a texture and a matte material per tag in the MJCF ``<asset>`` element."""
    for tag in tag_placements(header, config):
        name = texture_name(tag.marker_id)
        ET.SubElement(asset, "texture", name=name, type="2d", file=f"{name}.png")
        ET.SubElement(asset, "material", name=name, texture=name, specular="0", shininess="0", reflectance="0")


def add_tag_plates(body: ET.Element, node_name: str, header: Header, config: ArucoConfig) -> None:
    """Adds the plates of the tags of node ``node_name`` to its MJCF body (visual only: no contact, no mass)."""
    for tag in (t for t in tag_placements(header, config) if t.obj == node_name):
        half = plate_side_m(tag.length_m, config.dictionary) / 2
        centre = tag.marker2object @ Pose((0.0, 0.0, -config.thickness_m / 2))
        x, y, z, w = centre.quaternion
        ET.SubElement(
            body,
            "geom",
            name=f"{texture_name(tag.marker_id)}_plate",
            type="box",
            size=_vec((half, half, config.thickness_m / 2)),
            pos=_vec(centre.position),
            quat=_vec((w, x, y, z)),
            material=texture_name(tag.marker_id),
            contype="0",
            conaffinity="0",
            mass="0",
            group="1",
        )


def camera_eye(config: ArucoConfig, centre: FloatArray, table_z: float) -> tuple[FloatArray, FloatArray]:
    """The camera's position and the point it looks at, for a table centred on ``centre`` (x, y)."""
    target = np.array([centre[0], centre[1], table_z + config.target_height_m], dtype=float)
    el, az = np.radians(config.elevation_deg), np.radians(config.azimuth_deg)
    direction = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    return target + config.distance_m * direction, target


def add_camera(world: ET.Element, config: ArucoConfig, centre: FloatArray, table_z: float) -> None:
    """Adds the fixed camera to the MJCF ``<worldbody>``."""
    eye, target = camera_eye(config, centre, table_z)
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    ET.SubElement(
        world,
        "camera",
        name=config.camera,
        pos=" ".join(f"{v:.6g}" for v in eye),
        xyaxes=" ".join(f"{v:.9g}" for v in (*right, *up)),
        fovy=f"{config.fovy_deg:.6g}",
    )


def marker_map(header: Header, config: ArucoConfig) -> MarkerMap:
    """The markers of the cell as :func:`onedemo.vision.markers.load_markers` would read them from its file."""
    tags = tag_placements(header, config)
    markers = {t.marker_id: Marker(t.marker_id, t.obj, t.length_m, t.marker2object) for t in tags}
    return MarkerMap(config.dictionary, header, FrozenMap(markers))


def format_markers(header: Header, config: ArucoConfig) -> str:
    """The text of the cell's ``markers.yaml`` (deterministic; docs/inputs.md documents the format)."""
    tags = tag_placements(header, config)
    objects: list[dict[str, object]] = []
    for node in header.nodes:
        item: dict[str, object] = {"name": node.name, "class": node.cls}
        if node.kind != GRIPPER:
            item["size"] = [float(v) for v in node.size_m]
        if node.name in header.fixed_poses:
            item["pose"] = _rounded(header.fixed_poses[node.name])
        own = [
            {"id": t.marker_id, "length": round(t.length_m, 9), "marker2object": _rounded(t.marker2object)}
            for t in tags
            if t.obj == node.name
        ]
        if own:
            item["markers"] = own
        elif node.kind == SPOT and node.name not in header.fixed_poses:
            raise ValueError(f"spot {node.name!r} has neither tags nor a fixed pose, so no camera can locate it")
        objects.append(item)
    value = {"dictionary": config.dictionary, "table_z": float(header.table_z), "objects": objects}
    body = yaml.safe_dump(value, sort_keys=False, default_flow_style=None, width=200)
    return "# onedemo markers of a simulated cell: ArUco tags on the gripper and on every face of the objects\n" + body


def _faces_of(node: Node, config: ArucoConfig) -> tuple[str, ...]:
    return tuple(f for f in config.faces if f == "+z") if node.cls == "cylinder" else config.faces


def _face_tag(node: Node, face: str, config: ArucoConfig, cells: int) -> tuple[float, Pose]:
    x_axis, y_axis = _FACE_AXES[face]
    normal = np.cross(x_axis, y_axis)
    half = np.asarray(node.size_m, dtype=float) / 2
    across = min(float(np.abs(np.asarray(x_axis)) @ half), float(np.abs(np.asarray(y_axis)) @ half)) * 2
    length = min(config.marker_length_m, (across - 2 * RIM_M) * cells / (cells + 2))
    if length <= 0:
        raise ValueError(f"expected faces of {node.name!r} large enough for a tag, found {list(node.size_m)}")
    position = normal * (float(np.abs(normal) @ half) + config.thickness_m)
    return length, _pose_from_axes(tuple(float(v) for v in position), x_axis, y_axis)


def _pose_from_axes(position: tuple[float, ...], x_axis: tuple[float, ...], y_axis: tuple[float, ...]) -> Pose:
    m = np.eye(4)
    m[:3, 0], m[:3, 1] = x_axis, y_axis
    m[:3, 2] = np.cross(x_axis, y_axis)
    m[:3, 3] = position
    return Pose.from_matrix(m)


def _cells(dictionary: str) -> int:
    return int(aruco_dictionary(dictionary).markerSize) + 2


def _rounded(pose: Pose) -> list[float]:
    return [round(float(v), 9) + 0.0 for v in pose.to_list()]


def _vec(values: tuple[float, ...]) -> str:
    return " ".join(f"{float(v):.6g}" for v in values)
