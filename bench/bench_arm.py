"""The physics cell with the M0609 and its friction gripper: physics steps per second and real-time factor.

One workload on the paper's cell, run with the arm of this tree and, side by side in the same run, with another
checkout of onedemo (``--reference DIR``, e.g. a checkout of the commit before the arm, whose cell has the
floating mocap gripper and the weld grasp): the gripper picks red from spot_2, carries it over the tower to
spot_3, puts it down, and brings it back, ``--cycles`` times (straight moves at 0.25 m/s, the inverse kinematics
of every move and the contact checks included), then the physics stands still for ``--idle`` seconds. Each side
runs in a fresh interpreter (``python -c``) with its own ``src`` first on the path, one after the other on one
core; the table gives simulated seconds, wall seconds, processor seconds (the machine may be shared: processor
time is what the cell itself costs), physics steps per wall second and the real-time factor against both clocks,
and the ratio of the two sides (``--repeat N`` runs the sides alternately N times and keeps each side's fastest
run). Run ``python bench/bench_arm.py --reference /tmp/main``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

WORKLOAD = r"""
import json, sys, time
from onedemo.geometry import TOOL_DOWN, Pose
from onedemo.scene.cells import paper_cell
from onedemo.sim.cell import Cell

cycles, idle = int(sys.argv[1]), float(sys.argv[2])
cell = Cell(*paper_cell())
start, cpu = time.perf_counter(), time.process_time()
for _ in range(cycles):
    for source, target in (((0.40, 0.0), (0.40, 0.15)), ((0.40, 0.15), (0.40, 0.0))):
        above, grasp = Pose((*source, 0.20), TOOL_DOWN), Pose((*source, 0.025), TOOL_DOWN)
        cell.move_gripper(above, 0.25)
        cell.move_gripper(grasp, 0.25)
        cell.close_gripper()
        cell.wait(0.3)
        cell.move_gripper(above, 0.25)
        cell.move_gripper(Pose((*target, 0.20), TOOL_DOWN), 0.25)
        cell.move_gripper(Pose((*target, 0.027), TOOL_DOWN), 0.25)
        cell.open_gripper()
        cell.wait(0.3)
        cell.move_gripper(Pose((*target, 0.20), TOOL_DOWN), 0.25)
moving, moving_cpu = time.perf_counter() - start, time.process_time() - cpu
moved = cell.t_s
cell.wait(idle)
total, total_cpu = time.perf_counter() - start, time.process_time() - cpu
print(json.dumps({"moved_s": moved, "moving_wall_s": moving, "moving_cpu_s": moving_cpu, "idle_s": cell.t_s - moved,
                  "idle_wall_s": total - moving, "idle_cpu_s": total_cpu - moving_cpu,
                  "timestep_s": cell.model.opt.timestep, "red": list(cell.object_pose("red").position)}))
"""


def run(tree: Path, cycles: int, idle: float) -> dict[str, float]:
    """The workload in a fresh interpreter with ``tree/src`` first on the path."""
    env = {**os.environ, "PYTHONPATH": str(tree / "src"), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    out = subprocess.run(
        [sys.executable, "-c", WORKLOAD, str(cycles), str(idle)], env=env, check=True, capture_output=True, text=True
    )
    result: dict[str, float] = json.loads(out.stdout.strip().splitlines()[-1])
    return result


def main() -> None:
    """Prints the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, help="another onedemo checkout, e.g. the floating-gripper cell")
    parser.add_argument("--cycles", type=int, default=3, help="pick-and-place round trips (3)")
    parser.add_argument("--idle", type=float, default=20.0, help="seconds of physics standing still (20)")
    parser.add_argument("--repeat", type=int, default=1, help="runs of each side, alternately; the fastest kept (1)")
    args = parser.parse_args()
    here = Path(__file__).resolve().parents[1]
    sides = [("this tree (arm, friction gripper)", here)]
    if args.reference is not None:
        sides.append(("reference", args.reference.resolve()))
    best: dict[str, dict[str, float]] = {}
    for _ in range(max(1, args.repeat)):
        for name, tree in sides:
            r = run(tree, args.cycles, args.idle)
            if (
                name not in best
                or r["moving_cpu_s"] + r["idle_cpu_s"] < best[name]["moving_cpu_s"] + best[name]["idle_cpu_s"]
            ):
                best[name] = r
    print(
        f"{'cell':<36} {'workload':<9} {'sim s':>6} {'wall s':>7} {'cpu s':>6} "
        f"{'steps/cpu s':>11} {'× real (wall)':>14} {'× real (cpu)':>13}"
    )
    rates: dict[str, list[tuple[float, float]]] = {}
    for name, _tree in sides:
        r = best[name]
        for label, sim_s, wall_s, cpu_s in (
            ("moving", r["moved_s"], r["moving_wall_s"], r["moving_cpu_s"]),
            ("idle", r["idle_s"], r["idle_wall_s"], r["idle_cpu_s"]),
        ):
            steps = sim_s / r["timestep_s"] / cpu_s
            rates.setdefault(label, []).append((sim_s / wall_s, sim_s / cpu_s))
            print(
                f"{name:<36} {label:<9} {sim_s:6.2f} {wall_s:7.2f} {cpu_s:6.2f} "
                f"{steps:11.0f} {sim_s / wall_s:14.1f} {sim_s / cpu_s:13.1f}"
            )
    if len(sides) == 2:
        for label, (mine, reference) in sorted(rates.items()):
            print(
                f"ratio of real-time factors, {label}: arm / reference = {mine[0] / reference[0]:.2f} (wall), "
                f"{mine[1] / reference[1]:.2f} (processor)"
            )


if __name__ == "__main__":
    main()
