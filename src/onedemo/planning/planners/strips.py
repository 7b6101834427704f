"""Compiling negative preconditions and inequalities away, for planners that read plain typed STRIPS.

A predicate ``p`` that occurs negated in a precondition or the goal gets a twin ``not-p`` with the same
argument types: ``(not (p x))`` becomes ``(not-p x)``, every effect that adds ``p`` deletes ``not-p`` and
every effect that deletes ``p`` adds ``not-p``, and the initial state holds ``not-p`` for every type-correct
tuple of objects for which ``p`` is false. An inequality ``(not (= ?a ?b))`` becomes the static atom
``(neq-objects ?a ?b)``, true initially for every ordered pair of distinct objects. Our predicate labels
never contain ``-``, so the new names cannot collide with them. Action names, parameters and objects are
unchanged, so a plan of the compiled task is, step for step, a plan of the original.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

from onedemo.frozen import FrozenMap
from onedemo.planning.pddl import Action, Domain
from onedemo.planning.problem import Fact, Problem
from onedemo.skill.model import Literal

NEQ = "neq-objects"
NEGATED = "not-"


def compile_strips(domain: Domain, problem: Problem) -> tuple[Domain, Problem]:
    """The equivalent task without negative preconditions, negative goals or inequalities."""
    negated = {lit.label for a in domain.actions for lit in a.preconditions if lit.negated}
    negated |= {g.label for g in problem.goal if g.negated}
    has_neq = any(a.inequalities for a in domain.actions)
    predicates = dict(domain.predicates)
    for label in negated:
        predicates[NEGATED + label] = domain.predicates[label]
    if has_neq:
        predicates[NEQ] = ("object", "object")
    actions = tuple(_action(a, negated) for a in domain.actions)
    compiled = replace(domain, predicates=FrozenMap(predicates), actions=actions)
    init = set(problem.init)
    for label in sorted(negated):
        init |= {
            Fact(NEGATED + label, args) for args in _tuples(domain, problem, label) if Fact(label, args) not in init
        }
    if has_neq:
        names = [obj for obj, _ in problem.objects]
        init |= {Fact(NEQ, (a, b)) for a, b in itertools.permutations(names, 2)}
    goal = tuple(sorted(Fact(NEGATED + g.label, g.args) if g.negated else g for g in problem.goal))
    return compiled, replace(problem, init=tuple(sorted(init)), goal=goal)


def _action(action: Action, negated: set[str]) -> Action:
    pre = [Literal(NEGATED + lit.label, lit.args) if lit.negated else lit for lit in action.preconditions]
    pre += [Literal(NEQ, (a, b)) for a, b in action.inequalities]
    effects = list(action.effects)
    for lit in action.effects:
        if lit.label in negated:
            effects.append(Literal(NEGATED + lit.label, lit.args, not lit.negated))
    return replace(action, preconditions=tuple(pre), inequalities=(), effects=tuple(effects))


def _tuples(domain: Domain, problem: Problem, label: str) -> list[tuple[str, ...]]:
    pools = [
        sorted(obj for obj, t in problem.objects if wanted in domain.ancestors(t))
        for wanted in domain.predicates[label]
    ]
    return list(itertools.product(*pools))
