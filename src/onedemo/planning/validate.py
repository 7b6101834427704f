"""Plan validation with unified-planning's sequential plan validator, before anything is emitted.

The exact PDDL text that goes to the output folder is read back with unified-planning's PDDL reader, the
steps become a ``SequentialPlan`` of action instances over the read objects, and the validator simulates
it: every precondition must hold when its step runs and the goal at the end. A step naming an unknown
skill or object, or with the wrong number of arguments, is invalid too. The result says which step failed
and why, as data.

:func:`replay_plan` checks the same with onedemo's own STRIPS semantics (:mod:`onedemo.planning.grounding`)
on the models the text was written from, without reading the text back; the campaign, which validates
every plan again in an independent reference model, uses it to spare a thousand PDDL parses.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from onedemo.planning.grounding import apply, ground_step, holds
from onedemo.planning.pddl import Domain
from onedemo.planning.problem import Problem
from onedemo.planning.task import Step
from onedemo.planning.up_io import read_up_problem


@dataclass(frozen=True)
class ValidationReport:
    """Whether a plan is valid, and if not, why."""

    is_valid: bool
    reason: str = ""


def validate_plan(domain_pddl: str, problem_pddl: str, steps: Sequence[Step]) -> ValidationReport:
    """Checks ``steps`` against the domain and problem text with unified-planning.

    Args:
        domain_pddl: The domain text.
        problem_pddl: The problem text.
        steps: The plan over PDDL names.

    Returns:
        The report.
    """
    from unified_planning.engines import ValidationResult, ValidationResultStatus
    from unified_planning.exceptions import UPException
    from unified_planning.plans import ActionInstance, SequentialPlan
    from unified_planning.shortcuts import PlanValidator, get_environment

    get_environment().credits_stream = None
    try:
        problem = read_up_problem(domain_pddl, problem_pddl)
    except (UPException, SyntaxError, ValueError) as err:
        return ValidationReport(False, f"unified-planning could not read the task: {err}")
    instances = []
    for i, step in enumerate(steps, start=1):
        if not problem.has_action(step.skill):
            return ValidationReport(False, f"step {i} {step.pddl()}: no skill called {step.skill!r}")
        action = problem.action(step.skill)
        if len(action.parameters) != len(step.args):
            return ValidationReport(
                False, f"step {i} {step.pddl()}: expected {len(action.parameters)} argument(s), found {len(step.args)}"
            )
        missing = [a for a in step.args if not problem.has_object(a)]
        if missing:
            return ValidationReport(False, f"step {i} {step.pddl()}: no object called {missing[0]!r}")
        try:
            instances.append(ActionInstance(action, tuple(problem.object(a) for a in step.args)))
        except UPException as err:
            return ValidationReport(False, f"step {i} {step.pddl()}: {err}")
    with PlanValidator(name="sequential_plan_validator") as validator:
        result: ValidationResult = validator.validate(problem, SequentialPlan(instances))
    if result.status == ValidationResultStatus.VALID:
        return ValidationReport(True)
    if result.inapplicable_action is not None:
        failed = result.inapplicable_action
        index = next((i for i, a in enumerate(instances) if a is failed), None)
        if index is None:
            index = next((i for i, a in enumerate(instances) if str(a) == str(failed)), None)
        where = f"step {index + 1} {steps[index].pddl()}" if index is not None else f"step {failed}"
        return ValidationReport(False, f"{where}: a precondition does not hold")
    reason = result.reason.name.lower().replace("_", " ") if result.reason is not None else "invalid"
    return ValidationReport(False, f"the plan is invalid: {reason}")


def replay_plan(domain: Domain, problem: Problem, steps: Sequence[Step]) -> ValidationReport:
    """Checks ``steps`` by replaying them on the models with onedemo's STRIPS semantics."""
    actions = {a.name: a for a in domain.actions}
    objects = {name for name, _ in problem.objects}
    state = frozenset(problem.init)
    for i, step in enumerate(steps, start=1):
        if step.skill not in actions:
            return ValidationReport(False, f"step {i} {step.pddl()}: no skill called {step.skill!r}")
        missing = [a for a in step.args if a not in objects]
        if missing:
            return ValidationReport(False, f"step {i} {step.pddl()}: no object called {missing[0]!r}")
        if len(step.args) != len(actions[step.skill].parameters):
            return ValidationReport(False, f"step {i} {step.pddl()}: a precondition does not hold")
        grounded = ground_step(actions[step.skill], step.args)
        if not grounded.is_applicable(state):
            return ValidationReport(False, f"step {i} {step.pddl()}: a precondition does not hold")
        state = apply(state, grounded)
    unmet = [g.pddl() for g in problem.goal if not holds(state, g)]
    if unmet:
        return ValidationReport(False, "the plan is invalid: the goal does not hold at the end: " + " ".join(unmet))
    return ValidationReport(True)
