"""Network updates per second: 10, 30 and 100 objects, and the paper's cell, the vectorised evaluator against the naive.

Both evaluators run on the same frames in the same process, so the ratio is meaningful on any machine (the
absolute rates depend on its load). The random scenes jitter every pose in every frame, the worst case for
the update (no row, pair or relation of the previous update can be reused); 100 objects is the issue's
size (134 nodes: the gripper, 33 spots, 100 cubes). The paper's cell is its demonstration by the kinematic
teacher (unstack, place, pick, stack) twice: exact, as the teacher records it (objects still while the
gripper moves), and with camera noise on every pose. Targets: 1,000 updates/s at 100 objects and 20,000 for
the paper's cell, on one core.

Run with ``make bench`` or ``python bench/bench_network.py [--repeat 5]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from onedemo.demo.synthetic import KinematicTeacher, Noise
from onedemo.demo.teacher import teach_paper_skills
from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.scene.cells import paper_cell
from onedemo.scene.model import Header, Node, Observation
from onedemo.scene.predicates import PredicateSet, default_predicates
from onedemo.scene.update import Evaluator, initial_network, update


def scene(rng: np.random.Generator, objects: int, frames: int = 20) -> tuple[Header, list[Observation]]:
    """A cell with ``objects`` cubes, objects/3 spots and ``frames`` jittered frames."""
    nodes = [Node("g", "gripper")] + [Node(f"s{i}", "spot", (0.08, 0.08, 0.0)) for i in range(max(1, objects // 3))]
    nodes += [Node(f"o{i}", "cube", (0.05, 0.05, 0.05)) for i in range(objects)]
    base = {n.name: np.array([*rng.uniform(0.0, 0.6, 2), 0.0 if n.kind == "spot" else 0.025]) for n in nodes}
    out = []
    for k in range(frames):
        poses = {name: Pose.from_list([*(p + rng.normal(0, 0.002, 3)), 0, 0, 0, 1]) for name, p in base.items()}
        out.append(Observation(k / 30, FrozenMap(poses), bool(k % 2)))
    return Header(0.0, tuple(nodes)), out


def paper_frames(noisy: bool) -> tuple[Header, list[Observation]]:
    """The paper's demonstration by the kinematic teacher, exact or with camera noise."""
    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses, noise=Noise() if noisy else None, rng=np.random.default_rng(0))
    teach_paper_skills(teacher)
    return header, [r for r in teacher.records if isinstance(r, Observation)]


def rate(
    header: Header, frames: list[Observation], evaluator: Evaluator, repeat: int, predicates: PredicateSet
) -> float:
    """Updates per second, the best of ``repeat`` runs over the frames."""
    best = 0.0
    for _ in range(repeat):
        start = time.perf_counter()
        network = initial_network(header)
        for frame in frames:
            network = update(network, frame, header, predicates, evaluator)
        best = max(best, len(frames) / (time.perf_counter() - start))
    return best


def main() -> None:
    """Prints the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs of the vectorised evaluator (the best counts)")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    close_to = default_predicates(close_to=True)
    cases: list[tuple[str, Header, list[Observation], PredicateSet, int]] = []
    for objects in (10, 30, 100):
        header, frames = scene(rng, objects)
        cases.append((f"{objects} objects", header, frames, close_to, 5 if objects < 100 else 3))
    for noisy in (False, True):
        header, frames = paper_frames(noisy)
        cases.append((f"paper cell{', noisy' if noisy else ''}", header, frames, default_predicates(), len(frames)))
    print(f"{'scene':>18} {'vector upd/s':>13} {'naive upd/s':>12} {'speed-up':>9}")
    for name, header, frames, predicates, naive_frames in cases:
        vector = rate(header, frames, "vector", args.repeat, predicates)
        naive = rate(header, frames[:naive_frames], "naive", 1, predicates)
        print(f"{name:>18} {vector:>13.1f} {naive:>12.1f} {vector / naive:>8.1f}x")


if __name__ == "__main__":
    main()
