"""What refinement does to the repeating volunteers' domains: fewer actions, and planning time.

The paper (section 4) remarks that a skill demonstrated again only widens the planner's branching. The study's
repeating volunteers (#3 and #6 of seed 0) take a tower apart and unstack several times. This bench has them
demonstrate in the physics cell exactly as the campaign does, learns their logs with the default method with
and without refinement (a further demonstration of a known skill refining it, or a copy of it), assembles each
domain as the planner sees it (skills equal up to renaming merged), and plans every one of the N² − N problems
between the arrangements the volunteers leave, with the study's planner. It prints the number of actions and
the total planning time of each, and the ratio refined / copies, both measured in this run. Run:
``.venv/bin/python bench/bench_refinement.py [--volunteers 8] [--seed 0]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import tempfile
import time
from pathlib import Path

import numpy as np

from onedemo.app.campaign.demonstration import demonstrate
from onedemo.app.learn import learn_segments
from onedemo.demo.log import read_log
from onedemo.demo.segment import segments
from onedemo.planning.assembly import assemble
from onedemo.planning.session import assembled_domain, plan_task, task_between
from onedemo.scene.files import scene_network
from onedemo.scene.predicates import default_predicates
from onedemo.skill.conditions import DEFAULT
from onedemo.study.arrangement import scene_of
from onedemo.study.results import STUDY_PLANNING
from onedemo.study.volunteers import make_volunteers


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--volunteers", type=int, default=8)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    volunteers = make_volunteers(args.volunteers, np.random.default_rng(args.seed))
    networks = [scene_network(scene_of(v.left)) for v in volunteers]
    copies = dataclasses.replace(DEFAULT, refine=False)
    print(f"{'volunteer':>9} {'method':>10} {'skills':>6} {'actions':>7} {'solved':>6} {'plan s':>7}")
    with tempfile.TemporaryDirectory() as folder:
        for volunteer in (v for v in volunteers if v.style == "repeats"):
            rng = np.random.default_rng([args.seed, volunteer.index])
            log = read_log(demonstrate(volunteer, Path(folder), rng).log)
            times = {}
            warm = assemble(learn_segments(segments(log)))  # the first planner call pays for imports: not timed
            plan_task(
                task_between(
                    assembled_domain(warm, networks[0], default_predicates()), networks[0], networks[1], "goal"
                ),
                STUDY_PLANNING,
            )
            for label, method in (("refined", DEFAULT), ("copies", copies)):
                skills = learn_segments(segments(log), method=method)
                assembly = assemble(skills)
                solved, started = 0, time.perf_counter()
                for i, init in enumerate(networks):
                    domain = assembled_domain(assembly, init, default_predicates())
                    for j, goal in enumerate(networks):
                        if i != j:
                            task = task_between(domain, init, goal, "goal")
                            result = plan_task(task, STUDY_PLANNING).result
                            solved += result.steps != () or result.status.value == "solved"
                times[label] = time.perf_counter() - started
                print(
                    f"{'#' + str(volunteer.index):>9} {label:>10} {len(skills):>6} {len(assembly.skills):>7} "
                    f"{solved:>6} {times[label]:>7.2f}"
                )
            print(f"{'':>9} refined / copies planning time: {times['refined'] / times['copies']:.2f}")


if __name__ == "__main__":
    main()
