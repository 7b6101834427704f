"""Network updates per second: 5 to 100 objects and the paper's cell, each evaluator against the naive one.

Every evaluator runs on the same frames in the same process, so the ratio is meaningful on any machine (the
absolute rates depend on its load): ``auto`` (the default), ``vector`` (numpy), ``pairs`` (pair by pair in plain
floats) and ``naive`` (the reference, every pair and every measure from scratch). The crossover of ``vector`` and
``pairs`` is where ``auto`` switches (``PAIRS_UP_TO``). The random scenes jitter every pose in every frame, the
worst case for the update (no row, pair or relation of the previous update can be reused); 100 objects is the
issue's size (134 nodes: the gripper, 33 spots, 100 cubes). The paper's cell is its demonstration by the
kinematic teacher (unstack, place, pick, stack) twice: exact, as the teacher records it (objects still while the
gripper moves), and with camera noise on every pose. Targets: 1,000 updates/s at 100 objects and 20,000 for the
paper's cell, on one core.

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
from onedemo.scene.update import PAIRS_UP_TO, Evaluator, initial_network, update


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
    """Updates per second, the best of at least ``repeat`` runs over the frames and at least MIN_SECONDS."""
    best, spent, runs = 0.0, 0.0, 0
    while runs < repeat or spent < MIN_SECONDS:
        start = time.perf_counter()
        network = initial_network(header)
        for frame in frames:
            network = update(network, frame, header, predicates, evaluator)
        elapsed = time.perf_counter() - start
        best, spent, runs = max(best, len(frames) / elapsed), spent + elapsed, runs + 1
    return best


MIN_SECONDS = 0.5
"""Every measured evaluator runs at least this long, so that a fast one is not timed on one noisy run."""

TARGETS = {"100 objects": 1_000.0, "paper cell": 20_000.0, "paper cell, noisy": 20_000.0}
"""The issue's targets for the default evaluator, updates per second on one core."""


def main() -> None:
    """Prints the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs of each evaluator but the naive (the best counts)")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    close_to = default_predicates(close_to=True)
    cases: list[tuple[str, Header, list[Observation], PredicateSet, int]] = []
    for objects in (5, 10, 15, 20, 30, 100):
        header, frames = scene(rng, objects)
        cases.append((f"{objects} objects", header, frames, close_to, 5 if objects < 100 else 3))
    for noisy in (False, True):
        header, frames = paper_frames(noisy)
        cases.append((f"paper cell{', noisy' if noisy else ''}", header, frames, default_predicates(), len(frames)))
    print(f"updates per second (auto = the default: pairs up to {PAIRS_UP_TO} nodes, else vector)")
    print(f"{'scene':>18} {'nodes':>5} {'auto':>9} {'vector':>9} {'pairs':>9} {'naive':>8} {'auto/naive':>10} target")
    for name, header, frames, predicates, naive_frames in cases:
        auto, vector, pairs = (rate(header, frames, e, args.repeat, predicates) for e in ("auto", "vector", "pairs"))
        naive = rate(header, frames[:naive_frames], "naive", 1, predicates)
        target = TARGETS.get(name)
        verdict = "" if target is None else f"{target:,.0f} {'met' if auto >= target else 'MISSED'}"
        print(
            f"{name:>18} {len(header.nodes):>5} {auto:>9.1f} {vector:>9.1f} {pairs:>9.1f} {naive:>8.1f}"
            f" {auto / naive:>9.1f}x {verdict}"
        )


if __name__ == "__main__":
    main()
