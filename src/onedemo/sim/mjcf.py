"""The MJCF model of a cell, built from a scene header, the poses of its nodes and the robot cell.

A table is a box whose top is the plane ``z = table_z``, large enough for every node plus a margin. Each object
becomes a free body (a box of the header's full ``size``; a ``cylinder`` class becomes a cylinder of diameter
``sx``) so it falls, stacks and topples; each spot a flat, visual-only box on the table. The robot is the Doosan
M0609 of :mod:`onedemo.sim.arm` at ``robot.base``, its parallel gripper on the flange: the physics sees every
link and jaw, and a part is held only by the jaws' friction (no weld, no equality constraint). The solver is
MuJoCo's ``implicitfast`` integrator with an elliptic friction cone, so the stiff joint servos and the jaws'
squeeze are stable at the cell's time step. MJCF names are built from the node's index and
:func:`onedemo.names.code_identifier` of its name, so any user name is safe and unique.

**Sleeping.** MuJoCo's sleeping islands are on: an object (or a tower) that has stayed slower than
:data:`SLEEP_TOLERANCE_M_S` for ten steps leaves the pipeline until an awake body touches it or its pose is set
(a person placing it by hand), so its contacts with the table and within its tower are not solved while it rests,
which is most of the cost of a cell at work. The arm, driven by its servos, never sleeps; a contact with it wakes
what it touches in the same step, and a part the jaws hold is in the arm's island, so nothing the arm meets
behaves differently.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from onedemo.codegen.cell import CellConfig as RobotCell
from onedemo.codegen.cell import default_cell
from onedemo.geometry import FloatArray, Pose
from onedemo.names import code_identifier
from onedemo.scene.model import GRIPPER, OBJECT, SPOT, Header
from onedemo.sim.arm import add_arm
from onedemo.sim.aruco import ArucoConfig, add_camera, add_tag_assets, add_tag_plates, tag_assets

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
SLEEP_TOLERANCE_M_S = 1e-4
"""Below this speed (for 10 steps) an object at rest sleeps until something touches or moves it."""
_PALETTE = ("0.3 0.6 0.9 1", "0.9 0.45 0.3 1", "0.5 0.8 0.4 1", "0.8 0.4 0.8 1", "0.7 0.7 0.3 1")


@dataclass(frozen=True)
class CellConfig:
    """Physical and visual parameters of the cell.

    Attributes:
        timestep_s: Physics time step.
        density_kg_m3: Density of the objects (wood).
        friction: Sliding friction of the objects and the table (the jaws' pads have their own).
        settle_s: Physics time run after building the cell so that objects come to rest.
        table_margin_m: Table extent beyond the outermost node.
        aruco: ArUco tags on the gripper and the objects, and the fixed camera that sees them
            (:mod:`onedemo.sim.aruco`, :mod:`onedemo.sim.aruco_camera`); ``None``: no tags, no such camera.
        robot: The robot cell (``cell.yaml``): the arm's base, joint limits and speeds, the TCP offset, the jaws,
            the contact force limit.
        control_every: Physics steps between two inverse-kinematics solutions of a straight move (the joints
            are interpolated in between).
    """

    timestep_s: float = 0.004
    density_kg_m3: float = 700.0
    friction: float = 0.9
    settle_s: float = 0.3
    table_margin_m: float = 0.2
    aruco: ArucoConfig | None = None
    robot: RobotCell = field(default_factory=default_cell)
    control_every: int = 4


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
    option = _element(
        root, "option", timestep=_num(config.timestep_s), integrator="implicitfast", cone="elliptic", impratio="10"
    )
    option.set("sleep_tolerance", _num(SLEEP_TOLERANCE_M_S))
    _element(option, "flag", sleep="enable")  # objects at rest sleep (see the module docstring)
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
    for index, node in enumerate(header.nodes):
        pose = poses[node.name]
        name = body_name(index, node.name)
        if node.kind == SPOT:
            _spot(world, name, node.size_m, pose, header.table_z, colour_of(node.name, index))
        elif node.kind == OBJECT:
            body = _object(world, name, node.cls, node.size_m, pose, config, colour_of(node.name, index))
            if tags is not None:
                add_tag_plates(body, node.name, header, tags)
    gripper = add_arm(root, world, config.robot)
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
    # the camera stands across the table from the robot (towards +x), looking at the table and the whole arm from
    # above: high and far enough back that the arm's elbow, 0.6 m above its base, stays in the image
    eye = np.array([centre[0] + 0.95, centre[1] + 0.5, table_z + 0.95])
    target = np.array([centre[0] - 0.25, centre[1], table_z + 0.22])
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


def _element(parent: ET.Element, tag: str, **attributes: str) -> ET.Element:
    return ET.SubElement(parent, tag, attributes)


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
