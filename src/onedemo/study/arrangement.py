"""Arrangements of the paper's cell: which cubes stand on which spot, in which order.

An :class:`Arrangement` maps each spot to the stack standing on it, bottom first. It becomes a scene
(poses of 5 cm cubes centred on their spots, the gripper parked above the table) for the learner, and
ground facts of the independent reference domain for the checker. :func:`random_arrangement` draws one
from a seeded generator. :func:`arrangement_of` reads one back from a scene by plain geometry, without the
predicates: a cube stands on the cube whose top is within 1 cm of its bottom and whose centre is within half a
cube of its own, else on the spot whose footprint holds its centre with its bottom within 1 cm of the table;
a cube on neither (or held) means the scene is no arrangement.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from onedemo.frozen import FrozenMap
from onedemo.geometry import TOOL_DOWN, Pose
from onedemo.scene.cells import paper_cell
from onedemo.scene.files import Scene
from onedemo.scene.model import OBJECT, SPOT, Header, Observation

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


def arrangement_of(scene: Scene, tolerance_m: float = 0.01) -> Arrangement | None:
    """The arrangement a scene shows by plain geometry, or ``None`` when a cube stands on nothing (or is held)."""
    header, poses = scene.header, scene.observation.poses
    cubes = [n for n in header.nodes if n.kind == OBJECT and n.name in poses]
    spots = [n for n in header.nodes if n.kind == SPOT]
    support: dict[str, str] = {}
    for cube in cubes:
        x, y, z = poses[cube.name].position
        bottom = z - cube.size_m[2] / 2
        below = [
            other.name
            for other in cubes
            if other.name != cube.name
            and abs(poses[other.name].position[2] + other.size_m[2] / 2 - bottom) <= tolerance_m
            and float(np.hypot(x - poses[other.name].position[0], y - poses[other.name].position[1]))
            < cube.size_m[0] / 2
        ]
        on_spot = [
            spot.name
            for spot in spots
            if abs(bottom - header.table_z) <= tolerance_m
            and abs(x - _spot_pose(scene, spot.name).position[0]) <= spot.size_m[0] / 2
            and abs(y - _spot_pose(scene, spot.name).position[1]) <= spot.size_m[1] / 2
        ]
        if len(below) + len(on_spot) != 1:
            return None
        support[cube.name] = (below or on_spot)[0]
    stacks: dict[str, list[str]] = {}
    for spot in spots:
        stack, top = [], spot.name
        while True:
            above = [c for c, s in support.items() if s == top]
            if len(above) != 1:
                if len(above) > 1:
                    return None
                break
            stack.append(above[0])
            top = above[0]
        stacks[spot.name] = stack
    if sum(len(v) for v in stacks.values()) != len(cubes):
        return None
    return arrangement_from(stacks, [s.name for s in spots])


def _spot_pose(scene: Scene, name: str) -> Pose:
    return scene.header.fixed_poses.get(name) or scene.observation.poses[name]
