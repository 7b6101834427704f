"""What was understood, as the page shows it: a skill card, and the user's edits kept beside the library.

:func:`skill_card` is the skill of the pendant API (``{"name", "parameters", "preconditions", "effects",
"frame", "warnings"}``, docs/formats.md) plus what the page shows besides: each condition in words
(:func:`onedemo.skill.explain.literal_words`), how many demonstrations support the skill, its frame's facts,
and the preconditions the user struck out.

**User edits.** Renaming and deleting change the library itself. Striking a precondition removes it from the
skill (the planner no longer asks for it) and is recorded, with who, when and the demonstrations the skill came
from, in ``LIB/pendant-edits.json`` (:class:`EditLog`): the skill record format has no field for user edits, so
the pendant keeps them in this sidecar, written atomically after the library was saved. A card lists the
strikes of its skill by following the renames of the history.
"""

from __future__ import annotations

import datetime
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from onedemo.errors import LibraryError
from onedemo.jsonfile import dumps, read_json, write_atomic
from onedemo.skill.explain import literal_words
from onedemo.skill.model import Skill

EDITS_FILE = "pendant-edits.json"
EDITS_FORMAT = "onedemo-pendant-edits"


def skill_card(skill: Skill, words: Mapping[str, str], struck: list[dict[str, Any]] | None = None) -> dict[str, Any]:
    """The card of a skill: the API's fields and the words, support and edits the page shows.

    Args:
        skill: The skill.
        words: Plain-words template of each predicate.
        struck: The user's strikes of this skill's preconditions, oldest first.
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
        "struck": [entry["precondition"] for entry in struck or []],
    }


class EditLog:
    """The user's edits of a library's skills (``LIB/pendant-edits.json``), oldest first.

    Args:
        library: The library folder.
    """

    def __init__(self, library: Path) -> None:
        self.file = library / EDITS_FILE

    def entries(self) -> list[dict[str, Any]]:
        """Every edit, oldest first (none when the file is missing).

        Raises:
            LibraryError: The file is not an edit history.
        """
        if not self.file.is_file():
            return []
        value = read_json(self.file, LibraryError)
        if (
            not isinstance(value, dict)
            or value.get("format") != EDITS_FORMAT
            or not isinstance(value.get("edits"), list)
        ):
            raise LibraryError(str(self.file), 0, f"expected a {EDITS_FORMAT} document, found something else")
        return [e for e in value["edits"] if isinstance(e, dict)]

    def add(self, entry: dict[str, Any]) -> dict[str, Any]:
        """Appends an edit (stamped with the time and the tool) and writes the file atomically; returns it."""
        stamped = {
            **entry,
            "by": "onedemo teach",
            "at": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        }
        history = [*self.entries(), stamped]
        write_atomic(self.file, dumps({"format": EDITS_FORMAT, "version": 1, "edits": history}))
        return stamped

    def struck(self) -> dict[str, list[dict[str, Any]]]:
        """The strikes of each skill by its current name (renames followed, deleted skills left out)."""
        by_name: dict[str, list[dict[str, Any]]] = {}
        for entry in self.entries():
            kind, skill = entry.get("edit"), str(entry.get("skill", ""))
            if kind == "strike":
                by_name.setdefault(skill, []).append(entry)
            elif kind == "rename":
                by_name[str(entry.get("to", ""))] = by_name.pop(skill, [])
            elif kind == "delete":
                by_name.pop(skill, None)
        return by_name


def provenance_json(skill: Skill) -> list[dict[str, Any]]:
    """The demonstrations a skill came from, as an edit records them."""
    return [{"log": p.log, "log_sha256": p.log_sha256, "segment": p.segment} for p in skill.provenance]
