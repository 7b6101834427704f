"""What was understood, as the page shows it: a skill card.

:func:`skill_card` is the skill of the pendant API (``{"name", "parameters", "preconditions", "effects",
"frame", "warnings"}``, docs/formats.md) plus what the page shows besides: each condition in words
(:func:`onedemo.skill.explain.literal_words`), how many demonstrations support the skill, its frame's facts,
the preconditions the user struck out, and the skill's ``:action`` exactly as ``domain.pddl`` has it
(:func:`onedemo.planning.pddl.format_action`). The strikes are the skill record's own ``strike`` edits
(:func:`onedemo.skill.edits.struck`): a struck precondition is no longer among the skill's preconditions, and
the record keeps it with the time and the tool, so learning keeps it struck.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from onedemo.planning.pddl import format_action
from onedemo.skill.edits import struck
from onedemo.skill.explain import literal_words
from onedemo.skill.model import Skill


def skill_card(skill: Skill, words: Mapping[str, str]) -> dict[str, Any]:
    """The card of a skill: the API's fields and the words, support and strikes the page shows.

    Args:
        skill: The skill.
        words: Plain-words template of each predicate.
    """
    nodes = {p.var: p.node for p in skill.parameters}
    return {
        "name": skill.name,
        "parameters": [[p.var, p.cls] for p in skill.parameters],
        "preconditions": [lit.pddl() for lit in skill.preconditions],
        "effects": [lit.pddl() for lit in skill.effects],
        "frame": {"branch": skill.frame.branch, "reason": skill.frame.reason, "facts": list(skill.frame.facts)},
        "warnings": list(skill.warnings),
        "preconditions_words": [literal_words(lit, words, nodes) for lit in skill.preconditions]
        + [f"?{a} and ?{b} are different" for a, b in skill.inequalities],
        "effects_words": [literal_words(lit, words, nodes) for lit in skill.effects],
        "inequalities": [f"(not (= ?{a} ?{b}))" for a, b in skill.inequalities],
        "parameters_words": [f"?{p.var}, a {p.cls} (was {p.node!r})" for p in skill.parameters],
        "demonstrations": len(skill.provenance),
        "method": skill.method,
        "struck": [edit.literal.pddl() for edit in struck(skill) if edit.literal is not None],
        "pddl": "\n".join(format_action(skill)),
    }
