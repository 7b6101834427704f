"""Checked reading of the JSON files onedemo takes as input, and atomic writing of its outputs.

Every check names the file, the line and the field, says what was expected and what was found, and raises
:class:`onedemo.errors.InputError` (or the subclass given), so that the command line can print one line and
exit 2. Writes go to a temporary file in the target folder, then ``os.replace`` it: a reader never sees half a
file and an interrupted write leaves the old one.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

from onedemo.errors import InputError


def read_text(path: Path, error: type[InputError] = InputError) -> str:
    """Reads a UTF-8 text file, refusing unreadable and binary files with a clear error."""
    try:
        data = path.read_bytes()
    except OSError as err:
        raise error(str(path), 0, f"expected a readable file, found {err.strerror or err}") from err
    if b"\x00" in data:
        raise error(str(path), 0, "expected a UTF-8 text file, found binary data")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data[: err.start].count(b"\n") + 1
        raise error(str(path), line, "expected UTF-8 text, found invalid bytes") from err


def parse_json_line(text: str, path: Path, line: int, error: type[InputError] = InputError) -> dict[str, Any]:
    """Parses one line holding a JSON object."""
    try:
        value = json.loads(text, parse_constant=_reject_constant)
    except (json.JSONDecodeError, ValueError) as err:
        raise error(str(path), line, f"expected a JSON object, found invalid JSON ({err})") from err
    if not isinstance(value, dict):
        raise error(str(path), line, f"expected a JSON object, found {type(value).__name__}")
    return value


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a number")


def is_number(value: object) -> bool:
    """Whether ``value`` is a finite JSON number (not a bool)."""
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def write_atomic(path: Path, text: str) -> None:
    """Writes ``text`` to ``path`` atomically (temporary file in the same folder, then rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes the file private; a written file gets the usual mode
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def dumps(value: object) -> str:
    """Deterministic pretty JSON: sorted keys, two-space indent, trailing newline."""
    return json.dumps(value, indent=2, sort_keys=True, ensure_ascii=False) + "\n"
