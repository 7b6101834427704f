"""The validation campaign of the paper's section 4, run end to end: demonstrate, learn, plan, check, execute.

1. **Demonstrate.** Each simulated volunteer (:mod:`onedemo.study.volunteers`) performs their script in the
   physics cell; the virtual teacher records a noisy 30 Hz log.
2. **Learn.** For every *variant* — the paper's method, the paper's method with automatic segmentation at the
   gripper events, and the ablations of the paper's Table 2 — each log becomes a domain of skills.
3. **Plan.** Every arrangement left by a volunteer is an init and a goal: N² − N problems, each posed to every
   domain. Planning is :func:`onedemo.planning.session.plan_task` (Fast Downward by default, each plan validated
   by unified-planning against the emitted PDDL; a missing plan is diagnosed).
4. **Check.** A found plan is translated into the independent reference model (:mod:`onedemo.study.reference`)
   and validated there.
5. **Execute.** The generated DRL program runs in the physics cell through the restricted interpreter, every
   step's preconditions and effects checked on the live network, and the final network is judged against the
   goal (:func:`onedemo.app.simulate.simulate_folder`, the code of ``onedemo simulate``). Each program runs
   twice: *open loop*, exactly as written (every frame pose predicted at planning time), and *closed loop*,
   each skill's frame poses read from the cell just before the skill runs, as a camera in the loop would
   give them (``ExecutorConfig.live_frames``). Open loop accumulates the small placement errors of every
   step; closed loop shows what remains when perception corrects them.

Plans are optimal (A* with LM-cut) by default: on three cubes the search costs nothing next to starting the
planner, and the shortest program is the one a user wants executed; ``optimal=False`` asks for ``lama-first``.

Planner calls are keyed by their PDDL text and executions by their program and init scene, so identical work
(a domain repeated across volunteers, an ablation that changes no PDDL) is done once. Unique jobs run in a
process pool of ``jobs`` workers; results are gathered in a fixed order, so a seed gives the same report.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from onedemo.app.learn import learn_segments
from onedemo.app.plan import render_plan_folder
from onedemo.demo.log import DemoLog, read_log
from onedemo.demo.segment import Segment, run_network, segments
from onedemo.jsonfile import dumps
from onedemo.planning.assembly import Assembly, assemble
from onedemo.planning.pddl import Domain
from onedemo.planning.session import PlanReport, assembled_domain, plan_task, task_between
from onedemo.scene.files import Scene, scene_network
from onedemo.scene.predicates import PredicateSet, default_predicates
from onedemo.skill.model import Skill
from onedemo.study.arrangement import Arrangement, scene_of
from onedemo.study.reference import check_plan, classify
from onedemo.study.results import (
    STUDY_PLANNER,
    VARIANTS,
    CampaignResult,
    Demonstration,
    Outcome,
    Variant,
    predicates_of,
)
from onedemo.study.volunteers import Action, Volunteer, make_volunteers

T = TypeVar("T")
R = TypeVar("R")


def demonstrate(volunteer: Volunteer, folder: Path, rng: np.random.Generator) -> Demonstration:
    """Performs a volunteer's script in the physics cell and writes their log."""
    from onedemo.sim.cell import Cell
    from onedemo.sim.demonstrator import VirtualTeacher

    teacher = VirtualTeacher(Cell.from_scene(scene_of(volunteer.start)), rng)
    for action in volunteer.script:
        _perform(teacher, action)
        teacher.idle(float(rng.uniform(0.3, 1.0)))
    path = teacher.write(folder / f"volunteer_{volunteer.index}.jsonl")
    log = read_log(path)
    return Demonstration(volunteer, str(path), sum(s.t_stop_s - s.t_start_s for s in segments(log)))


def _perform(teacher: Any, action: Action) -> None:
    if action.verb == "pick":
        teacher.pick(action.obj)
    elif action.verb == "place":
        teacher.place(action.target)
    else:
        teacher.pick_and_place(action.obj, action.target)


def learn(
    log: DemoLog, variant: Variant, cache: dict[tuple[str, bool, bool], list[Segment]] | None = None
) -> list[Skill]:
    """The skills a variant learns from one log (segments shared through ``cache`` between variants)."""
    key = (log.source, variant.hysteresis, variant.split)
    cache = {} if cache is None else cache
    if key not in cache:
        cache[key] = segments(log, predicates_of(variant), split=variant.split)
    return learn_segments(cache[key], method=variant.method)


def spurious_flips(log: DemoLog, predicates: PredicateSet, window_s: float = 0.5) -> int:
    """Triplets that appear or vanish and change back within ``window_s``: chatter, not events."""
    last_change: dict[Any, float] = {}
    previous: frozenset[Any] | None = None
    flips = 0
    for i, network in run_network(log, predicates):
        t = log.records[i].t_s
        if previous is not None:
            for triplet in network.facts ^ previous:
                if triplet in last_change and t - last_change[triplet] <= window_s:
                    flips += 1
                last_change[triplet] = t
        previous = network.facts
    return flips


_WORK: list[Any] = []
"""The items of the running pool map; forked workers inherit them and receive only indices (the items hold
read-only mappings, which do not pickle)."""


def _call(args: tuple[Callable[[Any], Any], int]) -> Any:
    fn, index = args
    return fn(_WORK[index])


def _pool_map(fn: Callable[[T], R], items: Sequence[T], jobs: int, tick: Callable[[], None]) -> list[R]:
    """``map`` over a pool of ``jobs`` forked workers (in-process for one), results in input order."""
    if jobs <= 1 or len(items) <= 1:
        out = []
        for item in items:
            out.append(fn(item))
            tick()
        return out
    import multiprocessing

    _WORK[:] = list(items)
    try:
        with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("fork")) as pool:
            results = []
            for result in pool.map(_call, [(fn, i) for i in range(len(items))], chunksize=2):
                results.append(result)
                tick()
            return results
    finally:
        _WORK.clear()


def _demonstrate_job(
    args: tuple[Volunteer, Path, int, tuple[Variant, ...]],
) -> tuple[Demonstration, dict[str, list[Skill]], dict[str, int]]:
    """One volunteer demonstrates; every variant learns from the log; the log's spurious flips are counted."""
    person, folder, seed, variants = args
    demonstration = demonstrate(person, folder, np.random.default_rng([seed, person.index]))
    log = read_log(demonstration.log)
    cache: dict[tuple[str, bool, bool], list[Segment]] = {}
    skills = {v.name: learn(log, v, cache) for v in variants}
    flips = {
        "with_hysteresis": spurious_flips(log, default_predicates()),
        "without_hysteresis": spurious_flips(log, default_predicates().without_hysteresis()),
    }
    return demonstration, skills, flips


def _plan_job(args: tuple[Any, str, bool]) -> tuple[Any, Any, Any]:
    task, planner, optimal = args
    return plan_task(task, planner, optimal=optimal, validator="replay")  # checked again in the reference model


def _reference_job(args: tuple[tuple[tuple[Skill, tuple[str, ...]], ...], Arrangement, Arrangement]) -> Any:
    steps, init, goal = args
    return check_plan(steps, init, goal)


Run = tuple[bool, str, int | None]
"""Goal reached; why not; the step that failed."""


def _execute_job(args: tuple[PlanReport, Scene, Scene, tuple[Skill, ...], bool]) -> tuple[Run, Run | None]:
    """Writes the plan folder of ``onedemo plan`` and runs it open loop, then (when asked) closed loop."""
    from onedemo.app.simulate import simulate_folder
    from onedemo.sim.executor import ExecutorConfig

    report, init, goal, skills, closed_loop = args
    files = render_plan_folder(report, init, goal)
    runs: list[Run] = []
    with tempfile.TemporaryDirectory(prefix="onedemo-study-") as tmp:
        for name, text in files.items():
            (Path(tmp) / name).write_text(text, encoding="utf-8")
        for live in (False, True) if closed_loop else (False,):
            result = simulate_folder(tmp, skills, ExecutorConfig(live_frames=live), images=False)
            if result.reached:
                runs.append((True, "", None))
            elif not result.execution.ok:
                runs.append((False, result.execution.reason, result.execution.failed_step))
            else:
                runs.append((False, "the program ran but the goal does not hold: " + " ".join(result.unmet), None))
    return runs[0], runs[1] if closed_loop else None


def run_campaign(
    n: int,
    seed: int,
    folder: Path,
    jobs: int = 1,
    variants: Iterable[str] | None = None,
    planner: str = STUDY_PLANNER,
    progress: Callable[[str, int], Callable[[], None]] | None = None,
    optimal: bool = True,
) -> CampaignResult:
    """Runs the whole campaign.

    Args:
        n: Number of volunteers (N² − N problems).
        seed: Seed of everything random (volunteers, arrangements, human variation, camera noise).
        folder: Where logs go.
        jobs: Worker processes for planning, checking and execution.
        variants: Names of the variants to run (all when ``None``).
        planner: The planner's registry name.
        progress: ``progress(stage, total)`` returns a callable ticked once per finished job.
        optimal: Optimal plans (A* with LM-cut) rather than ``lama-first``.

    Returns:
        The result (``seconds`` holds the wall time of each stage).
    """
    clock = _Clock()
    rng = np.random.default_rng(seed)
    chosen = tuple(v for v in VARIANTS if variants is None or v.name in set(variants))
    tick_factory = progress or (lambda stage, total: lambda: None)
    volunteers = make_volunteers(n, rng)
    folder.mkdir(parents=True, exist_ok=True)
    learnt = _pool_map(
        _demonstrate_job,
        [(person, folder, seed, chosen) for person in volunteers],
        jobs,
        tick_factory("demonstrating, learning", len(volunteers)),
    )
    demonstrations = [d for d, _, _ in learnt]
    skills = {(v.name, d.volunteer.index): learnt_skills[v.name] for d, learnt_skills, _ in learnt for v in chosen}
    flips = {key: sum(f[key] for _, _, f in learnt) for key in ("with_hysteresis", "without_hysteresis")}
    arrangements = [v.left for v in volunteers]
    scenes = [scene_of(a, source=f"arrangement_{i + 1}") for i, a in enumerate(arrangements)]
    problems = [(i, j) for i in range(n) for j in range(n) if i != j]
    clock.lap("demonstrating, learning")

    # plan: one job per distinct (domain, problem) text
    pairs: list[tuple[Variant, int, int, int]] = [
        (v, d.volunteer.index, i, j) for v in chosen for d in demonstrations for i, j in problems
    ]
    tasks: dict[tuple[str, str], Any] = {}
    task_of: list[tuple[str, str]] = []
    assemblies: list[Any] = []
    inits: list[Any] = []
    networks = [scene_network(scene, default_predicates()) for scene in scenes]
    domains: dict[tuple[str, int], tuple[Assembly, Domain]] = {}
    for name, volunteer in skills:
        assembly = assemble(skills[(name, volunteer)])
        domains[(name, volunteer)] = (assembly, assembled_domain(assembly, networks[0], default_predicates()))
    for variant, volunteer, i, j in pairs:
        assembly, domain = domains[(variant.name, volunteer)]
        init_network = networks[i]
        task = task_between(domain, init_network, networks[j], scenes[j].source)
        key = (task.domain_pddl, task.problem_pddl)
        tasks.setdefault(key, task)
        task_of.append(key)
        assemblies.append(assembly)
        inits.append(init_network)
    keys = sorted(tasks)
    clock.lap("posing problems")
    planned = dict(
        zip(
            keys,
            _pool_map(
                _plan_job, [(tasks[k], planner, optimal) for k in keys], jobs, tick_factory("planning", len(keys))
            ),
            strict=True,
        )
    )
    clock.lap("planning")
    outcomes: list[Outcome] = []
    reports: list[PlanReport | None] = []
    for (variant, volunteer, i, j), key, assembly, init_network in zip(pairs, task_of, assemblies, inits, strict=True):
        result, validation, diagnosis = planned[key]
        report = PlanReport(tasks[key], assembly, init_network, result, validation, diagnosis)
        outcome = Outcome(variant.name, volunteer, i + 1, j + 1)
        if report.is_solved:
            by_name = {s.name: s for s in assembly.skills}
            outcome.planned = True
            outcome.steps = len(result.steps)
            outcome.plan = tuple(s.pddl() for s in result.steps)
            outcome.move_steps = sum(classify(by_name[s.skill]).kind == "move" for s in result.steps)
            reports.append(report)
        else:
            outcome.reason = report.reason
            outcome.missing = tuple(m.words + " — " + m.demonstrate for m in (diagnosis.missing if diagnosis else ()))
            reports.append(None)
        outcomes.append(outcome)

    # check in the reference model and execute in physics: one job per distinct plan / program
    checks: dict[Any, Any] = {}
    runs: dict[Any, Any] = {}
    check_of: list[Any] = []
    run_of: list[Any] = []
    closed_loop: set[Any] = set()
    texts: dict[int, str] = {}
    for (variant, _, i, j), key, outcome, found in zip(pairs, task_of, outcomes, reports, strict=True):
        if found is None:
            check_of.append(None)
            run_of.append(None)
            continue
        report = found
        by_name = {s.name: s for s in report.assembly.skills}
        steps = tuple((by_name[s.skill], s.original_args) for s in report.result.steps)
        ckey = (tuple(outcome.plan), tuple(classify(s).actions for s, _ in steps), i, j)
        checks.setdefault(ckey, (steps, arrangements[i], arrangements[j]))
        check_of.append(ckey)
        used = tuple(sorted({by_name[s.skill] for s in report.result.steps}, key=lambda s: s.name))
        # the program is a function of the task (hence the plan), the two scenes and the used skills' records
        for skill in used:
            if id(skill) not in texts:
                texts[id(skill)] = dumps(skill.to_json())
        rkey = (key, i, j, tuple(texts[id(skill)] for skill in used))
        runs.setdefault(rkey, (report, scenes[i], scenes[j], used))
        if variant.closed_loop:
            closed_loop.add(rkey)
        run_of.append(rkey)
    check_keys = sorted(checks, key=repr)
    clock.lap("classifying plans")
    checked = dict(
        zip(
            check_keys,
            _pool_map(
                _reference_job, [checks[k] for k in check_keys], jobs, tick_factory("checking plans", len(check_keys))
            ),
            strict=True,
        )
    )
    clock.lap("checking plans")
    run_keys = sorted(runs)
    ran = dict(
        zip(
            run_keys,
            _pool_map(
                _execute_job,
                [(*runs[k], k in closed_loop) for k in run_keys],
                jobs,
                tick_factory("executing in physics", len(run_keys)),
            ),
            strict=True,
        )
    )
    clock.lap("executing in physics")
    wanted = {v.name: v.closed_loop for v in chosen}
    for outcome, ckey, rkey in zip(outcomes, check_of, run_of, strict=True):
        if ckey is None:
            outcome.executed_closed_loop = False if wanted[outcome.variant] else None
            continue
        check = checked[ckey]
        outcome.valid = check.valid
        (reached, reason, failed_step), closed = ran[rkey]
        outcome.executed = reached
        outcome.failed_step = failed_step
        if wanted[outcome.variant] and closed is not None:
            outcome.executed_closed_loop, outcome.closed_loop_reason = closed[0], closed[1]
        reasons = [r for r in (("" if check.valid else check.reason), reason) if r]
        outcome.reason = "; ".join(reasons)
    counts = {
        "planner_calls": len(keys),
        "reference_checks": len(check_keys),
        "executions": len(run_keys) + len(closed_loop),
    }
    return CampaignResult(
        volunteers, demonstrations, skills, outcomes, flips, chosen, counts, clock.seconds, planner, optimal
    )


class _Clock:
    """Wall time per stage."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}
        self._last = time.perf_counter()

    def lap(self, stage: str) -> None:
        now = time.perf_counter()
        self.seconds[stage] = round(now - self._last, 2)
        self._last = now
