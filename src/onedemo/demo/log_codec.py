"""The JSON Lines format of demonstration logs: a header line, then frames and button events in time order.

A log (``docs/formats.md``) is a header naming the nodes, then frames (observed poses and the gripper state)
and the events ``start``, ``waypoint`` and ``stop``. The header and the frames are parsed by the scene codec
(:mod:`onedemo.scene.codec`, which scene files share); this module owns what only a log has: the line
structure, the events, time never going backwards and the structure of the events (:func:`check_events`: no
stop without start, no start inside a segment, no waypoint outside one, no segment without frames, none left
open). Every fault raises a :class:`~onedemo.errors.LogError` naming file, line and field.

A log is read in one pass (:class:`LogReader`): the bytes are hashed, decoded and cut into lines chunk by
chunk, and each record is validated and handed on as soon as its line is read, so a reader of a long log
keeps only what it wants of it. The errors are the ones reading the whole file first would give, in the
same order of precedence. A pose met again (a still object, frame after frame) is validated once.
"""

from __future__ import annotations

import codecs
import hashlib
import os
from collections.abc import Container, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO, Literal, NoReturn

from onedemo.errors import InputError, LogError
from onedemo.geometry import Pose
from onedemo.jsonfile import LOG_MAX_BYTES, JsonObject, check_input_file, is_number, parse_json_line
from onedemo.scene.codec import brief, parse_frame, parse_header
from onedemo.scene.model import Header, Observation

DEMO_FORMAT = "onedemo-demo"
EventKind = Literal["start", "waypoint", "stop"]
EVENTS: tuple[EventKind, ...] = ("start", "waypoint", "stop")
CHUNK_BYTES = 2**20
"""How much of a log is read at a time."""
_BOM = "\ufeff"
_LINE_BREAKS = frozenset("\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029")  # where str.splitlines cuts


@dataclass(frozen=True)
class Event:
    """A button press: ``start``, ``waypoint`` or ``stop`` at ``t_s``."""

    t_s: float
    kind: EventKind


Record = Observation | Event


def read_records(path: Path | str) -> tuple[Header, tuple[Record, ...], tuple[int, ...], str]:
    """Reads and validates a demonstration log: its header, records, the file line of each record and its SHA-256.

    Args:
        path: The ``.jsonl`` file.

    Returns:
        The header, the frames and events in file order, the 1-based line of each, and the hex SHA-256 of the
        file's bytes (computed from the bytes read, so it is the hash of exactly what was parsed).

    Raises:
        LogError: The file is unreadable or malformed; the message names line and field.
    """
    reader = LogReader(path)
    records: list[Record] = []
    lines: list[int] = []
    for record, line in reader.records():
        records.append(record)
        lines.append(line)
    return reader.header, tuple(records), tuple(lines), reader.sha256


class LogReader:
    """One pass over a demonstration log: the header on opening, then each record as it is read.

    The file is read in chunks of :data:`CHUNK_BYTES`, hashed and decoded as it comes, and cut into lines as
    :meth:`str.splitlines` cuts the whole text. Each line is validated when it is reached; the start/stop
    structure is checked as the records pass and its first fault raised at the end of the file. A fault
    anywhere makes the reader go on to the end without parsing, so that the error raised is the one reading
    the whole file first would give: too large, then binary data (a NUL byte anywhere), then invalid UTF-8
    (at its line), then the first malformed line, then the structure of the events.

    Attributes:
        path: The file.
        header: The validated header (read when the reader is made).
        sha256: The hex SHA-256 of the bytes read, once :meth:`records` is exhausted.
    """

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self.sha256 = ""
        self._hash = hashlib.sha256()
        self._size = 0
        self._newlines = 0
        self._binary = False
        self._invalid_line = 0
        self._handle: BinaryIO | None = None
        self._decoder = codecs.getincrementaldecoder("utf-8")()
        self._lines = self._read_lines()
        self.header = self._read_header()

    def records(self) -> Iterator[tuple[Record, int]]:
        """Yields each frame or event with its file line, validated; the SHA-256 is set at the end.

        Raises:
            LogError: The file is unreadable or malformed; the message names line and field.
        """
        path, header = self.path, self.header
        known = frozenset(node.name for node in header.nodes)
        poses: dict[bytes, Pose] = {}
        events = EventCheck(str(path))
        closed = False
        last_t = -float("inf")
        for n, line in self._lines:
            try:
                record = parse_record(parse_json_line(line, path, n, LogError), path, n, header, closed, known, poses)
                if record.t_s < last_t:
                    raise LogError(
                        str(path), n, f"field 't': t went backwards, expected at least {last_t}, found {record.t_s}"
                    )
            except LogError as err:
                self._fail(err)
            last_t = record.t_s
            if isinstance(record, Observation):
                closed = record.gripper_closed
            events.add(record, n)
            yield record, n
        events.finish()
        self.sha256 = self._hash.hexdigest()

    def _read_header(self) -> Header:
        for n, line in self._lines:
            try:
                return parse_header(parse_json_line(line, self.path, n, LogError), self.path, n, (DEMO_FORMAT,))
            except LogError as err:
                self._fail(err)
        raise LogError(str(self.path), 1, "expected a header line, found an empty file")

    def _read_lines(self) -> Iterator[tuple[int, str]]:
        """Yields ``(line, text)`` for every non-blank line, numbered as :meth:`str.splitlines` numbers them."""
        check_input_file(self.path, LogError)
        try:
            fd = os.open(self.path, os.O_RDONLY | os.O_NONBLOCK)  # never blocks, should a FIFO replace the file
            handle = os.fdopen(fd, "rb")
        except OSError as err:
            raise LogError(str(self.path), 0, f"expected a readable file, found {err.strerror or err}") from err
        with handle:
            self._handle = handle
            carry, number, first = "", 0, True
            while True:
                chunk = self._chunk()
                text = self._decode(chunk)
                if self._binary or self._invalid_line or self._size > LOG_MAX_BYTES:
                    self._fail(None)
                if first and text:
                    text, first = text.removeprefix(_BOM), False
                buffer = carry + text
                lines = buffer.splitlines()
                carry = ""
                if chunk and buffer:  # the last line may go on in the next chunk (and "\r" may be half of "\r\n")
                    if buffer[-1] not in _LINE_BREAKS:
                        carry = lines.pop()
                    elif buffer[-1] == "\r":
                        carry = lines.pop() + "\r"
                for line in lines:
                    number += 1
                    if line.strip():
                        yield number, line
                if not chunk:
                    return

    def _chunk(self) -> bytes:
        """The next bytes of the file (empty at its end), hashed and checked for size and NUL bytes."""
        assert self._handle is not None
        try:
            chunk = self._handle.read(CHUNK_BYTES)
        except OSError as err:
            raise LogError(str(self.path), 0, f"expected a readable file, found {err.strerror or err}") from err
        self._size += len(chunk)
        self._hash.update(chunk)
        self._binary = self._binary or b"\x00" in chunk
        return chunk

    def _decode(self, chunk: bytes) -> str:
        """The text of ``chunk``; on invalid UTF-8, notes its line (counting newline bytes, as ``read_text`` does)."""
        if self._invalid_line:
            return ""
        pending = len(self._decoder.getstate()[0])  # bytes of a character begun in the previous chunk
        try:
            text = self._decoder.decode(chunk, final=not chunk)
        except UnicodeDecodeError as err:
            self._invalid_line = self._newlines + chunk[: max(err.start - pending, 0)].count(b"\n") + 1
            return ""
        self._newlines += chunk.count(b"\n")
        return text

    def _fail(self, error: LogError | None) -> NoReturn:
        """Reads to the end of the file, then raises the error reading it whole would have raised first."""
        while self._size <= LOG_MAX_BYTES:
            chunk = self._chunk()
            self._decode(chunk)
            if not chunk:
                break
        where = str(self.path)
        if self._size > LOG_MAX_BYTES:
            raise LogError(where, 0, f"expected a file of at most {LOG_MAX_BYTES // 2**30} GiB, found more")
        if self._binary:
            raise LogError(where, 0, "expected a UTF-8 text file, found binary data")
        if self._invalid_line:
            raise LogError(where, self._invalid_line, "expected UTF-8 text, found invalid bytes")
        assert error is not None
        raise error


def parse_record(
    value: Mapping[str, object],
    path: Path,
    line: int,
    header: Header,
    closed: bool,
    known: Container[str] | None = None,
    poses: dict[bytes, Pose] | None = None,
) -> Record:
    """Validates one line after the header: an event, or a frame (``closed`` is the gripper state so far).

    ``known`` (the header's node names) and ``poses`` (the poses validated so far) spare a reader of many
    lines the same work on every line; see :func:`parse_frame`.
    """
    where = (str(path), line)
    t = value.get("t")
    if not isinstance(t, int | float) or not is_number(t):
        raise LogError(*where, f"field 't': expected a finite number of seconds, found {brief(t)}")
    if "event" in value:
        kind = next((k for k in EVENTS if k == value["event"]), None)
        if kind is None:
            found = brief(value["event"])
            raise LogError(*where, f"field 'event': expected one of start, waypoint, stop, found {found}")
        return Event(float(t), kind)
    return parse_frame(value, path, line, header, closed, float(t), known, poses)


def check_events(
    records: Sequence[Record],
    lines: Sequence[int],
    source: str,
    error: type[InputError] = LogError,
    frames_between: bool = True,
) -> None:
    """Checks the start/stop structure of a log's records, or of button presses alone.

    Starts and stops alternate, a waypoint falls inside a segment, every segment is closed and, when
    ``frames_between``, holds at least one frame.

    Args:
        records: Frames and events in time order (frames may be absent).
        lines: The file line of each record, for messages.
        source: The file, for messages.
        error: The error to raise.
        frames_between: Whether a segment must hold a frame.

    Raises:
        InputError: Of class ``error``, naming the offending event's line.
    """
    check = EventCheck(source, error, frames_between)
    for record, line in zip(records, lines, strict=True):
        check.add(record, line)
        check.raise_fault()
    check.finish()


class EventCheck:
    """:func:`check_events` one record at a time: the first fault is kept and raised by :meth:`finish`."""

    def __init__(self, source: str, error: type[InputError] = LogError, frames_between: bool = True) -> None:
        self._source, self._error, self._frames_between = source, error, frames_between
        self._open_line = 0
        self._frames = 0
        self._fault: InputError | None = None

    def add(self, record: Record, line: int) -> None:
        """Takes the next record (a fault after the first is not looked for)."""
        if self._fault is not None:
            return
        if isinstance(record, Observation):
            self._frames += 1
            return
        if record.kind == "start":
            if self._open_line:
                self._set(line, f"field 'event': start inside the segment started at line {self._open_line}")
            else:
                self._open_line, self._frames = line, 0
        elif record.kind == "stop":
            if not self._open_line:
                self._set(line, "field 'event': stop without start")
            elif self._frames_between and self._frames == 0:
                self._set(line, f"field 'event': the segment started at line {self._open_line} has no frames")
            else:
                self._open_line = 0
        elif not self._open_line:
            self._set(line, "field 'event': waypoint outside a segment")

    def raise_fault(self) -> None:
        """Raises the first fault found so far, if any."""
        if self._fault is not None:
            raise self._fault

    def finish(self) -> None:
        """Raises the first fault, or the fault of a segment left open at the end."""
        self.raise_fault()
        if self._open_line:
            message = "field 'event': expected a stop for this start, found the end of the file"
            raise self._error(self._source, self._open_line, message)

    def _set(self, line: int, message: str) -> None:
        self._fault = self._error(self._source, line, message)


def event_json(event: Event) -> JsonObject:
    """An event as a JSON object."""
    return {"event": event.kind, "t": event.t_s}
