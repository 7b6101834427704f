"""An independent reference model of the tabletop, to check learned plans against.

The reference domain is written by hand, not learned: blocks stand ``at`` places or ``on`` blocks, and a
hand picks, places, stacks and unstacks them (the four actions the paper's volunteers were told about). A
learned skill is classified by the pattern of its effects — grasp from a spot (pick), grasp from an object
(unstack), release on a spot (place), release on an object (stack), or a whole move (pick or unstack, then
place or stack) — and each plan step is translated into reference actions. The translated plan is then
validated against the reference problem built directly from the arrangements, with unified-planning's
plan validator: a plan is valid when the reference model agrees it reaches the goal.
"""

from __future__ import annotations

import functools
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from onedemo.names import pddl_name
from onedemo.skill.model import Skill
from onedemo.skill.pattern import Support, effect_pattern
from onedemo.study.arrangement import Arrangement

if TYPE_CHECKING:
    from unified_planning.model import Problem as UpProblem
    from unified_planning.plans import SequentialPlan

REFERENCE_DOMAIN = """(define (domain tabletop-reference)
  (:requirements :strips :typing)
  (:types block location)
  (:predicates (on ?x - block ?y - block) (at ?x - block ?p - location) (clear ?x - block)
               (free ?p - location) (holding ?x - block) (handempty))
  (:action pick
    :parameters (?x - block ?p - location)
    :precondition (and (at ?x ?p) (clear ?x) (handempty))
    :effect (and (holding ?x) (free ?p) (not (at ?x ?p)) (not (handempty))))
  (:action place
    :parameters (?x - block ?p - location)
    :precondition (and (holding ?x) (free ?p))
    :effect (and (at ?x ?p) (handempty) (not (free ?p)) (not (holding ?x))))
  (:action unstack
    :parameters (?x - block ?y - block)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (on ?x ?y)) (not (handempty))))
  (:action stack
    :parameters (?x - block ?y - block)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (on ?x ?y) (handempty) (not (clear ?y)) (not (holding ?x)))))
"""

KINDS = ("pick", "unstack", "place", "stack", "move", "other")


@dataclass(frozen=True)
class Classification:
    """What a skill does in reference terms: its kind and the reference actions over its variables."""

    kind: str
    actions: tuple[tuple[str, tuple[str, ...]], ...]


def classify(skill: Skill) -> Classification:
    """Classifies a learned skill by the pattern of its effects (:func:`onedemo.skill.pattern.effect_pattern`)."""
    kinds = {p.var: p.cls for p in skill.parameters}
    pattern = effect_pattern(skill.effects)

    def verb(supports: list[Support], on_spot: str, on_block: str) -> tuple[str, str] | None:
        return ((on_spot if kinds[supports[0][1]] == "spot" else on_block), supports[0][1]) if supports else None

    grasped, released = pattern.grasped, pattern.released
    if grasped and not released and (src := verb(pattern.left(grasped[0]), "pick", "unstack")):
        return Classification(src[0], ((src[0], (grasped[0], src[1])),))
    if released and not grasped and (dst := verb(pattern.onto(released[0]), "place", "stack")):
        return Classification(dst[0], ((dst[0], (released[0], dst[1])),))
    moved = [obj for obj in pattern.moved if pattern.onto(obj)]
    if not grasped and not released and moved:
        src, dst = verb(pattern.left(moved[0]), "pick", "unstack"), verb(pattern.onto(moved[0]), "place", "stack")
        if src is not None and dst is not None:
            return Classification("move", ((src[0], (moved[0], src[1])), (dst[0], (moved[0], dst[1]))))
    return Classification("other", ())


def reference_problem(init: Arrangement, goal: Arrangement) -> str:
    """The reference PDDL problem between two arrangements."""
    cubes = sorted(c for _, stack in init.stacks for c in stack)
    spots = sorted(s for s, _ in init.stacks)
    name = {n: pddl_name(n) for n in cubes + spots}
    facts = ["(handempty)"]
    for spot, stack in init.stacks:
        if not stack:
            facts.append(f"(free {name[spot]})")
        for i, cube in enumerate(stack):
            facts.append(f"(at {name[cube]} {name[spot]})" if i == 0 else f"(on {name[cube]} {name[stack[i - 1]]})")
        if stack:
            facts.append(f"(clear {name[stack[-1]]})")
    goals = []
    for spot, stack in goal.stacks:
        for i, cube in enumerate(stack):
            goals.append(f"(at {name[cube]} {name[spot]})" if i == 0 else f"(on {name[cube]} {name[stack[i - 1]]})")
    return (
        "(define (problem reference) (:domain tabletop-reference)\n"
        f"  (:objects {' '.join(name[c] for c in cubes)} - block {' '.join(name[s] for s in spots)} - location)\n"
        f"  (:init {' '.join(sorted(facts))})\n"
        f"  (:goal (and {' '.join(sorted(goals))})))\n"
    )


@dataclass(frozen=True)
class ReferenceCheck:
    """Whether a learned plan is valid in the reference model, and why not."""

    valid: bool
    reason: str
    actions: tuple[str, ...]


@functools.lru_cache(maxsize=256)
def parsed_reference_problem(init: Arrangement, goal: Arrangement) -> UpProblem:
    """The reference problem between two arrangements, read by unified-planning (once per pair and process)."""
    import unified_planning.shortcuts as up
    from unified_planning.io import PDDLReader

    up.get_environment().credits_stream = None
    with tempfile.TemporaryDirectory(prefix="onedemo-ref-") as tmp:
        domain, problem = Path(tmp) / "domain.pddl", Path(tmp) / "problem.pddl"
        domain.write_text(REFERENCE_DOMAIN)
        problem.write_text(reference_problem(init, goal))
        parsed: UpProblem = PDDLReader().parse_problem(str(domain), str(problem))
        return parsed


def check_plan(steps: Sequence[tuple[Skill, Sequence[str]]], init: Arrangement, goal: Arrangement) -> ReferenceCheck:
    """Translates a learned plan (skills with original object names) and validates it in the reference model."""
    import unified_planning.shortcuts as up
    from unified_planning.plans import ActionInstance, SequentialPlan

    translated: list[tuple[str, tuple[str, ...]]] = []
    owners: list[tuple[int, str]] = []
    for number, (skill, args) in enumerate(steps, start=1):
        kind = classify(skill)
        if kind.kind == "other":
            return ReferenceCheck(False, f"step {number}: {skill.name} has no meaning in the reference model", ())
        bound = {p.var: a for p, a in zip(skill.parameters, args, strict=True)}
        translated += [(verb, tuple(bound[v] for v in params)) for verb, params in kind.actions]
        owners += [(number, f"{skill.name} {' '.join(args)}")] * len(kind.actions)
    text = tuple(f"({verb} {' '.join(pddl_name(a) for a in args)})" for verb, args in translated)
    parsed = parsed_reference_problem(init, goal)
    objects = {o.name: o for o in parsed.all_objects}
    plan = SequentialPlan(
        [ActionInstance(parsed.action(verb), [objects[pddl_name(a)] for a in args]) for verb, args in translated]
    )
    with up.PlanValidator(problem_kind=parsed.kind) as validator:
        result = validator.validate(parsed, plan)
    valid = result.status.name == "VALID"
    reason = "" if valid else "the reference model rejects the plan: " + _why(parsed, plan, owners)
    return ReferenceCheck(valid, reason, text)


def _why(problem: UpProblem, plan: SequentialPlan, owners: Sequence[tuple[int, str]]) -> str:
    """Why the reference model rejects a plan, by unified-planning's sequential simulator, step by step.

    Names the learned step whose reference action cannot be applied and the conditions that fail, or the
    goal facts the plan leaves unmet.
    """
    from unified_planning.engines.sequential_simulator import UPSequentialSimulator

    simulator = UPSequentialSimulator(problem)
    state = simulator.get_initial_state()
    for action, (number, name) in zip(plan.actions, owners, strict=True):
        unmet, _ = simulator.get_unsatisfied_conditions(state, action)
        if unmet:
            facts = " ".join(sorted(str(c) for c in unmet))
            return f"step {number} ({name}) as reference {action}: {facts} does not hold"
        state = simulator.apply(state, action)
    unmet_goals = []
    for goal in simulator.get_unsatisfied_goals(state):
        atoms = goal.args if goal.is_and() else (goal,)
        unmet_goals += [str(a) for a in atoms if a.is_fluent_exp() and not state.get_value(a).bool_constant_value()]
    return f"after the last step the reference goal {' '.join(sorted(unmet_goals))} does not hold"
