"""The JSON format of demonstration logs and scene files: header, frames and button events.

A log is JSON Lines: a header naming the nodes, then frames (observed poses and the gripper state) and the
events ``start``, ``waypoint`` and ``stop`` in time order; a scene file is one header and one frame in a
single object (``docs/formats.md``). This module owns that format for every reader and writer: it validates
each part once, at the boundary — the header (format, version, unique names, exactly one gripper, sizes),
each frame (known objects, poses of 7 finite numbers with a unit quaternion, a boolean gripper state) and
the structure of the events (:func:`check_events`: no stop without start, no start inside a segment, no
waypoint outside one, no segment without frames, none left open) — and raises an
:class:`~onedemo.errors.InputError` naming file, line and field. :func:`header_json` and :func:`frame_json`
are the inverse, giving deterministic JSON objects.

A log is read in one pass (:class:`LogReader`): the bytes are hashed, decoded and cut into lines chunk by
chunk, and each record is validated and handed on as soon as its line is read, so a reader of a long log
keeps only what it wants of it. The errors are the ones reading the whole file first would give, in the
same order of precedence. A pose met again (a still object, frame after frame) is validated once.
"""

from __future__ import annotations

import codecs
import hashlib
import json
import marshal
import os
from collections.abc import Container, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO, Literal, NoReturn

from onedemo.errors import InputError, LogError
from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose, check_pose
from onedemo.jsonfile import LOG_MAX_BYTES, check_input_file, is_number, parse_json_line
from onedemo.scene.model import GRIPPER, Header, Node, Observation

DEMO_FORMAT = "onedemo-demo"
SCENE_FORMAT = "onedemo-scene"
EVENTS = ("start", "waypoint", "stop")
EventKind = Literal["start", "waypoint", "stop"]
CHUNK_BYTES = 2**20
"""How much of a log is read at a time."""
POSES_REMEMBERED = 4096
"""How many distinct poses a reader remembers (a still object is validated once, not in every frame)."""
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


def parse_header(value: dict[str, Any], path: Path, line: int, formats: Sequence[str]) -> Header:
    """Validates a header object (of a log or a scene file)."""
    where = (str(path), line)
    if value.get("format") not in formats:
        expected = " or ".join(repr(f) for f in formats)
        raise LogError(*where, f"field 'format': expected {expected}, found {value.get('format')!r}")
    if value.get("version") != 1:
        raise LogError(*where, f"field 'version': expected 1, found {value.get('version')!r}")
    table_z = value.get("table_z", 0.0)
    if not is_number(table_z):
        raise LogError(*where, f"field 'table_z': expected a number, found {table_z!r}")
    objects = value.get("objects")
    if not isinstance(objects, list) or not objects:
        raise LogError(*where, f"field 'objects': expected a non-empty list, found {_brief(objects)}")
    nodes: list[Node] = []
    fixed: dict[str, Pose] = {}
    for i, item in enumerate(objects):
        node, pose = _parse_object(item, i, where)
        if any(n.name == node.name for n in nodes):
            raise LogError(*where, f"field 'objects[{i}].name': expected a unique name, found {node.name!r} twice")
        nodes.append(node)
        if pose is not None:
            fixed[node.name] = pose
    grippers = [n.name for n in nodes if n.kind == GRIPPER]
    if len(grippers) != 1:
        raise LogError(*where, f"field 'objects': expected exactly one gripper, found {len(grippers)}")
    robot = value.get("robot", {})
    meta = value.get("meta", {})
    if not isinstance(robot, dict) or not isinstance(meta, dict):
        raise LogError(*where, "fields 'robot' and 'meta': expected JSON objects")
    return Header(float(table_z), tuple(nodes), FrozenMap(fixed), FrozenMap(robot), FrozenMap(meta))


def _parse_object(item: object, i: int, where: tuple[str, int]) -> tuple[Node, Pose | None]:
    field = f"objects[{i}]"
    if not isinstance(item, dict):
        raise LogError(*where, f"field '{field}': expected an object, found {_brief(item)}")
    name = item.get("name")
    if not isinstance(name, str) or not name:
        raise LogError(*where, f"field '{field}.name': expected a non-empty string, found {_brief(name)}")
    cls = item.get("class")
    if not isinstance(cls, str) or not cls:
        raise LogError(*where, f"field '{field}.class': expected a non-empty string, found {_brief(cls)}")
    size = item.get("size")
    if cls == GRIPPER and size is None:
        size = [0.0, 0.0, 0.0]
    if not (isinstance(size, list) and len(size) == 3 and all(is_number(v) and v >= 0 for v in size)):
        raise LogError(*where, f"field '{field}.size': expected 3 non-negative numbers, found {_brief(size)}")
    pose = None
    if "pose" in item:
        checked = check_pose(item["pose"])
        if isinstance(checked, str):
            raise LogError(*where, f"field '{field}.pose': {checked}")
        pose = checked
    sx, sy, sz = (float(v) for v in size)
    return Node(name, cls, (sx, sy, sz)), pose


def parse_record(
    value: dict[str, Any],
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
        raise LogError(*where, f"field 't': expected a finite number of seconds, found {_brief(t)}")
    if "event" in value:
        kind = value["event"]
        if kind not in EVENTS:
            raise LogError(*where, f"field 'event': expected one of start, waypoint, stop, found {_brief(kind)}")
        return Event(float(t), kind)
    return parse_frame(value, path, line, header, closed, float(t), known, poses)


def parse_frame(
    value: dict[str, Any],
    path: Path,
    line: int,
    header: Header,
    closed: bool,
    t_s: float,
    known: Container[str] | None = None,
    seen: dict[bytes, Pose] | None = None,
) -> Observation:
    """Validates the ``poses`` and ``gripper_closed`` fields of a frame or scene.

    Args:
        value: The JSON object.
        path: The file, for messages.
        line: The line, for messages.
        header: The header the frame belongs to.
        closed: The gripper state so far (the default of ``gripper_closed``).
        t_s: The frame's time.
        known: The header's node names, when the caller has them at hand.
        seen: Poses validated before, by the exact JSON values they came from (type and bits, as
            :func:`marshal.dumps` writes them): a pose given again is the same :class:`Pose` object, not
            validated again. Bounded to :data:`POSES_REMEMBERED` entries.

    Returns:
        The observation.
    """
    where = (str(path), line)
    poses = value.get("poses")
    if not isinstance(poses, dict):
        raise LogError(*where, f"field 'poses': expected an object of name -> pose, found {_brief(poses)}")
    if known is None:
        known = {n.name for n in header.nodes}
    checked: dict[str, Pose] = {}
    for name in sorted(poses):
        if name not in known:
            raise LogError(*where, f"field 'poses': expected an object of the header, found unknown {name!r}")
        raw = poses[name]
        key = marshal.dumps(raw) if seen is not None and type(raw) is list else b""
        pose = seen.get(key) if seen is not None and key else None
        if pose is None:
            checked_pose = check_pose(raw)
            if isinstance(checked_pose, str):
                raise LogError(*where, f"field 'poses.{name}': {checked_pose}")
            pose = checked_pose
            if seen is not None and key:
                if len(seen) >= POSES_REMEMBERED:
                    seen.clear()
                seen[key] = pose
        checked[name] = pose
    gripper_closed = value.get("gripper_closed", closed)
    if not isinstance(gripper_closed, bool):
        raise LogError(*where, f"field 'gripper_closed': expected true or false, found {_brief(gripper_closed)}")
    return Observation(t_s, FrozenMap(checked), gripper_closed)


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


def event_json(event: Event) -> dict[str, Any]:
    """An event as a JSON object."""
    return {"event": event.kind, "t": event.t_s}


def header_json(header: Header, fmt: str) -> dict[str, Any]:
    """The header as a JSON object."""
    objects: list[dict[str, Any]] = []
    for node in header.nodes:
        item: dict[str, Any] = {"name": node.name, "class": node.cls}
        if node.cls != GRIPPER:
            item["size"] = list(node.size_m)
        if node.name in header.fixed_poses:
            item["pose"] = header.fixed_poses[node.name].to_list()
        objects.append(item)
    out: dict[str, Any] = {"format": fmt, "version": 1, "table_z": header.table_z, "objects": objects}
    if header.robot:
        out["robot"] = dict(header.robot)
    if header.meta:
        out["meta"] = dict(header.meta)
    return out


def frame_json(frame: Observation) -> dict[str, Any]:
    """A frame as a JSON object."""
    poses = {name: frame.poses[name].to_list() for name in sorted(frame.poses)}
    return {"t": frame.t_s, "poses": poses, "gripper_closed": frame.gripper_closed}


def _brief(value: object) -> str:
    text = json.dumps(value) if not isinstance(value, str) else repr(value)
    return text if len(text) <= 50 else text[:47] + "..."
