"""Network updates per second for 10, 30 and 100 objects: the vectorised evaluator against the naive one.

Both evaluators run on the same seeded random scenes in the same process, so the ratio is meaningful on
any machine. Run with ``make bench`` or ``python bench/bench_network.py``.
"""

from __future__ import annotations

import time

import numpy as np

from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.scene.model import Header, Node, Observation
from onedemo.scene.predicates import default_predicates
from onedemo.scene.update import Evaluator, initial_network, update


def scene(rng: np.random.Generator, objects: int) -> tuple[Header, list[Observation]]:
    """A cell with ``objects`` cubes, objects/3 spots and 20 jittered frames."""
    nodes = [Node("g", "gripper")] + [Node(f"s{i}", "spot", (0.08, 0.08, 0.0)) for i in range(max(1, objects // 3))]
    nodes += [Node(f"o{i}", "cube", (0.05, 0.05, 0.05)) for i in range(objects)]
    base = {n.name: np.array([*rng.uniform(0.0, 0.6, 2), 0.0 if n.kind == "spot" else 0.025]) for n in nodes}
    frames = []
    for k in range(20):
        poses = {name: Pose.from_list([*(p + rng.normal(0, 0.002, 3)), 0, 0, 0, 1]) for name, p in base.items()}
        frames.append(Observation(k / 30, FrozenMap(poses), bool(k % 2)))
    return Header(0.0, tuple(nodes)), frames


def rate(header: Header, frames: list[Observation], evaluator: Evaluator, repeat: int) -> float:
    """Updates per second."""
    predicates = default_predicates(close_to=True)
    start = time.perf_counter()
    for _ in range(repeat):
        network = initial_network(header)
        for frame in frames:
            network = update(network, frame, header, predicates, evaluator)
    return repeat * len(frames) / (time.perf_counter() - start)


def main() -> None:
    """Prints the table."""
    rng = np.random.default_rng(0)
    print(f"{'objects':>8} {'vector upd/s':>13} {'naive upd/s':>12} {'speed-up':>9}")
    for objects in (10, 30, 100):
        header, frames = scene(rng, objects)
        vector = rate(header, frames, "vector", 5)
        naive = rate(header, frames, "naive", 1)
        print(f"{objects:>8} {vector:>13.1f} {naive:>12.1f} {vector / naive:>8.1f}x")


if __name__ == "__main__":
    main()
