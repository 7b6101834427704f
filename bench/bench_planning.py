"""Planning time per problem, learned tabletop domain vs a hand-written blocks world, both planners.

For n = 3 … 30 cubes on n spots, seeded random pairs of arrangements (towers on spots) are grounded with
``scene_network`` into problems of the domain learned from one demonstration of each skill, and the same
problems are translated fact by fact into a hand-written blocks world with spots (pick-up, put-down,
stack, unstack). Both are solved in the same run by Fast Downward (lama-first) and pyperplan (gbf/hff);
the table gives the median time per problem and the ratio learned / hand-written. Run:
``.venv/bin/python bench/bench_planning.py [--sizes 3 5 10] [--pairs 3] [--timeout-s 60]``.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

import numpy as np

from onedemo.app.learn import learn_into_library
from onedemo.demo.log import write_log
from onedemo.demo.synthetic import KinematicTeacher
from onedemo.demo.teacher import teach_paper_skills
from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.library import load_library
from onedemo.planning.assembly import assemble
from onedemo.planning.pddl import Action, Domain
from onedemo.planning.planners import get_planner
from onedemo.planning.problem import Fact, Problem, build_problem, goal_from_network
from onedemo.planning.session import assembled_domain
from onedemo.planning.task import PlanningTask, PlanStatus, make_task
from onedemo.scene.cells import paper_cell
from onedemo.scene.files import Scene, scene_network
from onedemo.scene.model import Header, Node, Observation
from onedemo.scene.predicates import default_predicates
from onedemo.skill.model import Literal

L = Literal
BLOCKS = Domain(
    "blocks",
    FrozenMap({"block": "object", "spot": "object"}),
    FrozenMap(
        {"on": ("block", "block"), "on-spot": ("block", "spot"), "clear": ("block",), "free": ("spot",),
         "holding": ("block",), "handempty": ()}
    ),
    (
        Action("pick-up", (("x", "block"), ("s", "spot")),
               (L("clear", ("x",)), L("on-spot", ("x", "s")), L("handempty", ())),
               (), (L("holding", ("x",)), L("free", ("s",)), L("on-spot", ("x", "s"), True), L("handempty", (), True))),
        Action("put-down", (("x", "block"), ("s", "spot")),
               (L("holding", ("x",)), L("free", ("s",))),
               (), (L("on-spot", ("x", "s")), L("handempty", ()), L("holding", ("x",), True), L("free", ("s",), True))),
        Action("stack", (("x", "block"), ("y", "block")),
               (L("holding", ("x",)), L("clear", ("y",))),
               (), (L("on", ("x", "y")), L("handempty", ()), L("holding", ("x",), True), L("clear", ("y",), True))),
        Action("unstack", (("x", "block"), ("y", "block")),
               (L("on", ("x", "y")), L("clear", ("x",)), L("handempty", ())),
               (), (L("holding", ("x",)), L("clear", ("y",)), L("on", ("x", "y"), True), L("handempty", (), True))),
    ),
)  # fmt: skip
"""The hand-written blocks world with spots: the textbook four operators."""

RENAME = {"is_stacked_on": "on", "is_occupying_spot": "on-spot", "is_clear_from_top": "clear", "is_spot_empty": "free"}


def cell(n: int) -> tuple[Header, list[str], dict[str, Pose]]:
    spots = {f"spot_{i + 1}": Pose((0.25 + 0.1 * (i % 6), -0.3 + 0.1 * (i // 6), 0.0)) for i in range(n)}
    nodes = [Node("gripper", "gripper")]
    nodes += [Node(f"cube_{i}", "cube", (0.05, 0.05, 0.05)) for i in range(n)]
    nodes += [Node(s, "spot", (0.08, 0.08, 0.0)) for s in spots]
    return Header(0.0, tuple(nodes), FrozenMap(spots)), [f"cube_{i}" for i in range(n)], spots


def arrangement(header: Header, cubes: list[str], spots: dict[str, Pose], rng: np.random.Generator) -> Scene:
    stacks: dict[str, list[str]] = {s: [] for s in spots}
    names = list(spots)
    for cube in rng.permutation(cubes):
        stacks[names[int(rng.integers(0, max(1, len(names) // 2)))]].append(str(cube))
    poses = {"gripper": Pose((0.3, 0.0, 0.4), (1.0, 0.0, 0.0, 0.0))}
    for spot, stack in stacks.items():
        x, y, _ = spots[spot].position
        for level, cube in enumerate(stack):
            poses[cube] = Pose((x, y, 0.025 + 0.05 * level))
    return Scene("bench", header, Observation(0.0, FrozenMap(poses), False))


def blocks_task(problem: Problem) -> PlanningTask:
    def fact(f: Fact) -> Fact | None:
        if f.label in RENAME:
            return Fact(RENAME[f.label], f.args, f.negated)
        if f.label == "is_gripper_empty":
            return Fact("handempty", (), f.negated)
        return None

    objects = tuple((o, "block" if t == "cube" else t) for o, t in problem.objects if t in ("cube", "spot"))
    init = tuple(sorted(x for f in problem.init if (x := fact(f)) is not None))
    goal = tuple(sorted(x for f in problem.goal if (x := fact(f)) is not None))
    return make_task(BLOCKS, Problem(problem.name, "blocks", objects, init, goal))


def timed(task: PlanningTask, planner: str, timeout_s: float) -> float | None:
    result = get_planner(planner).solve(task, timeout_s)
    return result.time_s if result.status == PlanStatus.SOLVED else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sizes", type=int, nargs="+", default=[3, 5, 10, 15, 20, 30])
    parser.add_argument("--pairs", type=int, default=3)
    parser.add_argument("--timeout-s", type=float, default=60.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        header, poses = paper_cell()
        teacher = KinematicTeacher(header, poses)
        teach_paper_skills(teacher)
        write_log(Path(folder) / "teach.jsonl", header, teacher.records)
        learn_into_library([Path(folder) / "teach.jsonl"], Path(folder) / "lib")
        skills = load_library(Path(folder) / "lib").skills
    rng = np.random.default_rng(7)
    print(f"{'cubes':>5} {'planner':>14} {'learned s':>10} {'hand s':>10} {'ratio':>6}  solved")
    for n in args.sizes:
        header, cubes, spots = cell(n)
        tasks = []
        for _ in range(args.pairs):
            init = scene_network(arrangement(header, cubes, spots, rng))
            goal = scene_network(arrangement(header, cubes, spots, rng))
            domain = assembled_domain(assemble(skills), init, default_predicates())
            learned = make_task(domain, build_problem(domain, init, goal_from_network(goal, init, domain)))
            tasks.append((learned, blocks_task(learned.problem)))
        for planner in ("fast-downward", "pyperplan"):
            ours = [timed(t, planner, args.timeout_s) for t, _ in tasks]
            hand = [timed(h, planner, args.timeout_s) for _, h in tasks]
            both = [(a, b) for a, b in zip(ours, hand, strict=True) if a is not None and b is not None]
            if both:
                a, b = statistics.median(x for x, _ in both), statistics.median(y for _, y in both)
                print(f"{n:>5} {planner:>14} {a:>10.3f} {b:>10.3f} {a / b:>6.2f}  {len(both)}/{len(tasks)}")
            else:
                print(f"{n:>5} {planner:>14} {'-':>10} {'-':>10} {'-':>6}  0/{len(tasks)}")


if __name__ == "__main__":
    main()
