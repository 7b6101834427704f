"""Arrangements of the paper's cell: which cubes stand on which spot, in which order.

An :class:`Arrangement` maps each spot to the stack standing on it, bottom first. It becomes a scene
(poses of 5 cm cubes centred on their spots, the gripper parked above the table) for the learner, and
ground facts of the independent reference domain for the checker. :func:`random_arrangement` draws one
from a seeded generator.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from onedemo.frozen import FrozenMap
from onedemo.geometry import TOOL_DOWN, Pose
from onedemo.scene.cells import paper_cell
from onedemo.scene.files import Scene
from onedemo.scene.model import Header, Observation

HOME = Pose((0.30, 0.0, 0.30), TOOL_DOWN)


@dataclass(frozen=True)
class Arrangement:
    """Stacks on spots: ``stacks[i]`` is ``(spot, (bottom, …, top))``, sorted by spot."""

    stacks: tuple[tuple[str, tuple[str, ...]], ...]

    def describe(self) -> str:
        """E.g. ``spot_1: yellow<green | spot_2: red | spot_3: -``."""
        return " | ".join(f"{s}: {'<'.join(c) if c else '-'}" for s, c in self.stacks)

    def support(self) -> dict[str, str]:
        """Cube → what it stands on (a spot or a cube)."""
        out: dict[str, str] = {}
        for spot, cubes in self.stacks:
            below = spot
            for cube in cubes:
                out[cube] = below
                below = cube
        return out


def arrangement_from(stacks: Mapping[str, Sequence[str]], spots: Sequence[str]) -> Arrangement:
    """Builds an arrangement, listing every spot (empty ones too)."""
    return Arrangement(tuple((s, tuple(stacks.get(s, ()))) for s in sorted(spots)))


def random_arrangement(rng: np.random.Generator, cubes: Sequence[str], spots: Sequence[str]) -> Arrangement:
    """A uniformly shuffled arrangement: each cube goes on a random spot's stack, in random order."""
    stacks: dict[str, list[str]] = {s: [] for s in spots}
    for cube in rng.permutation(list(cubes)):
        stacks[str(rng.choice(list(spots)))].append(str(cube))
    return arrangement_from(stacks, spots)


def scene_of(arrangement: Arrangement, header: Header | None = None, source: str = "arrangement") -> Scene:
    """The scene of an arrangement in the paper's cell (cube centres on the spot centres)."""
    if header is None:
        header, _ = paper_cell()
    poses: dict[str, Pose] = {header.gripper.name: HOME}
    for spot, cubes in arrangement.stacks:
        x, y, _ = header.fixed_poses[spot].position
        z = header.table_z
        for cube in cubes:
            height = header.node(cube).size_m[2]
            poses[cube] = Pose((x, y, z + height / 2.0))
            z += height
    poses.update(header.fixed_poses)
    return Scene(source, header, Observation(0.0, FrozenMap(poses), False))
