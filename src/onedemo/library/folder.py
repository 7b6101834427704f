"""The skill library as one unit: every skill record read and validated, or every file committed together.

:func:`load_library` reads every record of ``LIB/skills/`` under the shared lock, after recovering what a killed
writer left (:func:`onedemo.library.commit.consistent`), validates each one
(:func:`onedemo.skill.record.skill_from_json`), checks that its name is its file's, and names the file and field
of a bad one. :func:`save_library` is given every file already rendered (the records it serialises itself; the
domain and the programs come from the planning and code layers above, through
:func:`onedemo.app.learn.save_skills`). It refuses to write a record that :func:`load_library` would refuse, so a
library onedemo wrote always reads back, and then, under the exclusive lock, recovers and commits the whole new
state at once (:func:`onedemo.library.commit.commit`): unchanged files are left alone and the files of skills the
library no longer keeps are deleted.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from onedemo.errors import LibraryError
from onedemo.jsonfile import dumps, read_json, read_text
from onedemo.library.commit import commit, consistent, recover_library
from onedemo.library.layout import PREDICATES_FILE, SKILLS_DIR
from onedemo.library.lock import locked
from onedemo.scene.predicate_file import load_predicates
from onedemo.scene.predicates import PredicateSet, default_predicates
from onedemo.skill.model import Skill
from onedemo.skill.record import RecordError, skill_from_json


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
    def relations(self) -> str | None:
        """The text of the library's predicates file (copied into plan folders and kept on save), if it has one.

        Raises:
            LibraryError: The file cannot be read.
        """
        file = self.predicates_file
        return read_text(file, LibraryError) if file is not None else None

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
    """Reads every skill record of a library folder, after recovering what a killed writer left.

    Args:
        path: The library folder.
        must_exist: Raise when the folder holds no library (else return an empty one).

    Raises:
        LibraryError: A record is unreadable or malformed, the library is locked for longer than
            :data:`onedemo.library.lock.LOCK_TIMEOUT_S`, or there is no library and ``must_exist``.
    """
    path = Path(path)
    if not path.is_dir():
        return _read_skills(path, must_exist)
    with consistent(path):
        return _read_skills(path, must_exist)


def _read_skills(path: Path, must_exist: bool) -> Library:
    folder = path / SKILLS_DIR
    if not folder.is_dir():
        if must_exist:
            raise LibraryError(str(path), 0, f"expected a skill library with a {SKILLS_DIR}/ folder, found none")
        return Library(path, ())
    skills = [_read_record(file) for file in sorted(folder.glob("*.json"))]
    return Library(path, tuple(sorted(skills, key=lambda s: s.name)))


def _read_record(file: Path) -> Skill:
    try:
        skill = skill_from_json(read_json(file, LibraryError))
    except RecordError as err:
        raise LibraryError(str(file), 0, str(err)) from err
    if skill.name != file.stem:
        raise LibraryError(str(file), 0, f"field 'name': expected {file.stem!r}, found {skill.name!r}")
    return skill


def save_library(path: Path | str, skills: Sequence[Skill], rendered: Mapping[str, str]) -> Library:
    """Commits the library's new state as one unit (:mod:`onedemo.library.commit`), under the exclusive lock.

    Every record is checked as :func:`load_library` checks it before anything is written. Files whose text does
    not change are left alone; the records and programs of skills the library no longer keeps are deleted.

    Args:
        path: The library folder.
        skills: Every skill the library keeps.
        rendered: The other files, relative path → text (``domain.pddl``, ``skills/<skill>.drl``).

    Raises:
        LibraryError: A record would not load back, the folder cannot be written, or the lock cannot be taken.
    """
    path = Path(path)
    ordered = tuple(sorted(skills, key=lambda s: s.name))
    files = dict(rendered)
    for skill in ordered:
        files[f"{SKILLS_DIR}/{skill.name}.json"] = _record_text(path, skill)
    with locked(path):
        try:
            recover_library(path)
            commit(path, {relative: text.encode("utf-8") for relative, text in files.items()})
        except OSError as err:
            raise LibraryError(
                str(path), 0, f"expected a writable library folder, found {err.strerror or err}"
            ) from err
    return Library(path, ordered)


def _record_text(path: Path, skill: Skill) -> str:
    """The record of a skill, refused when :func:`load_library` would refuse it: a library is always readable."""
    record = skill.to_json()
    try:
        skill_from_json(record)
    except RecordError as err:
        raise LibraryError(str(path / SKILLS_DIR / f"{skill.name}.json"), 0, f"{err}; nothing was written") from err
    return dumps(record)
