"""Skills in the teacher's words, with the PDDL beside them for experts.

Each literal is rendered through the plain-words template of its predicate (``{0} holds {1}``), with the
parameters as ``?var`` and, when asked, the demonstrated node in brackets. Preconditions read "needs …",
add effects "afterwards …" and delete effects "no longer …".
"""

from __future__ import annotations

from collections.abc import Mapping

from onedemo.scene.predicates import default_predicates
from onedemo.skill.model import Literal, Skill


def literal_words(lit: Literal, words: Mapping[str, str], nodes: Mapping[str, str] | None = None) -> str:
    """A literal in words, e.g. ``?gripper holds ?cube``."""
    names = [f"?{a}" + (f" ({nodes[a]})" if nodes and a in nodes else "") for a in lit.args]
    template = words.get(lit.label)
    text = template.format(*names) if template else f"{lit.label}({', '.join(names)})"
    return f"not ({text})" if lit.negated else text


def describe(skill: Skill, words: Mapping[str, str] | None = None) -> list[str]:
    """The lines explaining a skill in words: what it needs, what it makes true, what it undoes."""
    words = words or default_predicates(close_to=True).words()
    params = ", ".join(f"?{p.var} a {p.cls} (was {p.node!r})" for p in skill.parameters)
    pre = [literal_words(lit, words) for lit in skill.preconditions]
    pre += [f"?{a} and ?{b} are different" for a, b in skill.inequalities]
    add = [literal_words(lit, words) for lit in skill.effects if not lit.negated]
    gone = [literal_words(Literal(lit.label, lit.args), words) for lit in skill.effects if lit.negated]
    return [
        f"takes {params}" if params else "takes nothing",
        "needs " + ("; ".join(pre) if pre else "nothing"),
        "afterwards " + ("; ".join(add) if add else "nothing new holds"),
        ("no longer " + "; ".join(gone)) if gone else "undoes nothing",
    ]
