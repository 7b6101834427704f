"""The library panel: every skill as a card, and the user's edits (rename, delete, strike out a precondition).

Each edit is one read-modify-write of the library under its exclusive lock (:func:`onedemo.library.locked`):
the library is loaded, changed, and saved whole and atomically with :func:`onedemo.app.learn.save_skills` (the
records, the domain and the DRL functions re-rendered, the library's predicates kept). A strike and a rename are
kept in the skill's own record as user edits (:mod:`onedemo.skill.edits`) stamped with the time and
``onedemo teach``; the record's provenance names the demonstrations the skill came from. A struck precondition
leaves the skill's preconditions (the planner no longer asks for it), and learning the skill again or refining
it keeps it struck. Deleting removes the skill and its record. A refused edit (an unknown skill, a name taken, a
precondition the skill does not have) raises before anything is written.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

from onedemo.app.learn import save_skills
from onedemo.codegen.cell import CellConfig
from onedemo.jsonfile import JsonObject
from onedemo.library import DOMAIN_FILE, Library, load_library, locked
from onedemo.names import user_skill_name
from onedemo.pendant.cards import skill_card
from onedemo.pendant.recording import LOGS_DIR
from onedemo.pendant.refused import PendantError
from onedemo.skill import edits
from onedemo.skill.model import Skill

Change = Callable[[Library], list[Skill]]


class LibraryEditor:
    """The skills of one library as cards, and the user's edits of them.

    Args:
        library: The library folder.
        words: Plain-words template of each predicate.
        cell: The robot cell the DRL files are written for (``None``: the built-in one).
    """

    def __init__(self, library: Path, words: Mapping[str, str], cell: CellConfig | None = None) -> None:
        self.library = library
        self.words = words
        self.cell = cell

    def cards(self, skills: list[Skill]) -> list[JsonObject]:
        """The cards of some skills, with their strikes."""
        return [skill_card(s, self.words) for s in skills]

    def library_doc(self, lib: Library | None = None) -> JsonObject:
        """``GET /api/library``: every skill as a card, the domain's text, the demonstration logs.

        Args:
            lib: The library as just saved (loaded from the folder when ``None``).
        """
        if lib is None:
            lib = load_library(self.library, must_exist=False)
        domain = self.library / DOMAIN_FILE
        return {
            "skills": self.cards(list(lib.skills)),
            "domain": domain.read_text(encoding="utf-8") if domain.is_file() else "",
            "logs": sorted(f"{LOGS_DIR}/{p.name}" for p in (self.library / LOGS_DIR).glob("*.jsonl")),
        }

    def rename(self, name: str, new: str) -> JsonObject:
        """Renames a skill (its record, its DRL function, the domain's action); the library as saved."""
        try:
            wanted = user_skill_name(new)
        except ValueError as err:
            raise PendantError(f"rename: {err}", 422) from err

        def change(lib: Library) -> list[Skill]:
            skill = _skill(lib, name)
            if wanted != name and wanted in lib.names:
                raise PendantError(f"rename: expected a name no other skill has, found {wanted!r} taken", 409)
            return [s for s in lib.skills if s.name != name] + [edits.rename(skill, wanted, edits.TEACH_TOOL)]

        return self._edit(change)

    def delete(self, name: str) -> JsonObject:
        """Deletes a skill; the library as saved."""

        def change(lib: Library) -> list[Skill]:
            _skill(lib, name)
            return [s for s in lib.skills if s.name != name]

        return self._edit(change)

    def strike(self, name: str, precondition: str) -> JsonObject:
        """Strikes a precondition out of a skill, recorded as a user edit with provenance; the library as saved."""
        wanted = " ".join(precondition.split())

        def change(lib: Library) -> list[Skill]:
            skill = _skill(lib, name)
            found = [lit for lit in skill.preconditions if lit.pddl() == wanted]
            if not found:
                options = ", ".join(lit.pddl() for lit in skill.preconditions) or "none"
                raise PendantError(f"strike: expected a precondition of {name!r} ({options}), found {wanted!r}", 422)
            return [s for s in lib.skills if s.name != name] + [edits.strike(skill, found[0], edits.TEACH_TOOL)]

        return self._edit(change)

    def _edit(self, change: Change) -> JsonObject:
        with locked(self.library):
            current = load_library(self.library, must_exist=False)
            skills = change(current)
            saved = save_skills(self.library, skills, current.predicates, current.relations, self.cell)
        return self.library_doc(saved)


def _skill(lib: Library, name: str) -> Skill:
    if name not in lib.names:
        raise PendantError(f"expected a skill of the library, found {name!r}", 404)
    return lib.skill(name)
