"""The library's lock: ``fcntl.flock`` on ``LIB/.lock``, exclusive for a writer, shared for a reader.

A learn holds the lock exclusively for its whole read-modify-write, so two learns into one library run one after
the other and neither loses the other's skills. :func:`locked` first makes the folder when an exclusive lock is
asked for and it is missing, opens the lock file (read-only when the library is, with no lock file at all for a
read-only library nobody can have written to), and then polls a non-blocking ``flock``: a process that has to wait
says so once (on stderr by default) and gives up with a :class:`LibraryError` naming the lock after ``timeout_s``.
After taking the lock the file is checked to be the one at the path (same device and inode), so a lock file removed
meanwhile (a failed first learn removes the folder it created) is never trusted: the loop locks the one at the path
again. The lock is reentrant within a thread (a learn reads and saves the library while holding it): a thread-local
table of the libraries held, by real path, makes a nested call hold nothing more. On release, a folder the call
created and left holding only the lock file is removed again, so a learn that failed leaves no trace.

**Ownership.** A long-running writer (``onedemo teach``) owns a library for its whole life with :func:`owned`: an
exclusive non-blocking ``flock`` on ``LIB/.owner``, which holds the owner's process id. Another owner is refused
at once, and so is an exclusive :func:`locked` from any other process (a ``learn``): it tests ``LIB/.owner`` with
a non-blocking shared ``flock`` first and raises a :class:`LibraryError` naming the owning process instead of
waiting. Readers (shared locks) are not affected, and the owning process itself (any of its threads) goes on
taking :func:`locked` as usual.
"""

from __future__ import annotations

import errno
import fcntl
import os
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from onedemo.errors import LibraryError

LOCK_FILE = ".lock"
OWNER_FILE = ".owner"
"""Held by a process that owns the library for its whole life (``onedemo teach``), with its process id."""
LOCK_TIMEOUT_S = 60.0
"""How long a learn waits for another one before it gives up."""
_POLL_S = 0.05
_HELD = threading.local()
"""The libraries this thread holds locked (real path → shared), so that :func:`locked` is reentrant."""
_OWNED: set[str] = set()
"""The libraries this process owns (real paths): its own exclusive locks are not refused."""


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
    if not shared and key not in _OWNED:
        _refuse_if_owned(path)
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


@contextmanager
def owned(path: Path | str, by: str = "onedemo teach") -> Iterator[None]:
    """Owns the library for the whole block: other processes' writers are refused at once, not made to wait.

    The folder is made when missing. ``LIB/.owner`` is left in place afterwards (holding no lock, it refuses
    nothing).

    Args:
        path: The library folder.
        by: Who owns it, in words, for the message another process gets.

    Raises:
        LibraryError: Another process owns the library, or the folder cannot be written.
    """
    path = Path(path)
    key = os.path.realpath(path)
    if key in _OWNED:
        raise LibraryError(str(path), 0, "expected a library this process does not own yet, found it owned")
    _made_folder(path)
    file = path / OWNER_FILE
    try:
        fd = os.open(file, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as err:
        raise LibraryError(str(file), 0, f"expected a writable library folder, found {err.strerror}") from err
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        owner = _owner_text(fd)
        os.close(fd)
        raise LibraryError(
            str(path), 0, f"expected a library no other process owns, found it in use by {owner}"
        ) from None
    os.ftruncate(fd, 0)
    os.write(fd, f"{os.getpid()} {by}\n".encode())
    _OWNED.add(key)
    try:
        yield
    finally:
        _OWNED.discard(key)
        os.close(fd)


def _refuse_if_owned(path: Path) -> None:
    """Raises at once when another process owns the library (:func:`owned`)."""
    try:
        fd = os.open(path / OWNER_FILE, os.O_RDONLY)
    except OSError:
        return  # no owner file: nobody ever owned it
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        owner = _owner_text(fd)
        raise LibraryError(
            str(path), 0, f"expected a library no other process owns, found it in use by {owner}: stop it first"
        ) from None
    finally:
        os.close(fd)


def _owner_text(fd: int) -> str:
    """Who owns the library, from the owner file: ``onedemo teach (process 1234)``."""
    try:
        text = os.pread(fd, 200, 0).decode("utf-8", errors="replace").strip()
    except OSError:
        text = ""
    pid, _, by = text.partition(" ")
    return f"{by or 'another process'} (process {pid})" if pid.isdigit() else "another process"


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
