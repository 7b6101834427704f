"""The paper's tabletop for planning tests: 3 cubes, 3 spots, 8 arrangements, and a taught library."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from onedemo.app.learn import learn_into_library
from onedemo.demo.log import write_log
from onedemo.demo.synthetic import KinematicTeacher
from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.library import load_library
from onedemo.scene.cells import paper_cell
from onedemo.scene.files import Scene
from onedemo.scene.model import Header, Observation
from onedemo.skill.model import Skill

SPOTS = ("spot_1", "spot_2", "spot_3")
ARRANGEMENTS: tuple[tuple[tuple[str, ...], ...], ...] = (
    (("yellow", "green"), ("red",), ()),
    (("yellow",), ("red",), ("green",)),
    (("red",), ("green",), ("yellow",)),
    ((), ("yellow", "red", "green"), ()),
    ((), (), ("green", "red", "yellow")),
    (("red", "yellow"), (), ("green",)),
    ((), ("green", "yellow"), ("red",)),
    (("green",), ("red", "yellow"), ()),
)
"""Per spot, the stack on it from the bottom up."""


def arrangement_scene(
    header: Header, spots: dict[str, Pose], stacks: Sequence[Sequence[str]], source: str = "scene"
) -> Scene:
    """A scene with the given stacks on the spots (in the order of ``spots``) and the gripper open at home."""
    poses: dict[str, Pose] = {"gripper": Pose((0.30, 0.0, 0.30), (1.0, 0.0, 0.0, 0.0))}
    for spot, stack in zip(spots, stacks, strict=True):
        x, y, _ = spots[spot].position
        z = header.table_z
        for name in stack:
            height = header.node(name).size_m[2]
            poses[name] = Pose((x, y, z + height / 2.0))
            z += height
    return Scene(source, header, Observation(0.0, FrozenMap(poses), False))


def paper_scenes() -> tuple[Header, list[Scene]]:
    """The paper's cell and its 8 arrangements as scenes."""
    header, poses = paper_cell()
    spots = {name: poses[name] for name in SPOTS}
    return header, [
        arrangement_scene(header, spots, stacks, f"arrangement_{i}") for i, stacks in enumerate(ARRANGEMENTS)
    ]


def teach(folder: Path, unstack: bool = True) -> list[Skill]:
    """Teaches the paper's skills (pick, place, stack, and unstack unless told not to) and loads the library."""
    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    if unstack:
        teacher.pick("green")  # unstack green from yellow
        teacher.idle(0.5)
        teacher.place("spot_3")
    else:
        teacher.pick("red")  # pick red from spot_2
        teacher.idle(0.5)
        teacher.place("spot_3")
    teacher.idle(0.5)
    teacher.pick("red")  # pick red from a spot
    teacher.idle(0.5)
    teacher.place("green")  # stack on green
    teacher.idle(0.5)
    log = folder / "teach.jsonl"
    write_log(log, header, teacher.records)
    learn_into_library([log], folder / "lib")
    return list(load_library(folder / "lib").skills)
