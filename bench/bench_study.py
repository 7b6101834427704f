"""The campaign's costs: Fast Downward per task two ways, and (with ``--full``) the whole study by stage.

1. **Planner calls.** The campaign's tasks (every domain of a few seeded volunteers against every problem) are
   solved by ``fast-downward-driver`` — Fast Downward's translator in this process, then its search binary —
   and, as the reference in the same run, by Fast Downward's own driver script in a subprocess (one Python
   start for the driver and one for the translator per task), both A* with LM-cut. The table gives the mean
   time per task and the ratio; the plans must agree in length.
2. **The whole study** (``--full``): ``run_campaign`` (8 volunteers, seed 0, 2 worker processes) with the wall time
   of every stage, its workers started by ``--start-method`` (``fork`` by default, or ``spawn``).
3. **Against another checkout** (``--versus DIR``, e.g. the commit before the arm): ``onedemo study --jobs 2``
   (``--quick`` with ``--quick``) run by this tree and by ``DIR`` alternately, ``--repeat`` times each, each in
   a fresh interpreter with its own ``src`` first on the path; the table gives every run's wall time and
   processor time (its own and its workers', from ``getrusage``) and the ratios of the sides' medians, with
   this tree's stages (``run.json``), and says whether the two ``report.json`` agree. On a machine shared with
   other work the processor time is the fairer measure; wall time is what a user waits.

Run: ``.venv/bin/python bench/bench_study.py [--volunteers 3] [--full [--start-method spawn]]``, or
``.venv/bin/python bench/bench_study.py --versus /tmp/prearm [--quick] [--repeat 2]``.
"""

from __future__ import annotations

import argparse
import importlib.resources
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from onedemo.app.campaign import START_METHODS, CampaignOptions, EngineOptions, run_campaign
from onedemo.app.campaign.demonstration import VolunteerJob, demonstrate_and_learn
from onedemo.planning.assembly import assemble
from onedemo.planning.planners import get_planner
from onedemo.planning.session import assembled_domain, task_between
from onedemo.planning.task import PlanningTask
from onedemo.scene.files import scene_network
from onedemo.scene.predicates import default_predicates
from onedemo.study.arrangement import scene_of
from onedemo.study.results import VARIANTS
from onedemo.study.volunteers import make_volunteers


def campaign_tasks(n: int) -> list[PlanningTask]:
    """Every domain of ``n`` volunteers (the paper's method) against every problem of their arrangements."""
    volunteers = make_volunteers(n, np.random.default_rng(0))
    scenes = [scene_of(v.left) for v in volunteers]
    networks = [scene_network(s, default_predicates()) for s in scenes]
    tasks = []
    for person in volunteers:
        learnt = demonstrate_and_learn(VolunteerJob(person, 0, (VARIANTS[0],)))
        assembly = assemble(learnt.skills[VARIANTS[0].name])
        domain = assembled_domain(assembly, networks[0], default_predicates())
        tasks += [
            task_between(domain, networks[i], networks[j], scenes[j].source)
            for i in range(n)
            for j in range(n)
            if i != j
        ]
    return tasks


def driver_script(task: PlanningTask) -> int:
    """Plan length from Fast Downward's own driver run as a script (the reference); -1 without a plan."""
    driver = importlib.resources.files("up_fast_downward").joinpath("downward/fast-downward.py")
    with tempfile.TemporaryDirectory(prefix="bench-fd-") as tmp:
        folder = Path(tmp)
        (folder / "domain.pddl").write_text(task.domain_pddl)
        (folder / "problem.pddl").write_text(task.problem_pddl)
        cmd = [sys.executable, str(driver), "domain.pddl", "problem.pddl", "--search", "astar(lmcut())"]
        subprocess.run(cmd, cwd=folder, capture_output=True, check=False)
        plan = folder / "sas_plan"
        if not plan.exists():
            return -1
        return sum(line.startswith("(") for line in plan.read_text().splitlines())


def study_run(tree: Path, out: Path, quick: bool) -> tuple[float, float]:
    """Wall and processor seconds of ``onedemo study --jobs 2`` run by the checkout ``tree`` into ``out``."""
    env = {**os.environ, "PYTHONPATH": str(tree / "src"), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    cmd = [sys.executable, "-m", "onedemo", "study", "--jobs", "2", "--out", str(out), "-q", *(["--quick"] * quick)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(cmd, cwd=tree, env=env, check=True, capture_output=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def versus(reference: Path, quick: bool, repeat: int) -> None:
    """The study by this tree and by ``reference``, alternately (see the module docstring, 3.)."""
    here = Path(__file__).resolve().parents[1]
    sides = {"this tree": here, "reference": reference.resolve()}
    runs: dict[str, list[tuple[float, float]]] = {name: [] for name in sides}
    with tempfile.TemporaryDirectory(prefix="bench-study-") as tmp:
        for i in range(repeat):
            for name, tree in sides.items():
                runs[name].append(study_run(tree, Path(tmp) / f"{name.replace(' ', '_')}{i}", quick))
        reports = {name: (Path(tmp) / f"{name.replace(' ', '_')}0" / "report.json").read_bytes() for name in sides}
        stages = json.loads((Path(tmp) / "this_tree0" / "run.json").read_text()).get("seconds", {})
    print(f"`onedemo study{' --quick' * quick} --jobs 2`, {repeat} run(s) of each side, alternately")
    print("| side | wall s | processor s |")
    print("|---|---|---|")
    for name, values in runs.items():
        walls = ", ".join(f"{w:.0f}" for w, _ in values)
        cpus = ", ".join(f"{c:.0f}" for _, c in values)
        print(f"| {name} | {walls} | {cpus} |")
    wall = statistics.median(w for w, _ in runs["this tree"]) / statistics.median(w for w, _ in runs["reference"])
    cpu = statistics.median(c for _, c in runs["this tree"]) / statistics.median(c for _, c in runs["reference"])
    print(f"ratio this tree / reference (medians): wall {wall:.2f}, processor {cpu:.2f}")
    print("this tree's stages (wall s, first run): " + ", ".join(f"{k} {v:.0f}" for k, v in stages.items()))
    same = reports["this tree"] == reports["reference"]
    print(f"report.json: {'the same bytes' if same else 'different'} on both sides")


def main() -> None:
    """Prints the tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--volunteers", type=int, default=3)
    parser.add_argument("--full", action="store_true", help="also run the whole study (about 4 minutes)")
    parser.add_argument("--start-method", choices=START_METHODS, default="fork", help="workers of the whole study")
    parser.add_argument("--versus", type=Path, help="another onedemo checkout: the study by both, side by side")
    parser.add_argument("--quick", action="store_true", help="with --versus: the --quick campaign")
    parser.add_argument("--repeat", type=int, default=1, help="with --versus: runs of each side (1)")
    args = parser.parse_args()
    if args.versus is not None:
        versus(args.versus, args.quick, max(1, args.repeat))
        return
    with tempfile.TemporaryDirectory(prefix="bench-study-") as tmp:
        tasks = campaign_tasks(args.volunteers)
        planner = get_planner("fast-downward-driver")
        planner.solve(tasks[0], 60.0, optimal=True)  # imports the translator once, outside the timing
        start = time.perf_counter()
        ours = [len(planner.solve(t, 60.0, optimal=True).steps) or -1 for t in tasks]
        in_process = (time.perf_counter() - start) / len(tasks)
        start = time.perf_counter()
        reference = [driver_script(t) for t in tasks]
        script = (time.perf_counter() - start) / len(tasks)
        if ours != reference:
            raise SystemExit("the two ways of running Fast Downward disagree on plan lengths")
        print(f"{len(tasks)} campaign tasks, A* with LM-cut, same plan lengths both ways")
        print("| way | ms per task |")
        print("|---|---|")
        print(f"| translator in process + search binary | {1000 * in_process:.1f} |")
        print(f"| Fast Downward's driver script (reference) | {1000 * script:.1f} |")
        print(f"speed-up: {script / in_process:.1f}x")
        if args.full:
            start = time.perf_counter()
            engine = EngineOptions(jobs=2, start_method=args.start_method)
            result = run_campaign(0, Path(tmp) / "logs", CampaignOptions(volunteers=8), engine)
            total = time.perf_counter() - start
            print("| stage | s |")
            print("|---|---|")
            for stage, seconds in result.seconds.items():
                print(f"| {stage} | {seconds:.0f} |")
            print(
                f"| whole study (8 volunteers, 448 problems, {len(result.variants)} variants, "
                f"{args.start_method}) | {total:.0f} |"
            )


if __name__ == "__main__":
    main()
