"""The crash-safe commit of a library's new state: a redo journal, and recovery from what a killed writer left.

A write changes the library from one whole state to the next, never to a mix, whenever the process dies:

1. every new or changed file is written into a fresh staging folder ``LIB/.staging-<random>/`` and fsynced;
2. the journal ``LIB/.commit.json`` is written atomically (temporary file, fsync, rename): it names the staging
   folder, every file to install with its SHA-256, and the stale skill files to delete. Its rename is the commit
   point: without a journal the library is its old state, with one it is the new state;
3. roll forward: each staged file is renamed over its target (the domain last), the stale files are deleted, the
   folders fsynced, then the journal is removed and the staging folder deleted.

:func:`recover_library`, run under the exclusive lock at every open, finishes what a killed writer left: a journal
is rolled forward again (each step is idempotent: a file already in place is recognised by its SHA-256); without
one, staging folders and ``*.tmp`` files are deleted, which rolls back. A journal read back is checked first, so a
tampered one can name nothing but the library's own files. :func:`consistent` holds the shared lock on a library
with nothing left to recover, taking the exclusive lock to recover first when needed, so readers never see a
commit half applied.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import tempfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import TypedDict

from onedemo.errors import LibraryError
from onedemo.jsonfile import dumps, read_json, write_atomic
from onedemo.library.layout import DOMAIN_FILE, PREDICATES_FILE, SKILLS_DIR
from onedemo.library.lock import locked

JOURNAL_FILE = ".commit.json"
STAGING_PREFIX = ".staging-"
_LIBRARY_FILE = re.compile(
    rf"{re.escape(DOMAIN_FILE)}|{re.escape(PREDICATES_FILE)}|{SKILLS_DIR}/[^./][^/]*\.(json|drl)"
)


class Journal(TypedDict):
    """The commit journal ``LIB/.commit.json``: the staging folder, each file to install by its hash, what to delete."""

    format: str
    version: int
    staging: str
    write: dict[str, str]
    delete: list[str]


def commit(path: Path, files: Mapping[str, bytes]) -> None:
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
    journal: Journal = {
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


def _roll_forward(path: Path, journal: Journal) -> None:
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


def _read_journal(file: Path) -> Journal:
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
    return {
        "format": "onedemo-commit",
        "version": 1,
        "staging": staging,
        "write": {str(k): str(v) for k, v in write.items()},
        "delete": [str(k) for k in delete],
    }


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
def consistent(path: Path) -> Iterator[None]:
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
