"""Domain assembly: merge skills that are the same action, report skills another one subsumes.

The paper (section 4) notes that the same skill demonstrated twice only widens the planner's branching and
suggests pruning skills identical in preconditions and effects. Two skills are the same action when some
renaming of parameters — a bijection that keeps each parameter's type — maps one's preconditions,
inequalities and effects onto the other's. :func:`assemble` computes for every skill a canonical form (the
least, over all type-preserving orders of its parameters, of its literals rewritten over ``v0, v1, …``),
groups skills by it, keeps the first name of each group and gives it the provenance of the whole group.
A kept skill A is *subsumed* by a kept skill B when a renaming makes their effects equal and B's
preconditions and inequalities a proper subset of A's: B applies wherever A does, with the same outcome.
Subsumed skills are reported, not dropped — their motion may suit the narrower situation better.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace

from onedemo.skill.model import Literal, Provenance, Skill

MAX_RENAMINGS = 5040
"""Beyond this many type-preserving orders a skill is compared in its own parameter order only."""

Lits = tuple[tuple[str, tuple[str, ...], bool], ...]
Body = tuple[Lits, Lits, tuple[tuple[str, str], ...]]
"""Preconditions, effects and inequalities over canonical variables, each sorted (so bodies are ordered)."""


@dataclass(frozen=True)
class Merge:
    """Skills found to be one action: ``kept`` stays, with the provenance of every name in ``merged``."""

    kept: str
    merged: tuple[str, ...]


@dataclass(frozen=True)
class Subsumption:
    """``skill`` needs more than ``by`` for the same effects."""

    skill: str
    by: str


@dataclass(frozen=True)
class Assembly:
    """The skills of a domain after merging, with what was merged and what is subsumed."""

    skills: tuple[Skill, ...]
    merges: tuple[Merge, ...]
    subsumed: tuple[Subsumption, ...]

    def merged_into(self, name: str) -> tuple[str, ...]:
        """The names of the skills merged into the kept skill ``name`` (empty if none)."""
        return next((m.merged for m in self.merges if m.kept == name), ())

    def subsumers(self, name: str) -> tuple[str, ...]:
        """The skills that subsume ``name``."""
        return tuple(s.by for s in self.subsumed if s.skill == name)


def assemble(skills: Sequence[Skill]) -> Assembly:
    """Merges skills equal up to parameter renaming and finds the subsumed ones."""
    groups: dict[Body, list[Skill]] = {}
    for skill in sorted(skills, key=lambda s: s.name):
        groups.setdefault(canonical(skill), []).append(skill)
    kept: list[Skill] = []
    merges: list[Merge] = []
    for group in groups.values():
        first = group[0]
        if len(group) > 1:
            provenance = tuple(sorted({p for s in group for p in s.provenance}, key=_provenance_key))
            first = replace(first, provenance=provenance)
            merges.append(Merge(first.name, tuple(s.name for s in group[1:])))
        kept.append(first)
    kept.sort(key=lambda s: s.name)
    subsumed = [Subsumption(a.name, b.name) for a in kept for b in kept if a.name != b.name and is_subsumed(a, b)]
    return Assembly(tuple(kept), tuple(sorted(merges, key=lambda m: m.kept)), tuple(subsumed))


def canonical(skill: Skill) -> Body:
    """The least body of the skill over every type-preserving renaming."""
    return min(_body(skill, mapping) for mapping in renamings(skill))


def is_subsumed(a: Skill, b: Skill) -> bool:
    """Whether ``b`` has ``a``'s effects under some renaming and strictly fewer conditions."""
    if sorted(p.cls for p in a.parameters) != sorted(p.cls for p in b.parameters):
        return False
    b_pre, b_eff, b_neq = _body(b, next(renamings(b)))
    for mapping in renamings(a):
        a_pre, a_eff, a_neq = _body(a, mapping)
        fewer = set(b_pre) <= set(a_pre) and set(b_neq) <= set(a_neq) and (b_pre, b_neq) != (a_pre, a_neq)
        if a_eff == b_eff and fewer:
            return True
    return False


def renamings(skill: Skill) -> Iterator[dict[str, str]]:
    """Every type-preserving map of the skill's variables onto ``v0, v1, …`` (types in sorted order)."""
    by_type: dict[str, list[str]] = {}
    for p in skill.parameters:
        by_type.setdefault(p.cls, []).append(p.var)
    groups = [by_type[t] for t in sorted(by_type)]
    if math.prod(math.factorial(len(g)) for g in groups) > MAX_RENAMINGS:
        orders: Iterator[tuple[tuple[str, ...], ...]] = iter([tuple(tuple(g) for g in groups)])
    else:
        orders = itertools.product(*(itertools.permutations(g) for g in groups))
    for order in orders:
        flat = [var for group in order for var in group]
        yield {var: f"v{i}" for i, var in enumerate(flat)}


def _body(skill: Skill, mapping: dict[str, str]) -> Body:
    def lits(literals: tuple[Literal, ...]) -> Lits:
        return tuple(sorted({(lit.label, tuple(mapping[a] for a in lit.args), lit.negated) for lit in literals}))

    pairs = {(min(mapping[a], mapping[b]), max(mapping[a], mapping[b])) for a, b in skill.inequalities}
    return (lits(skill.preconditions), lits(skill.effects), tuple(sorted(pairs)))


def _provenance_key(p: Provenance) -> tuple[str, int, str, float]:
    return (p.log, p.segment, p.log_sha256, p.t_start_s)
