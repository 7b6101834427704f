"""The MJCF model of a cell, built from a scene header and the poses of its nodes.

A table is a box whose top is the plane ``z = table_z``, large enough for every node plus a margin. Each object
becomes a free body (a box of the header's full ``size``; a ``cylinder`` class becomes a cylinder of diameter
``sx``) so it falls, stacks and topples; each spot a flat, visual-only box on the table. The gripper is a mocap
body at the TCP (its z axis out of the tool) carrying a palm and two visual-only fingers: physics never sees the
gripper, a grasp is a weld equality between the gripper and the grasped body, one inactive weld per object, that
:class:`onedemo.sim.cell.Cell` switches on when the gripper closes around the object. MJCF names are built from
the node's index and :func:`onedemo.names.code_identifier` of its name, so any user name is safe and unique.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from onedemo.geometry import FloatArray, Pose
from onedemo.names import code_identifier
from onedemo.scene.model import GRIPPER, OBJECT, SPOT, Header
from onedemo.sim.aruco import ArucoConfig, add_camera, add_tag_assets, add_tag_plates, tag_assets

GRIPPER_BODY = "gripper"
FINGER_LENGTH_M = 0.06
FINGER_THICKNESS_M = 0.01
PALM_HEIGHT_M = 0.03

_COLOURS = {
    "yellow": "0.95 0.8 0.1 1",
    "red": "0.85 0.15 0.15 1",
    "green": "0.2 0.7 0.25 1",
    "blue": "0.2 0.35 0.85 1",
    "orange": "0.95 0.5 0.1 1",
    "purple": "0.55 0.25 0.7 1",
    "white": "0.92 0.92 0.92 1",
    "black": "0.15 0.15 0.15 1",
}
_PALETTE = ("0.3 0.6 0.9 1", "0.9 0.45 0.3 1", "0.5 0.8 0.4 1", "0.8 0.4 0.8 1", "0.7 0.7 0.3 1")


@dataclass(frozen=True)
class CellConfig:
    """Physical and visual parameters of the cell.

    Attributes:
        timestep_s: Physics time step.
        density_kg_m3: Density of the objects (wood).
        friction: Sliding friction of every contact.
        max_opening_m: Finger gap of the open gripper; wider objects cannot be grasped.
        grasp_tolerance_m: How far outside an object's box the TCP may be and still grasp it.
        weld_timeconst_s: Stiffness of the grasp weld (MuJoCo solref time constant).
        settle_s: Physics time run after building the cell so that objects come to rest.
        table_margin_m: Table extent beyond the outermost node.
        aruco: ArUco tags on the gripper and the objects, and the fixed camera that sees them
            (:mod:`onedemo.sim.aruco`, :mod:`onedemo.sim.aruco_camera`); ``None``: no tags, no such camera.
    """

    timestep_s: float = 0.002
    density_kg_m3: float = 700.0
    friction: float = 0.9
    max_opening_m: float = 0.09
    grasp_tolerance_m: float = 0.01
    weld_timeconst_s: float = 0.004
    settle_s: float = 0.3
    table_margin_m: float = 0.2
    aruco: ArucoConfig | None = None


def body_name(index: int, name: str) -> str:
    """The MJCF body name of the node at ``index`` of the header."""
    return f"n{index}_{code_identifier(name)}"


def colour_of(name: str, index: int) -> str:
    """An RGBA string: the colour a name mentions, else one from a palette."""
    lowered = name.lower()
    for word, rgba in _COLOURS.items():
        if word in lowered:
            return rgba
    return _PALETTE[index % len(_PALETTE)]


def build_mjcf(header: Header, poses: Mapping[str, Pose], config: CellConfig) -> str:
    """The MJCF text of the cell.

    Args:
        header: The nodes (exactly one gripper).
        poses: The pose of every object, spot and the gripper.
        config: Physical parameters.

    Returns:
        MJCF XML text.
    """
    root = ET.Element("mujoco", model="onedemo_cell")
    _element(root, "option", timestep=_num(config.timestep_s))
    visual = _element(root, "visual")
    tags = config.aruco
    width, height = (1280, 960) if tags is None else (max(1280, tags.width), max(960, tags.height))
    _element(visual, "global", offwidth=str(width), offheight=str(height))
    _element(visual, "quality", shadowsize="2048", **({} if tags is None else {"offsamples": str(tags.samples)}))
    _element(visual, "headlight", ambient="0.3 0.3 0.3", diffuse="0.35 0.35 0.35")
    asset = _assets(root)
    world = _element(root, "worldbody")
    centre, half = _table_extent(header, poses, config.table_margin_m)
    _lights_and_camera(world, centre, header.table_z)
    if tags is not None:
        add_tag_assets(asset, header, tags)
        add_camera(world, tags, centre, header.table_z)
    _element(
        world,
        "geom",
        name="table",
        type="box",
        size=_vec([half[0], half[1], 0.02]),
        pos=_vec([centre[0], centre[1], header.table_z - 0.02]),
        material="table",
        friction=f"{_num(config.friction)} 0.005 0.0001",
    )
    equality = _element(root, "equality")
    for index, node in enumerate(header.nodes):
        pose = poses[node.name]
        name = body_name(index, node.name)
        if node.kind == SPOT:
            _spot(world, name, node.size_m, pose, header.table_z, colour_of(node.name, index))
        elif node.kind == OBJECT:
            body = _object(world, name, node.cls, node.size_m, pose, config, colour_of(node.name, index))
            if tags is not None:
                add_tag_plates(body, node.name, header, tags)
            _element(
                equality,
                "weld",
                name=f"hold_{name}",
                body1=GRIPPER_BODY,
                body2=name,
                active="false",
                solref=f"{_num(config.weld_timeconst_s)} 1",
            )
    gripper = _gripper(world, poses[header.gripper.name], config.max_opening_m)
    if tags is not None:
        add_tag_plates(gripper, header.gripper.name, header, tags)
    return ET.tostring(root, encoding="unicode")


def mjcf_assets(header: Header, config: CellConfig) -> dict[str, bytes]:
    """The files the MJCF of :func:`build_mjcf` refers to (the tag textures), for ``MjModel.from_xml_string``."""
    return {} if config.aruco is None else tag_assets(header, config.aruco)


def _assets(root: ET.Element) -> ET.Element:
    asset = _element(root, "asset")
    _element(
        asset,
        "texture",
        name="sky",
        type="skybox",
        builtin="gradient",
        rgb1="0.85 0.9 0.95",
        rgb2="0.35 0.4 0.5",
        width="256",
        height="256",
    )
    _element(
        asset,
        "texture",
        name="wood",
        type="2d",
        builtin="checker",
        rgb1="0.72 0.6 0.45",
        rgb2="0.68 0.56 0.42",
        width="256",
        height="256",
    )
    _element(asset, "material", name="table", texture="wood", texrepeat="8 8", reflectance="0.05")
    return asset


def _lights_and_camera(world: ET.Element, centre: FloatArray, table_z: float) -> None:
    top = table_z + 1.5
    _element(world, "light", pos=_vec([centre[0], centre[1], top]), dir="0 0 -1", diffuse="0.7 0.7 0.7")
    _element(world, "light", pos=_vec([centre[0] - 1.0, centre[1] - 1.0, top]), dir="1 1 -1.5", diffuse="0.3 0.3 0.3")
    # the camera stands in front of the table (towards -x), looking at its centre from above
    eye = np.array([centre[0] - 0.55, centre[1], table_z + 0.55])
    target = np.array([centre[0], centre[1], table_z + 0.05])
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    _element(world, "camera", name="overview", pos=_vec(eye), xyaxes=_vec([*right, *up]), fovy="50")
    _element(world, "camera", name="top", pos=_vec([centre[0], centre[1], table_z + 1.0]), xyaxes="0 -1 0 1 0 0")


def _spot(
    world: ET.Element, name: str, size: tuple[float, float, float], pose: Pose, table_z: float, rgba: str
) -> None:
    x, y, _ = pose.position
    _element(
        world,
        "geom",
        name=name,
        type="box",
        size=_vec([max(size[0], 1e-3) / 2, max(size[1], 1e-3) / 2, 0.0005]),
        pos=_vec([x, y, table_z + 0.0005]),
        quat=_quat(pose),
        contype="0",
        conaffinity="0",
        rgba=rgba.rsplit(" ", 1)[0] + " 0.35",
    )


def _object(
    world: ET.Element,
    name: str,
    cls: str,
    size: tuple[float, float, float],
    pose: Pose,
    config: CellConfig,
    rgba: str,
) -> ET.Element:
    body = _element(world, "body", name=name, pos=_vec(pose.position), quat=_quat(pose))
    _element(body, "freejoint", name=f"{name}_free")
    sx, sy, sz = (max(v, 0.005) for v in size)
    shape = {"type": "cylinder", "size": _vec([sx / 2, sz / 2])} if cls == "cylinder" else {}
    shape = shape or {"type": "box", "size": _vec([sx / 2, sy / 2, sz / 2])}
    _element(
        body,
        "geom",
        name=f"{name}_geom",
        **shape,
        density=_num(config.density_kg_m3),
        friction=f"{_num(config.friction)} 0.005 0.0001",
        rgba=rgba,
    )
    return body


def _gripper(world: ET.Element, pose: Pose, opening_m: float) -> ET.Element:
    body = _element(world, "body", name=GRIPPER_BODY, mocap="true", pos=_vec(pose.position), quat=_quat(pose))
    _element(body, "site", name="tcp", size="0.004", rgba="1 0 0 1")
    visual = {"contype": "0", "conaffinity": "0", "mass": "0"}
    palm_z = -FINGER_LENGTH_M + 0.01 - PALM_HEIGHT_M / 2
    _element(
        body,
        "geom",
        name="palm",
        type="box",
        size=_vec([0.02, opening_m / 2 + FINGER_THICKNESS_M, PALM_HEIGHT_M / 2]),
        pos=_vec([0, 0, palm_z]),
        rgba="0.3 0.3 0.35 1",
        **visual,
    )
    _element(
        body,
        "geom",
        name="wrist",
        type="cylinder",
        size="0.025 0.08",
        pos=_vec([0, 0, palm_z - PALM_HEIGHT_M / 2 - 0.08]),
        rgba="0.75 0.75 0.78 1",
        **visual,
    )
    for side in ("left", "right"):
        _element(
            body,
            "geom",
            name=f"finger_{side}",
            type="box",
            size=_vec([0.012, FINGER_THICKNESS_M / 2, FINGER_LENGTH_M / 2]),
            pos=_vec(finger_position(side, opening_m)),
            rgba="0.2 0.2 0.22 1",
            **visual,
        )
    return body


def _element(parent: ET.Element, tag: str, **attributes: str) -> ET.Element:
    return ET.SubElement(parent, tag, attributes)


def finger_position(side: str, opening_m: float) -> list[float]:
    """Position of a finger's centre in the gripper frame for a given gap between the fingers."""
    sign = 1.0 if side == "left" else -1.0
    return [0.0, sign * (opening_m / 2 + FINGER_THICKNESS_M / 2), -FINGER_LENGTH_M / 2 + 0.01]


def _table_extent(header: Header, poses: Mapping[str, Pose], margin: float) -> tuple[FloatArray, FloatArray]:
    positions = [list(poses[n.name].position) for n in header.nodes if n.kind != GRIPPER]
    points = np.array(positions or [[0.4, 0.0, 0.0]])
    low, high = points[:, :2].min(axis=0) - margin, points[:, :2].max(axis=0) + margin
    return (low + high) / 2, (high - low) / 2


def _quat(pose: Pose) -> str:
    x, y, z, w = pose.quaternion
    return _vec([w, x, y, z])


def _vec(values: Iterable[float]) -> str:
    return " ".join(_num(float(v)) for v in values)


def _num(value: float) -> str:
    return f"{value:.6g}"
