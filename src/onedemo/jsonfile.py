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
import re
import stat
import sys
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, TypeAlias, TypeGuard

from onedemo.errors import InputError

JsonValue: TypeAlias = "bool | int | float | str | Sequence[JsonValue] | Mapping[str, JsonValue] | None"
"""A JSON value as onedemo writes it: any sequence is written as an array, any mapping with string keys as an
object (so that a tuple or a :class:`onedemo.frozen.FrozenMap` is a value as it is)."""
JsonObject: TypeAlias = "dict[str, JsonValue]"
"""A JSON object onedemo writes (a record, a report, an answer of the pendant): built field by field, then
dumped."""

LOG_MAX_BYTES = 4 * 2**30
"""The largest demonstration log read (4 GiB): a million frames of a small cell take about 700 MB."""
FILE_MAX_BYTES = 64 * 2**20
"""The largest scene file, skill record, plan, program or events file read (64 MiB)."""
YAML_MAX_BYTES = 2**20
"""The largest YAML file read (1 MiB): camera, markers, topics and predicates files (the YAML parser is slow)."""
MAX_DEPTH = 100
"""The deepest nesting of arrays and objects (or YAML collections) accepted in an input file."""
_BOM = "\ufeff"
_STRING = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"?')  # a JSON string, or an unterminated one to the end
_BRACKET = re.compile(r"[\[\]{}]")
_INNERMOST = re.compile(r"\[[^\[\]{}]*\]|\{[^\[\]{}]*\}")


def check_input_file(path: Path, error: type[InputError] = InputError, limit_bytes: int = LOG_MAX_BYTES) -> int:
    """Checks, before opening it, that ``path`` is a regular file of at most ``limit_bytes``; returns its size.

    A FIFO would block the reader and a device such as ``/dev/zero`` never ends, so anything that is not a
    regular file is refused without being opened.

    Raises:
        InputError: (of type ``error``) the file is missing, not a regular file, or too large.
    """
    try:
        info = path.stat()
    except OSError as err:
        raise error(str(path), 0, f"expected a readable file, found {err.strerror or err}") from err
    return _check_stat(info, path, error, limit_bytes)


def _check_stat(info: os.stat_result, path: Path, error: type[InputError], limit_bytes: int) -> int:
    if not stat.S_ISREG(info.st_mode):
        raise error(str(path), 0, f"expected a regular file, found {_file_kind(info.st_mode)}")
    if info.st_size > limit_bytes:
        raise error(str(path), 0, f"expected a file of at most {_size(limit_bytes)}, found {info.st_size} bytes")
    return info.st_size


def _file_kind(mode: int) -> str:
    kinds = {stat.S_ISDIR: "a folder", stat.S_ISFIFO: "a FIFO", stat.S_ISCHR: "a character device"}
    kinds |= {stat.S_ISBLK: "a block device", stat.S_ISSOCK: "a socket"}
    return next((name for test, name in kinds.items() if test(mode)), "a special file")


def _size(limit_bytes: int) -> str:
    return f"{limit_bytes // 2**30} GiB" if limit_bytes % 2**30 == 0 else f"{limit_bytes // 2**20} MiB"


def read_text(path: Path, error: type[InputError] = InputError, limit_bytes: int = LOG_MAX_BYTES) -> str:
    """Reads a UTF-8 text file, refusing special, oversized, unreadable and binary files with a clear error.

    A UTF-8 byte-order mark at the start of the file is dropped (JSON and YAML alike); line numbers are
    unchanged.

    Args:
        path: The file.
        error: The :class:`InputError` subclass to raise.
        limit_bytes: The largest size accepted (:data:`LOG_MAX_BYTES`, :data:`FILE_MAX_BYTES`, :data:`YAML_MAX_BYTES`).
    """
    check_input_file(path, error, limit_bytes)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)  # never blocks, should a FIFO replace the file meanwhile
        with os.fdopen(fd, "rb") as handle:
            _check_stat(os.fstat(handle.fileno()), path, error, limit_bytes)
            data = handle.read(limit_bytes + 1)
    except OSError as err:
        raise error(str(path), 0, f"expected a readable file, found {err.strerror or err}") from err
    if len(data) > limit_bytes:
        raise error(str(path), 0, f"expected a file of at most {_size(limit_bytes)}, found more")
    if b"\x00" in data:
        raise error(str(path), 0, "expected a UTF-8 text file, found binary data")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data[: err.start].count(b"\n") + 1
        raise error(str(path), line, "expected UTF-8 text, found invalid bytes") from err
    return text[1:] if text.startswith(_BOM) else text


def read_json(path: Path, error: type[InputError] = InputError, limit_bytes: int = FILE_MAX_BYTES) -> Any:
    """Reads a file holding one JSON document (:func:`read_text`, then :func:`loads_checked`)."""
    return loads_checked(read_text(path, error, limit_bytes), path, error)


def parse_json_line(text: str, path: Path, line: int, error: type[InputError] = InputError) -> dict[str, Any]:
    """Parses one line holding a JSON object (checked as by :func:`loads_checked`)."""
    value = _loads(text, path, line, error)
    if not isinstance(value, dict):
        raise error(str(path), line, f"expected a JSON object, found {type(value).__name__}")
    return value


def loads_checked(text: str, path: Path, error: type[InputError] = InputError) -> Any:
    """Parses a whole JSON document, refusing what ``json.loads`` lets through or chokes on.

    Refused, with the line where it can be told: invalid JSON, ``NaN`` and ``Infinity``, a key given twice in
    one object, and nesting deeper than :data:`MAX_DEPTH`. Numbers beyond the range of a float (``1e400``, a
    400-digit integer) are parsed (as ``inf``, as an ``int``) for the field's own check to refuse them with the
    field's name: :func:`is_number` is false for both.

    Raises:
        InputError: (of type ``error``) any of the above.
    """
    return _loads(text, path, 0, error)


class _RefusedError(ValueError):
    """A value the checked parser refuses; ``line`` is filled in once known."""

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message
        self.line = 0


def _loads(text: str, path: Path, line: int, error: type[InputError]) -> Any:
    """``line`` is the file line of a one-line ``text``, or 0 for a document whose own lines count."""
    depth_line = _too_deep(text)
    if depth_line:
        where = line or depth_line
        raise error(str(path), where, f"expected JSON nested at most {MAX_DEPTH} deep, found deeper nesting")
    what = "a JSON object" if line else "a JSON document"
    try:
        return _DECODER.decode(text)
    except json.JSONDecodeError as err:
        where = line or err.lineno
        raise error(str(path), where, f"expected {what}, found invalid JSON ({err.msg})") from err
    except _RefusedError as err:
        where = line or _line_of_refusal(text)
        raise error(str(path), where, f"expected {what}, found {err.message}") from err
    except ValueError as err:  # an integer of more than 4,300 digits
        raise error(str(path), line, f"expected {what}, found a number too long to read") from err
    except RecursionError as err:  # only when the stack was already deep: the nesting is bounded above
        raise error(str(path), line, f"expected JSON nested at most {MAX_DEPTH} deep, found deeper nesting") from err


def _too_deep(text: str) -> int:
    """The line where nesting first exceeds :data:`MAX_DEPTH` (outside strings), else 0.

    Fast for ordinary text: a text with few brackets cannot be deep, and otherwise the innermost pairs are
    removed in passes of a regular expression (one pass per level); only a text found too deep is walked
    bracket by bracket, to find the line.
    """
    if text.count("[") + text.count("{") <= MAX_DEPTH:  # the fast path of every ordinary line
        return 0
    bare = _STRING.sub("", text)
    for _ in range(MAX_DEPTH):
        bare, removed = _INNERMOST.subn("0", bare)
        if not removed:
            break
    if "[" not in bare and "{" not in bare:
        return 0
    return _deep_line(text)  # too deep, or unbalanced (then deep only if walking it says so)


def _deep_line(text: str) -> int:
    """The line of the first bracket nested deeper than :data:`MAX_DEPTH`, or 0."""
    bare = _STRING.sub(lambda m: "\n" * m.group().count("\n"), text)
    opened = 0
    for match in _BRACKET.finditer(bare):
        opened += 1 if match.group() in "[{" else -1
        if opened > MAX_DEPTH:
            return bare.count("\n", 0, match.start()) + 1
    return 0


def _line_of_refusal(text: str) -> int:
    """The line of the innermost object holding a refused value, by parsing again with the Python scanner."""
    decoder = json.JSONDecoder(parse_constant=_reject_constant, object_pairs_hook=_unique_keys)
    plain_object = json.decoder.JSONObject  # type: ignore[attr-defined]

    def parse_object(s_and_end: tuple[str, int], *args: object) -> object:
        try:
            return plain_object(s_and_end, *args)
        except _RefusedError as err:
            if not err.line:
                err.line = text.count("\n", 0, s_and_end[1]) + 1
            raise

    decoder.parse_object = parse_object  # type: ignore[attr-defined]
    decoder.scan_once = json.scanner.py_make_scanner(decoder)  # type: ignore[attr-defined]
    try:
        decoder.decode(text)
    except _RefusedError as err:
        return err.line or 1
    except (ValueError, RecursionError):
        pass
    return 0


def _unique_keys(pairs: list[tuple[str, object]]) -> dict[str, object]:
    value = dict(pairs)
    if len(value) != len(pairs):
        seen: set[str] = set()
        for key, _ in pairs:
            if key in seen:
                raise _RefusedError(f"the key {_brief_text(key)} twice in one object")
            seen.add(key)
    return value


def _brief_text(text: str) -> str:
    return repr(text) if len(text) <= 40 else repr(text[:37] + "...")


def _reject_constant(name: str) -> float:
    raise _RefusedError(f"{name}, which is not a number")


_DECODER = json.JSONDecoder(parse_constant=_reject_constant, object_pairs_hook=_unique_keys)


def is_number(value: object) -> TypeGuard[int | float]:
    """Whether ``value`` is a finite JSON number (not a bool) that fits a float."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    if isinstance(value, int):
        return abs(value) <= sys.float_info.max
    return math.isfinite(value)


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
