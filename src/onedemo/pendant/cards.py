"""What was understood, as the page shows it: a skill card in the teacher's words, PDDL beside it.

:func:`skill_card` is the skill of the pendant API (``{"name", "parameters", "preconditions", "effects",
"frame", "warnings"}``, docs/formats.md) plus what the page shows besides: each condition with the objects'
names of the demonstration (:func:`onedemo.skill.explain.named_words`: ``red sits on green``, ``the gripper
holds nothing``; a node whose name is its class reads "the gripper"), the frame decision as one sentence
(:func:`frame_sentence`), how many demonstrations support the skill, the preconditions the user struck out, and
the skill's ``:action`` exactly as ``domain.pddl`` has it (:func:`onedemo.planning.pddl.format_action`), which the
page keeps behind a "details" toggle. The ``?variable`` forms (``preconditions_words``) stay for API clients.
The strikes are the skill record's own ``strike`` edits (:func:`onedemo.skill.edits.struck`): a struck
precondition is no longer among the skill's preconditions, and the record keeps it with the time and the tool,
so learning keeps it struck.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from onedemo.jsonfile import JsonObject
from onedemo.planning.pddl import format_action
from onedemo.scene.predicates import HOLDING
from onedemo.skill.edits import struck
from onedemo.skill.explain import literal_words, named_words
from onedemo.skill.model import Skill

_VARIABLE = re.compile(r"\?([A-Za-z_][A-Za-z0-9_-]*)")


def demonstration_names(skill: Skill) -> dict[str, str]:
    """The name each parameter reads as: its demonstrated node ("the gripper" when the node is named as its class)."""
    return {p.var: f"the {p.node}" if p.node == p.cls else p.node for p in skill.parameters}


def plain(text: str, names: Mapping[str, str]) -> str:
    """``text`` with every ``?variable`` replaced by its name in the demonstration."""
    return _VARIABLE.sub(lambda m: names.get(m.group(1), m.group(1)), text)


def frame_sentence(skill: Skill, words: Mapping[str, str]) -> str:
    """The frame decision (Fig. 5) as one sentence in the demonstration's names."""
    frame, names = skill.frame, demonstration_names(skill)
    node = names.get(frame.var or "", frame.node or "")
    if frame.branch == "grasped":
        return f"The motion is replayed relative to {node} where it stood at the start, because the gripper grasped it."
    if frame.branch in ("released", "held_near"):
        held = next((lit.args[1] for lit in skill.effects if lit.label == HOLDING and len(lit.args) == 2), None)
        if held is None:
            held = next((lit.args[1] for lit in skill.preconditions if lit.label == HOLDING), None)
        link = next(
            (lit for lit in skill.effects if not lit.negated and {held, frame.var} <= set(lit.args)),
            None,
        )
        verb = "released" if frame.branch == "released" else "held"
        why = f"the gripper {verb} {names.get(held or '', 'the object')}"
        if link is not None:
            why += f" and then {named_words(link, words, names)}"
        return f"The motion is replayed relative to {node} where it was at the end, because {why}."
    if frame.branch == "world":
        return f"The motion is replayed in the cell's own frame: {plain(frame.reason, names)}."
    return f"The motion is replayed relative to {node}: {plain(frame.reason, names)}."


def skill_card(skill: Skill, words: Mapping[str, str]) -> JsonObject:
    """The card of a skill: the API's fields and the words, support and strikes the page shows.

    Args:
        skill: The skill.
        words: Plain-words template of each predicate.
    """
    nodes = {p.var: p.node for p in skill.parameters}
    names = demonstration_names(skill)
    different = [f"{names[a]} and {names[b]} are different" for a, b in skill.inequalities]
    struck_literals = [edit.literal for edit in struck(skill) if edit.literal is not None]
    return {
        "name": skill.name,
        "parameters": [[p.var, p.cls] for p in skill.parameters],
        "preconditions": [lit.pddl() for lit in skill.preconditions],
        "effects": [lit.pddl() for lit in skill.effects],
        "frame": {
            "branch": skill.frame.branch,
            "reason": skill.frame.reason,
            "facts": list(skill.frame.facts),
            "sentence": frame_sentence(skill, words),
        },
        "warnings": [plain(w, names) for w in skill.warnings],
        "preconditions_words": [literal_words(lit, words, nodes) for lit in skill.preconditions]
        + [f"?{a} and ?{b} are different" for a, b in skill.inequalities],
        "effects_words": [literal_words(lit, words, nodes) for lit in skill.effects],
        "inequalities": [f"(not (= ?{a} ?{b}))" for a, b in skill.inequalities],
        "parameters_words": [f"?{p.var}, a {p.cls} (was {p.node!r})" for p in skill.parameters],
        "needs": [named_words(lit, words, names) for lit in skill.preconditions] + different,
        "afterwards": [named_words(lit, words, names) for lit in skill.effects],
        "takes": [f"a {p.cls} ({names[p.var]} in the demonstration)" for p in skill.parameters],
        "demonstrations": len(skill.provenance),
        "method": skill.method,
        "struck": [lit.pddl() for lit in struck_literals],
        "struck_words": [named_words(lit, words, names) for lit in struck_literals],
        "pddl": "\n".join(format_action(skill)),
    }
