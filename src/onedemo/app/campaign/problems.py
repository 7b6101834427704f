"""The campaign's problems: every arrangement a volunteer left is an init and a goal, posed to every domain.

With N volunteers there are N² − N ordered pairs (init, goal) of distinct left arrangements, and each is
posed to the domain every variant learned from every volunteer. A :class:`LearntDomain` is one such domain:
its skills assembled (merged up to parameter renaming) and written as a PDDL domain that declares the first
arrangement's classes as types, with each skill's reference kind and JSON record worked out once. A
:class:`ProblemJob` is one problem posed to one domain: the frozen record the problem's outcome is built from,
holding the keys of the shared work it needs (its planner call here; its check and execution once it has a
plan). Problems are listed variant by variant, volunteer by volunteer, init by init and goal by goal, the order
of the campaign's outcomes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from onedemo.app.campaign.demonstration import Demonstrated
from onedemo.app.campaign.jobs import CheckKey, RunKey, TaskKey
from onedemo.frozen import FrozenMap
from onedemo.jsonfile import dumps
from onedemo.planning.assembly import Assembly, assemble
from onedemo.planning.pddl import Domain
from onedemo.planning.session import assembled_domain, task_between
from onedemo.planning.task import PlanningTask
from onedemo.scene.files import Scene, scene_network
from onedemo.scene.network import SemanticNetwork
from onedemo.scene.predicates import default_predicates
from onedemo.skill.model import Skill
from onedemo.study.arrangement import Arrangement, scene_of
from onedemo.study.reference import Classification, classify
from onedemo.study.results import Variant
from onedemo.study.volunteers import Volunteer

DomainKey = tuple[str, int]
"""A variant's name and a volunteer's index."""


@dataclass(frozen=True)
class LearntDomain:
    """The domain one variant learned from one volunteer.

    Attributes:
        assembly: The assembled skills.
        domain: Their PDDL domain.
        skills: Skill name → the assembled skill.
        kinds: Skill name → what it does in the reference model.
        records: Skill name → its JSON record (part of an execution's key).
    """

    assembly: Assembly
    domain: Domain
    skills: FrozenMap[str, Skill]
    kinds: FrozenMap[str, Classification]
    records: FrozenMap[str, str]


@dataclass(frozen=True)
class ProblemJob:
    """One problem posed to one domain.

    Attributes:
        variant: The variant that learned the domain.
        volunteer: The index of the volunteer who taught it.
        init: The index of the init arrangement (from 0).
        goal: The index of the goal arrangement (from 0).
        task: The key of its planner call.
        check: The key of its check in the reference model (``None`` without a plan).
        run: The key of its execution in physics (``None`` without a plan).
    """

    variant: Variant
    volunteer: int
    init: int
    goal: int
    task: TaskKey
    check: CheckKey | None = None
    run: RunKey | None = None

    @property
    def domain(self) -> DomainKey:
        """The key of the domain the problem is posed to."""
        return (self.variant.name, self.volunteer)


@dataclass(frozen=True)
class Posed:
    """Every problem of the campaign and what it is posed in.

    Attributes:
        arrangements: The arrangements the volunteers left, in volunteer order.
        scenes: Their scenes.
        networks: Their grounded networks.
        domains: Every learnt domain.
        tasks: Every distinct planning task, by key.
        problems: Every problem, in the campaign's order.
    """

    arrangements: tuple[Arrangement, ...]
    scenes: tuple[Scene, ...]
    networks: tuple[SemanticNetwork, ...]
    domains: FrozenMap[DomainKey, LearntDomain]
    tasks: FrozenMap[TaskKey, PlanningTask]
    problems: tuple[ProblemJob, ...]


def pose_problems(
    volunteers: Sequence[Volunteer], demonstrated: Sequence[Demonstrated], variants: Sequence[Variant]
) -> Posed:
    """Poses every ordered pair of distinct left arrangements to every variant's domain of every volunteer."""
    arrangements = tuple(v.left for v in volunteers)
    scenes = tuple(scene_of(a, source=f"arrangement_{i + 1}") for i, a in enumerate(arrangements))
    networks = tuple(scene_network(scene, default_predicates()) for scene in scenes)
    domains = {
        (v.name, d.demonstration.volunteer.index): learnt_domain(d.skills[v.name], networks[0])
        for d in demonstrated
        for v in variants
    }
    pairs = [(i, j) for i in range(len(arrangements)) for j in range(len(arrangements)) if i != j]
    tasks: dict[TaskKey, PlanningTask] = {}
    problems = []
    for variant in variants:
        for d in demonstrated:
            volunteer = d.demonstration.volunteer.index
            domain = domains[(variant.name, volunteer)].domain
            for i, j in pairs:
                task = task_between(domain, networks[i], networks[j], scenes[j].source)
                key = (task.domain_pddl, task.problem_pddl)
                tasks.setdefault(key, task)
                problems.append(ProblemJob(variant, volunteer, i, j, key))
    return Posed(arrangements, scenes, networks, FrozenMap(domains), FrozenMap(tasks), tuple(problems))


def learnt_domain(skills: Sequence[Skill], init: SemanticNetwork) -> LearntDomain:
    """Assembles a variant's skills into a domain declaring the classes of ``init``."""
    assembly = assemble(skills)
    return LearntDomain(
        assembly,
        assembled_domain(assembly, init, default_predicates()),
        FrozenMap((s.name, s) for s in assembly.skills),
        FrozenMap((s.name, classify(s)) for s in assembly.skills),
        FrozenMap((s.name, dumps(s.to_json())) for s in assembly.skills),
    )
