"""Ready-made cells: the paper's Fig. 6 layout of three cubes and three spots.

:func:`paper_cell` gives the header and the poses the paper's volunteers started from: green on yellow on
``spot_1``, red on ``spot_2``, ``spot_3`` free, the gripper above the table pointing down.
"""

from __future__ import annotations

from onedemo.frozen import FrozenMap
from onedemo.geometry import TOOL_DOWN, Pose
from onedemo.scene.model import Header, Node


def paper_cell() -> tuple[Header, dict[str, Pose]]:
    """The paper's Fig. 6 layout: yellow, red and green 5 cm cubes and three spots, two occupied."""
    size = (0.05, 0.05, 0.05)
    spots = {"spot_1": (0.40, -0.15), "spot_2": (0.40, 0.0), "spot_3": (0.40, 0.15)}
    nodes = [Node("gripper", "gripper")]
    nodes += [Node(name, "cube", size) for name in ("yellow", "red", "green")]
    nodes += [Node(name, "spot", (0.08, 0.08, 0.0)) for name in spots]
    fixed = {name: Pose((x, y, 0.0)) for name, (x, y) in spots.items()}
    poses: dict[str, Pose] = {
        "gripper": Pose((0.30, 0.0, 0.30), TOOL_DOWN),
        "yellow": Pose((0.40, -0.15, 0.025)),
        "red": Pose((0.40, 0.0, 0.025)),
        "green": Pose((0.40, -0.15, 0.075)),
    }
    poses.update(fixed)
    return Header(0.0, tuple(nodes), FrozenMap(fixed)), poses
