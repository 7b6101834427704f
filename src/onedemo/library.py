"""The skill library on disk (DESIGN.md §6).

``LIB/domain.pddl`` holds every kept skill; ``LIB/skills/<skill>.json`` is each skill's full record and
``LIB/skills/<skill>.drl`` its Doosan DRL function. :func:`load_library` validates every record and names
the file and field of a bad one. :func:`save_library` renders every file first and only then writes each
atomically, so a failure while learning (bad input, a bad record) leaves the library exactly as it was.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from onedemo.codegen.drl import drl_skill_file
from onedemo.errors import LibraryError
from onedemo.jsonfile import dumps, read_text, write_atomic
from onedemo.planning.pddl import format_domain
from onedemo.scene.predicates import PredicateSet, default_predicates
from onedemo.skill.model import Skill, skill_from_json

DOMAIN_FILE = "domain.pddl"
SKILLS_DIR = "skills"


@dataclass(frozen=True)
class Library:
    """The skills of a library folder, sorted by name."""

    path: Path
    skills: tuple[Skill, ...]

    @property
    def names(self) -> list[str]:
        """The skill names."""
        return [s.name for s in self.skills]

    def skill(self, name: str) -> Skill:
        """The skill called ``name``."""
        return next(s for s in self.skills if s.name == name)


def load_library(path: Path | str, must_exist: bool = True) -> Library:
    """Reads every skill record of a library folder.

    Args:
        path: The library folder.
        must_exist: Raise when the folder holds no library (else return an empty one).

    Raises:
        LibraryError: A record is unreadable or malformed, or there is no library and ``must_exist``.
    """
    path = Path(path)
    folder = path / SKILLS_DIR
    if not folder.is_dir():
        if must_exist:
            raise LibraryError(str(path), 0, f"expected a skill library with a {SKILLS_DIR}/ folder, found none")
        return Library(path, ())
    skills: list[Skill] = []
    for file in sorted(folder.glob("*.json")):
        text = read_text(file, LibraryError)
        try:
            skill = skill_from_json(json.loads(text))
        except json.JSONDecodeError as err:
            raise LibraryError(
                str(file), err.lineno, f"expected a skill record, found invalid JSON ({err.msg})"
            ) from err
        except (KeyError, TypeError, ValueError, AttributeError) as err:
            raise LibraryError(str(file), 0, f"expected a skill record, found a bad or missing field ({err})") from err
        if skill.name != file.stem:
            raise LibraryError(str(file), 0, f"field 'name': expected {file.stem!r}, found {skill.name!r}")
        skills.append(skill)
    return Library(path, tuple(sorted(skills, key=lambda s: s.name)))


def render_library(skills: Sequence[Skill], predicates: PredicateSet | None = None) -> dict[str, str]:
    """Every file of a library, relative path → text."""
    predicates = predicates or default_predicates()
    files = {DOMAIN_FILE: format_domain(skills, predicates)}
    for skill in skills:
        files[f"{SKILLS_DIR}/{skill.name}.json"] = dumps(skill.to_json())
        files[f"{SKILLS_DIR}/{skill.name}.drl"] = drl_skill_file(skill)
    return files


def save_library(path: Path | str, skills: Sequence[Skill], predicates: PredicateSet | None = None) -> Library:
    """Writes the library folder: all files rendered first, then each written atomically."""
    path = Path(path)
    ordered = tuple(sorted(skills, key=lambda s: s.name))
    files = render_library(ordered, predicates)
    try:
        for relative, text in sorted(files.items(), key=lambda kv: kv[0] == DOMAIN_FILE):
            write_atomic(path / relative, text)
    except OSError as err:
        raise LibraryError(str(path), 0, f"expected a writable library folder, found {err.strerror or err}") from err
    return Library(path, ordered)
