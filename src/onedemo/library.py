"""The skill library on disk (docs/formats.md, "The skill library on disk").

``LIB/domain.pddl`` holds every kept skill; ``LIB/skills/<skill>.json`` is each skill's full record and
``LIB/skills/<skill>.drl`` its Doosan DRL function. :func:`load_library` validates every record and names
the file and field of a bad one. :func:`save_library` is given every file already rendered (the records it
serialises itself; the domain and the programs come from the planning and code layers above, through
:func:`onedemo.app.learn.save_skills`) and only then writes each atomically, so a failure while learning
(bad input, a bad record) leaves the library exactly as it was.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from onedemo.errors import LibraryError
from onedemo.jsonfile import dumps, read_text, write_atomic
from onedemo.scene.predicate_file import load_predicates
from onedemo.scene.predicates import PredicateSet, default_predicates
from onedemo.skill.model import Skill, skill_from_json

DOMAIN_FILE = "domain.pddl"
SKILLS_DIR = "skills"
PREDICATES_FILE = "predicates.yaml"
"""The user relations the library's skills were learned with, when there are any (``learn --predicates``)."""


@dataclass(frozen=True)
class Library:
    """The skills of a library folder, sorted by name."""

    path: Path
    skills: tuple[Skill, ...]

    @property
    def predicates_file(self) -> Path | None:
        """The library's copy of its predicates file, if it has one."""
        file = self.path / PREDICATES_FILE
        return file if file.is_file() else None

    @property
    def predicates(self) -> PredicateSet:
        """The predicates the library's skills were learned with.

        Raises:
            PredicateFileError: The library's predicates file is malformed.
        """
        file = self.predicates_file
        return load_predicates(file) if file is not None else default_predicates()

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


def save_library(path: Path | str, skills: Sequence[Skill], rendered: Mapping[str, str]) -> Library:
    """Writes the library folder, then removes the files of skills the library no longer keeps.

    Every skill record and every rendered file is written atomically, the domain last.

    Args:
        path: The library folder.
        skills: Every skill the library keeps.
        rendered: The other files, relative path → text (``domain.pddl``, ``skills/<skill>.drl``).

    Raises:
        LibraryError: The folder cannot be written.
    """
    path = Path(path)
    ordered = tuple(sorted(skills, key=lambda s: s.name))
    files = dict(rendered)
    for skill in ordered:
        files[f"{SKILLS_DIR}/{skill.name}.json"] = dumps(skill.to_json())
    try:
        for relative, text in sorted(files.items(), key=lambda kv: kv[0] == DOMAIN_FILE):
            write_atomic(path / relative, text)
        for stale in sorted((path / SKILLS_DIR).glob("*")):
            if stale.suffix in (".json", ".drl") and f"{SKILLS_DIR}/{stale.name}" not in files:
                stale.unlink()
    except OSError as err:
        raise LibraryError(str(path), 0, f"expected a writable library folder, found {err.strerror or err}") from err
    return Library(path, ordered)
