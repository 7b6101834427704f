"""The campaign's first stage: each volunteer demonstrates in the physics cell, and every variant learns.

A volunteer (:mod:`onedemo.study.volunteers`) performs their script with the virtual teacher of
:mod:`onedemo.sim.demonstrator`, idling a random 0.3–1 s between segments, and the teacher writes a noisy 30 Hz
log, written in a temporary folder of the worker and sent back as bytes (a worker on another machine needs no
access to the report's folder: the campaign writes the logs). The log is read back, cut into segments once per
way of cutting it (with or without hysteresis, split at the gripper events or not) and each variant learns its
skills from its cut with :func:`onedemo.app.learn.learn_segments`. The log's *spurious flips* (a triplet that
changes and changes back within half a second: chatter, not an event) are counted with and without hysteresis.
The randomness of a volunteer's demonstration is seeded by the campaign's seed and the volunteer's index, so it
does not depend on which worker runs it.
"""

from __future__ import annotations

import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from onedemo.app.campaign.pool import WorkerPool, run_jobs
from onedemo.app.learn import learn_segments
from onedemo.demo.log import DemoLog, read_log
from onedemo.demo.segment import Segment, run_network, segments
from onedemo.frozen import FrozenMap
from onedemo.scene.network import Triplet
from onedemo.scene.predicates import PredicateSet, default_predicates
from onedemo.skill.model import Skill
from onedemo.study.arrangement import scene_of
from onedemo.study.results import Demonstration, Variant, predicates_of
from onedemo.study.volunteers import Action, Volunteer

if TYPE_CHECKING:
    from onedemo.sim.demonstrator import VirtualTeacher

FLIP_WINDOW_S = 0.5
FLIP_COUNTS = ("with_hysteresis", "without_hysteresis")


@dataclass(frozen=True)
class VolunteerJob:
    """One volunteer to demonstrate, and the variants to learn from their log.

    Attributes:
        volunteer: Who demonstrates.
        seed: The campaign's seed.
        variants: The variants that learn from the log.
    """

    volunteer: Volunteer
    seed: int
    variants: tuple[Variant, ...]


@dataclass(frozen=True)
class Demonstrated:
    """What one volunteer's demonstration gave.

    Attributes:
        demonstration: The log and its duration.
        skills: Variant name → the skills learned.
        flips: ``with_hysteresis`` and ``without_hysteresis`` → spurious flips in the log.
        log: The log's bytes.
    """

    demonstration: Demonstration
    skills: FrozenMap[str, tuple[Skill, ...]]
    flips: FrozenMap[str, int]
    log: bytes = b""


def demonstrate_volunteers(
    volunteers: Sequence[Volunteer], folder: Path, seed: int, variants: tuple[Variant, ...], pool: WorkerPool
) -> tuple[Demonstrated, ...]:
    """Every volunteer demonstrates and every variant learns, one job per volunteer, in volunteer order.

    The logs are written into ``folder``, named as the workers named them.
    """
    folder.mkdir(parents=True, exist_ok=True)
    jobs = [VolunteerJob(person, seed, variants) for person in volunteers]
    labels = [f"volunteer {person.index}" for person in volunteers]
    out = []
    for done in run_jobs(pool, "demonstrating, learning", demonstrate_and_learn, jobs, labels):
        path = folder / Path(done.demonstration.log).name
        path.write_bytes(done.log)
        out.append(replace(done, demonstration=replace(done.demonstration, log=str(path)), log=b""))
    return tuple(out)


def demonstrate_and_learn(job: VolunteerJob) -> Demonstrated:
    """One volunteer demonstrates; every variant learns from the log; the log's spurious flips are counted."""
    with tempfile.TemporaryDirectory(prefix="onedemo-volunteer-") as tmp:
        rng = np.random.default_rng([job.seed, job.volunteer.index])
        demonstration = demonstrate(job.volunteer, Path(tmp), rng)
        log = read_log(demonstration.log)
        text = Path(demonstration.log).read_bytes()
    flips = {
        "with_hysteresis": spurious_flips(log, default_predicates()),
        "without_hysteresis": spurious_flips(log, default_predicates().without_hysteresis()),
    }
    return Demonstrated(demonstration, learn(log, job.variants), FrozenMap(flips), text)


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


def _perform(teacher: VirtualTeacher, action: Action) -> None:
    if action.verb == "pick":
        teacher.pick(action.obj)
    elif action.verb == "place":
        teacher.place(action.target)
    else:
        teacher.pick_and_place(action.obj, action.target)


def learn(log: DemoLog, variants: Sequence[Variant]) -> FrozenMap[str, tuple[Skill, ...]]:
    """Variant name → the skills it learns from one log; variants that cut the log alike share the segments."""
    cuts: dict[tuple[bool, bool], list[Segment]] = {}
    for variant in variants:
        key = (variant.hysteresis, variant.split)
        if key not in cuts:
            cuts[key] = segments(log, predicates_of(variant), split=variant.split)
    return FrozenMap((v.name, tuple(learn_segments(cuts[(v.hysteresis, v.split)], method=v.method))) for v in variants)


def spurious_flips(log: DemoLog, predicates: PredicateSet, window_s: float = FLIP_WINDOW_S) -> int:
    """Triplets that appear or vanish and change back within ``window_s``: chatter, not events."""
    last_change: dict[Triplet, float] = {}
    previous: frozenset[Triplet] | None = None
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
