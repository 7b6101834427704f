"""The skill library on disk (docs/formats.md, "The skill library on disk"), read and written as one unit.

``LIB/domain.pddl`` holds every kept skill; ``LIB/skills/<skill>.json`` is each skill's full record and
``LIB/skills/<skill>.drl`` its Doosan DRL function. :func:`load_library` validates every record
(:func:`onedemo.skill.model.skill_from_json`) and names the file and field of a bad one. :func:`save_library` is
given every file already rendered (the records it serialises itself; the domain and the programs come from the
planning and code layers above, through :func:`onedemo.app.learn.save_skills`), and refuses to write a record
that :func:`load_library` would refuse, so a library onedemo wrote always reads back.

**Lock.** :func:`locked` holds ``fcntl.flock`` on ``LIB/.lock``: exclusive for a writer, shared for a reader. A
learn holds it exclusively for its whole read-modify-write, so two learns into one library run one after the
other and neither loses the other's skills. A process that has to wait says so once on stderr and gives up with a
:class:`LibraryError` naming the lock after ``timeout_s``. The lock is reentrant within a thread (a learn reads
and saves the library while holding it). After taking the lock the file is checked to be the one at the path, so a
lock file removed meanwhile (a failed first learn removes the folder it created) is never trusted.

**Commit.** A write changes the library from one whole state to the next, never to a mix, whenever the process
dies (redo journal):

1. every new or changed file is written into a fresh staging folder ``LIB/.staging-<random>/`` and fsynced;
2. the journal ``LIB/.commit.json`` is written atomically (temporary file, fsync, rename): it names the staging
   folder, every file to install with its SHA-256, and the stale skill files to delete. Its rename is the commit
   point: without a journal the library is its old state, with one it is the new state;
3. roll forward: each staged file is renamed over its target (the domain last), the stale files are deleted, the
   folders fsynced, then the journal is removed and the staging folder deleted.

Every open (:func:`load_library`, and so the start of every learn, and :func:`save_library`) first recovers what
a killed writer left, under the exclusive lock: a journal is rolled forward again (each step is idempotent: a
file already in place is recognised by its SHA-256); without one, staging folders and ``*.tmp`` files are
deleted, which rolls back. Readers hold the shared lock, so they never see a commit half applied.
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import os
import re
import shutil
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager, suppress
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from onedemo.errors import LibraryError
from onedemo.jsonfile import dumps, read_json, write_atomic
from onedemo.scene.predicate_file import load_predicates
from onedemo.scene.predicates import PredicateSet, default_predicates
from onedemo.skill.model import RecordError, Skill, skill_from_json

DOMAIN_FILE = "domain.pddl"
SKILLS_DIR = "skills"
PREDICATES_FILE = "predicates.yaml"
"""The user relations the library's skills were learned with, when there are any (``learn --predicates``)."""
LOCK_FILE = ".lock"
JOURNAL_FILE = ".commit.json"
STAGING_PREFIX = ".staging-"
LOCK_TIMEOUT_S = 60.0
"""How long a learn waits for another one before it gives up."""
_POLL_S = 0.05
_LIBRARY_FILE = re.compile(
    rf"{re.escape(DOMAIN_FILE)}|{re.escape(PREDICATES_FILE)}|{SKILLS_DIR}/[^./][^/]*\.(json|drl)"
)
_HELD = threading.local()
"""The libraries this thread holds locked (real path → shared), so that :func:`locked` is reentrant."""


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
    """Reads every skill record of a library folder, after recovering what a killed writer left.

    Args:
        path: The library folder.
        must_exist: Raise when the folder holds no library (else return an empty one).

    Raises:
        LibraryError: A record is unreadable or malformed, the library is locked for longer than
            :data:`LOCK_TIMEOUT_S`, or there is no library and ``must_exist``.
    """
    path = Path(path)
    if not path.is_dir():
        return _read_skills(path, must_exist)
    with _consistent(path):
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
    """Commits the library's new state as one unit (see the module docstring), under the exclusive lock.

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
            _commit(path, {relative: text.encode("utf-8") for relative, text in files.items()})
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


def _commit(path: Path, files: Mapping[str, bytes]) -> None:
    """Stages the changed files, writes the journal (the commit point) and rolls it forward."""
    changed = {relative: data for relative, data in files.items() if _content(path / relative) != data}
    stale = sorted(
        f"{SKILLS_DIR}/{file.name}"
        for file in (path / SKILLS_DIR).glob("*")
        if file.suffix in (".json", ".drl")
        and not file.name.startswith(".")
        and f"{SKILLS_DIR}/{file.name}" not in files
    )
    if not changed and not stale:
        return
    staging = Path(tempfile.mkdtemp(prefix=STAGING_PREFIX, dir=path))
    try:
        for relative, data in sorted(changed.items()):
            _write_synced(staging / relative, data)
        for folder in (staging / SKILLS_DIR, staging):
            if folder.is_dir():
                _sync_folder(folder)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    journal = {
        "format": "onedemo-commit",
        "version": 1,
        "staging": staging.name,
        "write": {relative: hashlib.sha256(data).hexdigest() for relative, data in sorted(changed.items())},
        "delete": stale,
    }
    write_atomic(path / JOURNAL_FILE, dumps(journal))
    _sync_folder(path)
    _roll_forward(path, journal)


def recover_library(path: Path | str) -> None:
    """Finishes a commit whose journal was written (roll forward), else deletes what a killed writer left.

    Call it holding the exclusive lock; :func:`load_library` and :func:`save_library` do.

    Raises:
        LibraryError: The journal is malformed or names staged files that are gone.
        OSError: The folder cannot be written.
    """
    path = Path(path)
    if (path / JOURNAL_FILE).is_file():
        _roll_forward(path, _read_journal(path / JOURNAL_FILE))
    for staging in path.glob(f"{STAGING_PREFIX}*"):
        shutil.rmtree(staging)
    for leftover in (*path.glob(".*.tmp"), *(path / SKILLS_DIR).glob(".*.tmp")):
        leftover.unlink()


def _needs_recovery(path: Path) -> bool:
    return (
        (path / JOURNAL_FILE).exists()
        or any(path.glob(f"{STAGING_PREFIX}*"))
        or any(path.glob(".*.tmp"))
        or any((path / SKILLS_DIR).glob(".*.tmp"))
    )


def _roll_forward(path: Path, journal: Mapping[str, Any]) -> None:
    """Installs every staged file (each step can be redone), deletes the stale ones, then drops the journal."""
    staging = path / journal["staging"]
    for relative, digest in sorted(journal["write"].items(), key=lambda item: (item[0] == DOMAIN_FILE, item[0])):
        source, target = staging / relative, path / relative
        if source.is_file() and _sha256(source) == digest:
            target.parent.mkdir(exist_ok=True)
            os.replace(source, target)
        elif not (target.is_file() and _sha256(target) == digest):
            raise LibraryError(
                str(path / JOURNAL_FILE), 0, f"expected {relative} staged or in place, found neither: restore a backup"
            )
    for relative in journal["delete"]:
        (path / relative).unlink(missing_ok=True)
    for folder in (path / SKILLS_DIR, path):
        if folder.is_dir():
            _sync_folder(folder)
    (path / JOURNAL_FILE).unlink()
    _sync_folder(path)
    shutil.rmtree(staging, ignore_errors=True)


def _read_journal(file: Path) -> dict[str, Any]:
    """The journal, checked so that a tampered one can touch nothing but the library's own files."""
    try:
        journal = read_json(file, LibraryError)
        staging, write, delete = journal["staging"], journal["write"], journal["delete"]
        valid = (
            isinstance(staging, str)
            and re.fullmatch(rf"{re.escape(STAGING_PREFIX)}[A-Za-z0-9_]+", staging) is not None
            and isinstance(write, dict)
            and all(_LIBRARY_FILE.fullmatch(k) and re.fullmatch("[0-9a-f]{64}", str(v)) for k, v in write.items())
            and isinstance(delete, list)
            and all(isinstance(k, str) and _LIBRARY_FILE.fullmatch(k) for k in delete)
        )
    except (TypeError, KeyError) as err:
        raise LibraryError(str(file), 0, f"expected a commit journal, found no field {err}") from err
    if not valid:
        raise LibraryError(str(file), 0, "expected a commit journal naming library files, found other paths")
    return dict(journal)


def _content(file: Path) -> bytes | None:
    try:
        return file.read_bytes()
    except FileNotFoundError:
        return None


def _sha256(file: Path) -> str:
    return hashlib.sha256(file.read_bytes()).hexdigest()


def _write_synced(file: Path, data: bytes) -> None:
    file.parent.mkdir(parents=True, exist_ok=True)
    with os.fdopen(os.open(file, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666), "wb") as handle:
        handle.write(data)
        handle.flush()
        os.fsync(handle.fileno())


def _sync_folder(folder: Path) -> None:
    """Makes the renames and deletions in a folder durable."""
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextmanager
def _consistent(path: Path) -> Iterator[None]:
    """Holds the shared lock on a library with nothing left to recover (recovering first, exclusively)."""
    with locked(path, shared=True):
        if not _needs_recovery(path):
            yield
            return
    with locked(path):
        try:
            recover_library(path)
        except OSError as err:
            raise LibraryError(str(path), 0, f"expected to finish an interrupted learn, found {err}") from err
        yield


def _tell_waiting(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


@contextmanager
def locked(
    path: Path | str,
    shared: bool = False,
    timeout_s: float = LOCK_TIMEOUT_S,
    on_wait: Callable[[str], None] = _tell_waiting,
) -> Iterator[None]:
    """Holds the library's lock ``LIB/.lock``, creating the folder for an exclusive lock.

    Reentrant within a thread: a nested call (shared inside exclusive included) holds nothing more. A folder this
    call created and left empty is removed again, so a learn that failed leaves no trace.

    Args:
        path: The library folder.
        shared: Take the lock for reading, beside other readers.
        timeout_s: How long to wait for another holder.
        on_wait: Told once, in words, when the lock is busy (default: a line on stderr).

    Raises:
        LibraryError: The lock was busy for ``timeout_s``, or the folder cannot be written.
    """
    path = Path(path)
    key = os.path.realpath(path)
    held = _held_by_this_thread()
    if key in held:
        if held[key] and not shared:
            raise RuntimeError(f"{path}: an exclusive lock was asked for while holding a shared one")
        yield
        return
    fd, created = _acquire(path, shared, timeout_s, on_wait)
    held[key] = shared
    try:
        yield
    finally:
        del held[key]
        if created and [p.name for p in path.iterdir()] == [LOCK_FILE]:
            (path / LOCK_FILE).unlink()
            with suppress(OSError):  # a waiting learn has just made its own lock file in the folder
                path.rmdir()
        if fd is not None:
            os.close(fd)


def _held_by_this_thread() -> dict[str, bool]:
    if not hasattr(_HELD, "locks"):
        _HELD.locks = {}
    held: dict[str, bool] = _HELD.locks
    return held


def _acquire(path: Path, shared: bool, timeout_s: float, on_wait: Callable[[str], None]) -> tuple[int | None, bool]:
    """Locks ``LIB/.lock``, polling until ``timeout_s``, and says whether it made the folder.

    The descriptor is ``None`` when a read-only library has no lock file.
    """
    file = path / LOCK_FILE
    deadline: float | None = None
    while True:
        created = not shared and _made_folder(path)
        try:
            fd = _open_lock(file, shared)
        except FileNotFoundError:  # the folder was removed after a failed first learn: make it again
            continue
        if fd is None:
            return None, False
        while True:
            try:
                fcntl.flock(fd, (fcntl.LOCK_SH if shared else fcntl.LOCK_EX) | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if deadline is None:
                    deadline = time.monotonic() + timeout_s
                    on_wait(f"waiting for another learn into {path} to finish (at most {timeout_s:g} s)")
                if time.monotonic() >= deadline:
                    os.close(fd)
                    raise LibraryError(
                        str(file), 0, f"expected the library to be free, found it locked for {timeout_s:g} s"
                    ) from None
                time.sleep(_POLL_S)
        if _is_at(fd, file):
            return fd, created
        os.close(fd)  # the lock file (or its folder) was removed while we waited: lock the one at the path now


def _made_folder(path: Path) -> bool:
    try:
        path.mkdir(parents=True)
    except FileExistsError:
        return False
    except OSError as err:
        raise LibraryError(str(path), 0, f"expected a writable library folder, found {err.strerror}") from err
    return True


def _open_lock(file: Path, shared: bool) -> int | None:
    try:
        return os.open(file, os.O_RDWR | os.O_CREAT, 0o666)
    except FileNotFoundError:
        if shared:
            raise LibraryError(str(file.parent), 0, "expected a skill library folder, found none") from None
        raise
    except OSError as err:
        if err.errno not in (errno.EACCES, errno.EROFS, errno.EPERM):
            raise LibraryError(str(file), 0, f"expected a library lock file, found {err.strerror}") from err
        try:
            return os.open(file, os.O_RDONLY)
        except FileNotFoundError:
            if shared:
                return None  # a read-only library nobody can have written to since it was made so
            raise LibraryError(
                str(file.parent), 0, f"expected a writable library folder, found {err.strerror}"
            ) from err


def _is_at(fd: int, file: Path) -> bool:
    try:
        here = os.stat(file)
    except FileNotFoundError:
        return False
    there = os.fstat(fd)
    return (here.st_dev, here.st_ino) == (there.st_dev, there.st_ino)
