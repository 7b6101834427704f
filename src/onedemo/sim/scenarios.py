"""Ready-made situations of the paper's cell: skills taught in physics, towers, and their scenes.

:func:`teach_in_physics` has the virtual teacher demonstrate unstack, place, pick and stack once each in the
paper's Fig. 6 layout (green on yellow on spot_1, red on spot_2, spot_3 free), writes the log and learns one
skill per segment with onedemo's own extraction, named ``unstack``, ``place``, ``pick`` and ``stack``.
:func:`tower_poses` stacks the three cubes in a given order on a spot, for planning problems nobody
demonstrated such as reversing a tower onto another spot.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from types import MappingProxyType

import numpy as np

from onedemo.demo.log import read_log
from onedemo.demo.segment import segments
from onedemo.demo.synthetic import TOOL_DOWN, Noise, paper_cell
from onedemo.geometry import Pose
from onedemo.scene.files import Scene
from onedemo.scene.model import Header, Observation
from onedemo.sim.cell import Cell
from onedemo.sim.demonstrator import CAMERA_NOISE, HUMAN, Variation, VirtualTeacher, demonstrate_paper_skills
from onedemo.skill.extract import extract
from onedemo.skill.model import Skill

PAPER_SKILLS = ("unstack", "place", "pick", "stack")
"""The names given to the four skills demonstrated by :func:`teach_in_physics`, in demonstration order."""


def teach_in_physics(
    log_path: Path | str,
    rng: np.random.Generator,
    noise: Noise | None = CAMERA_NOISE,
    variation: Variation = HUMAN,
    names: Sequence[str] | None = PAPER_SKILLS,
) -> dict[str, Skill]:
    """Demonstrates the paper's four skills in the physics cell, writes the log, and learns them.

    Args:
        log_path: Where the demonstration log goes.
        rng: Source of human variation and camera noise.
        noise: Camera noise, ``None`` for exact poses.
        variation: The teacher's human variation.
        names: The skills' names in demonstration order, or ``None`` for the names onedemo derives.

    Returns:
        Skill name → skill, in demonstration order.
    """
    header, poses = paper_cell()
    teacher = VirtualTeacher(Cell(header, poses), rng, noise=noise, variation=variation)
    demonstrate_paper_skills(teacher)
    log = read_log(teacher.write(log_path))
    skills: dict[str, Skill] = {}
    for i, segment in enumerate(segments(log)):
        skill = extract(segment, taken=list(skills), name=names[i] if names is not None else None)
        skills[skill.name] = skill
    return skills


def tower_poses(order: Sequence[str], spot: str = "spot_1") -> tuple[Header, dict[str, Pose]]:
    """The paper's cell with its cubes stacked bottom-up in ``order`` on ``spot`` (others stay where they are)."""
    header, poses = paper_cell()
    x, y, _ = poses[spot].position
    for level, name in enumerate(order):
        size = header.node(name).size_m[2]
        poses[name] = Pose((x, y, size / 2 + size * level))
    poses["gripper"] = Pose((0.30, 0.0, 0.35), TOOL_DOWN)
    return header, poses


def scene_of(header: Header, poses: dict[str, Pose], source: str) -> Scene:
    """A scene of the given poses (gripper open); spots keep their header poses."""
    seen = {name: pose for name, pose in poses.items() if name not in header.fixed_poses}
    return Scene(source, header, Observation(0.0, MappingProxyType(seen), False))
