"""Hostile input files: each one gives one line ``error: <file>:<line>: …`` and exit 2, never a traceback or a hang.

The corpus in ``tests/data/hostile/<kind>/`` holds small hostile files, one folder per kind of input; each is
run through the command that reads that kind (:data:`KINDS`). The large ones (100,000-deep JSON, 5,000-deep
YAML, oversized files) and the special files (a FIFO, ``/dev/zero``) are made by the tests themselves. The
helpers here (:func:`run_cli`, :class:`Workspace`) are shared with ``test_fuzz.py``.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import shutil
import signal
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from types import FrameType

import pytest

from onedemo.cli import main
from onedemo.demo.log import write_log
from onedemo.demo.synthetic import KinematicTeacher
from onedemo.demo.teacher import teach_paper_skills
from onedemo.errors import InputError
from onedemo.jsonfile import FILE_MAX_BYTES, LOG_MAX_BYTES, YAML_MAX_BYTES, loads_checked, read_text
from onedemo.scene.cells import paper_cell
from onedemo.scene.yamlfile import load_yaml_map

HOSTILE = Path(__file__).parent / "data" / "hostile"

TOPICS_YAML = """\
world_frame: world
rate_hz: 10
gripper_topic: /gripper/closed
events_topic: /demo/buttons
objects:
  - name: gripper
    class: gripper
    frame: tool0
  - name: yellow
    class: cube
    size: [0.05, 0.05, 0.05]
    topic: /yellow/pose
  - {name: spot_1, class: spot, size: [0.08, 0.08, 0.0], pose: [0.4, 0.1, 0.0, 0, 0, 0, 1]}
"""

MARKERS_YAML = """\
dictionary: DICT_4X4_50
marker_length: 0.04
table_z: 0.0
objects:
  - name: gripper
    class: gripper
    markers:
      - {id: 0, length: 0.05, marker2object: [0.0, -0.06, -0.08, 1, 0, 0, 0]}
  - name: yellow
    class: cube
    size: [0.05, 0.05, 0.05]
    markers:
      - {id: 1, marker2object: [0, 0, 0.025, 0, 0, 0, 1]}
  - {name: spot_1, class: spot, size: [0.08, 0.08, 0.0], pose: [0.40, -0.15, 0.0, 0, 0, 0, 1]}
"""

PREDICATES_YAML = """\
relations:
  - name: is_near
    kinds: [cube, cube]
    conditions:
      - {measure: xy_distance, enter: 0.08, exit: 0.10}
"""

EVENTS_JSONL = '{"t": 0.5, "event": "start"}\n{"t": 2.0, "gripper_closed": true}\n{"t": 3.5, "event": "stop"}\n'


class HangError(BaseException):
    """A command ran past its time limit."""


@dataclass(frozen=True)
class Outcome:
    """What one in-process run of the command line gave."""

    argv: tuple[str, ...]
    code: int | None
    stderr: str
    crash: str  # the traceback's last line when the command raised, else ""

    def check(self) -> None:
        """Asserts the property: exit 0, or exit 2 with exactly one line on stderr starting ``error: ``."""
        assert not self.crash, f"{' '.join(self.argv)} raised: {self.crash}"
        assert self.code in (0, 1, 2), f"{' '.join(self.argv)} exited {self.code}"
        if self.code == 2:
            lines = self.stderr.splitlines()
            assert len(lines) == 1 and lines[0].startswith("error: "), f"{' '.join(self.argv)}: {self.stderr!r}"

    @property
    def error(self) -> str:
        """The ``error: `` line on stderr, or ``""``."""
        return next((line for line in self.stderr.splitlines() if line.startswith("error: ")), "")

    def check_refused(self) -> None:
        """Asserts exit 2 with one ``error: `` line."""
        self.check()
        assert self.code == 2, f"{' '.join(self.argv)} exited {self.code}, expected 2: {self.stderr!r}"


@contextlib.contextmanager
def time_limit(seconds: int) -> Iterator[None]:
    """Raises :class:`HangError` in the block after ``seconds`` (main thread, POSIX only)."""

    def alarm(signum: int, frame: FrameType | None) -> None:
        raise HangError(f"no answer within {seconds} s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def run_cli(argv: list[str], timeout_s: int = 20) -> Outcome:
    """Runs ``onedemo.cli.main(argv)`` in process with stdout and stderr captured and a time limit."""
    out, err = io.StringIO(), io.StringIO()
    code: int | None = None
    crash = ""
    try:
        with time_limit(timeout_s), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(argv)
    except SystemExit as stop:  # argparse
        code = stop.code if isinstance(stop.code, int) else 2
    except HangError as hang:
        crash = f"hang: {hang}"
    except Exception as raised:  # the property under test: nothing but InputError may escape, and main catches it
        crash = traceback.format_exception_only(raised)[-1].strip()
    return Outcome(tuple(argv), code, err.getvalue(), crash)


def tree_digest(folder: Path) -> str:
    """A digest of every file's path and bytes under ``folder`` (to tell that a library stayed unchanged)."""
    digest = hashlib.sha256()
    for path in sorted(folder.rglob("*")):
        if path.is_file():
            digest.update(str(path.relative_to(folder)).encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


@dataclass(frozen=True)
class Workspace:
    """Valid inputs of every kind, written once per session: the base the hostile and fuzzed inputs vary."""

    root: Path
    log: Path
    library: Path
    scene: Path
    skill: Path
    plan_dir: Path

    def valid_text(self, kind: str) -> str:
        """The valid file of a kind, as text."""
        return {
            "log": lambda: self.log.read_text(),
            "scene": lambda: self.scene.read_text(),
            "skill": lambda: self.skill.read_text(),
            "plan": lambda: (self.plan_dir / "plan.json").read_text(),
            "init": lambda: (self.plan_dir / "init.json").read_text(),
            "program": lambda: (self.plan_dir / "program.drl").read_text(),
            "markers": lambda: MARKERS_YAML,
            "camera": lambda: (self.root / "camera.yaml").read_text(),
            "topics": lambda: TOPICS_YAML,
            "predicates": lambda: PREDICATES_YAML,
            "events": lambda: EVENTS_JSONL,
        }[kind]()

    def command(self, kind: str, path: Path, work: Path) -> list[str]:
        """The command line that reads ``path`` as an input of ``kind``; outputs go under ``work``."""
        return self.command_naming(kind, path, work)[0]

    def command_naming(self, kind: str, path: Path, work: Path) -> tuple[list[str], Path]:
        """The command line that reads ``path`` as ``kind``, and the path an error about it names."""
        lib = work / "lib"
        if kind in ("skill",):
            shutil.copytree(self.library, lib)
            shutil.copyfile(path, lib / "skills" / self.skill.name)
            return ["show", str(lib)], lib / "skills" / self.skill.name
        if kind == "log":
            return ["learn", str(path), "--library", str(lib)], path
        if kind == "predicates":
            return ["learn", str(self.log), "--library", str(lib), "--predicates", str(path)], path
        if kind == "scene":
            return ["plan", "--library", str(self.library), "--init", str(path), "--goal", str(self.scene),
                    "--out", str(work / "run"), "--timeout-s", "10"], path  # fmt: skip
        if kind in ("plan", "program", "init"):
            run = work / "run"
            shutil.copytree(self.plan_dir, run)
            target = {"plan": "plan.json", "program": "program.drl", "init": "init.json"}[kind]
            shutil.copyfile(path, run / target)
            return ["simulate", str(run), "--no-images"], run / target
        if kind in ("markers", "camera", "events"):
            images = work / "images"
            images.mkdir(exist_ok=True)
            camera = path if kind == "camera" else self.root / "camera.yaml"
            markers = path if kind == "markers" else self.root / "markers.yaml"
            events = ["--events", str(path)] if kind == "events" else []
            return ["record", "--camera", str(camera), "--markers", str(markers), "--images", str(images),
                    "--out", str(work / "out.jsonl"), *events], path  # fmt: skip
        if kind == "topics":
            bag = work / "bag"
            bag.mkdir(exist_ok=True)
            return ["import-bag", str(bag), "--map", str(path), "--out", str(work / "out.jsonl")], path
        raise AssertionError(kind)


def make_workspace(root: Path) -> Workspace:
    """Writes the valid inputs: the paper's log, its library, a scene, a planned folder, the YAML files."""
    from onedemo.vision.camera import write_camera
    from vision.conftest import cell_camera

    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    teach_paper_skills(teacher)
    log = root / "teach.jsonl"
    write_log(log, header, teacher.records)
    library = root / "lib"
    assert run_cli(["learn", str(log), "--library", str(library)], 120).code == 0
    scene = root / "scene.json"
    scene.write_text(_doc_scene())
    plan_dir = root / "plan"
    outcome = run_cli(["plan", "--library", str(library), "--init", str(scene), "--goal-facts",
                       "(is_occupying_spot red spot_2)", "--out", str(plan_dir)], 120)  # fmt: skip
    assert outcome.code == 0, outcome
    write_camera(root / "camera.yaml", cell_camera())
    (root / "markers.yaml").write_text(MARKERS_YAML)
    skill = next(iter(sorted((library / "skills").glob("*.json"))))
    return Workspace(root, log, library, scene, skill, plan_dir)


def _doc_scene() -> str:
    """The example scene of docs/formats.md."""
    text = (Path(__file__).parents[1] / "docs" / "formats.md").read_text()
    block = text.split("<!-- example: scene -->\n```json\n", 1)[1].split("```", 1)[0]
    return block


@pytest.fixture(scope="session")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Workspace:
    return make_workspace(tmp_path_factory.mktemp("hostile_base"))


def _work(tmp_path: Path, name: str) -> Path:
    work = tmp_path / name
    work.mkdir()
    return work


# --- the corpus -------------------------------------------------------------------------------------------------

KINDS = ("log", "scene", "skill", "plan", "init", "markers", "camera", "topics", "predicates", "events")

KNOWN_FAILURES: dict[str, str] = {}
"""Corpus files still mishandled by code outside jsonfile.py and yamlfile.py: name → what happens."""


def corpus() -> list[tuple[str, Path]]:
    """Every corpus file with its kind (its folder's name)."""
    return [(path.parent.name, path) for path in sorted(HOSTILE.glob("*/*")) if path.parent.name in KINDS]


def _corpus_params() -> list[object]:
    params: list[object] = []
    for kind, path in corpus():
        name = f"{kind}/{path.name}"
        marks = [pytest.mark.xfail(strict=True, reason=KNOWN_FAILURES[name])] if name in KNOWN_FAILURES else []
        params.append(pytest.param(kind, path, id=name, marks=marks))
    return params


@pytest.mark.parametrize(("kind", "path"), _corpus_params())
def test_each_hostile_file_is_one_error_line_and_exit_2(
    workspace: Workspace, tmp_path: Path, kind: str, path: Path
) -> None:
    work = _work(tmp_path, "work")
    target = work / path.name
    shutil.copyfile(path, target)
    argv, named = workspace.command_naming(kind, target, work)
    library = work / "lib"
    before = tree_digest(library) if library.is_dir() else None
    outcome = run_cli(argv)
    outcome.check_refused()
    assert outcome.error.startswith(f"error: {named}:"), outcome.stderr
    if before is not None and kind != "skill":
        assert tree_digest(library) == before


def test_the_corpus_covers_every_kind_of_input() -> None:
    assert {kind for kind, _ in corpus()} == set(KINDS)


# --- made by the tests: deep, huge and special files ------------------------------------------------------------


def _deep_json(depth: int) -> str:
    return "[" * depth + "]" * depth


@pytest.mark.parametrize(
    "kind",
    [
        "log",
        "scene",
        "skill",
        "plan",
        "events",
    ],
)
def test_json_nested_100000_deep_is_one_error_line(workspace: Workspace, tmp_path: Path, kind: str) -> None:
    work = _work(tmp_path, "work")
    deep = _deep_json(100_000)
    valid = workspace.valid_text(kind)
    if kind in ("log", "events"):
        text = valid.splitlines()[0] + "\n" + '{"t": 9, "meta": ' + deep + "}\n"
    else:
        text = valid.rstrip().removesuffix("}") + ', "deep": ' + deep + "}\n"
    path = work / f"deep.{kind}"
    path.write_text(text)
    outcome = run_cli(workspace.command(kind, path, work))
    outcome.check_refused()
    assert "nested at most 100 deep" in outcome.stderr


@pytest.mark.parametrize("kind", ["markers", "camera", "topics", "predicates"])
@pytest.mark.parametrize("style", ["flow", "block"])
def test_yaml_nested_5000_deep_is_one_error_line(workspace: Workspace, tmp_path: Path, kind: str, style: str) -> None:
    work = _work(tmp_path, "work")
    # block style, one space per level: 5,000 levels would exceed the size limit, 1,000 do not
    block = "\n" + "".join(" " * (i + 1) + "- \n" for i in range(1000))
    deep = "[" * 5000 + "]" * 5000 if style == "flow" else block
    path = work / f"{kind}.yaml"
    path.write_text(workspace.valid_text(kind) + "extra: " + deep + "\n")
    outcome = run_cli(workspace.command(kind, path, work))
    outcome.check_refused()
    assert "nested at most 100 deep" in outcome.stderr


def test_a_fifo_as_a_scene_is_refused_without_blocking(workspace: Workspace, tmp_path: Path) -> None:
    work = _work(tmp_path, "work")
    fifo = work / "scene.json"
    os.mkfifo(fifo)
    outcome = run_cli(workspace.command("scene", fifo, work), timeout_s=10)
    outcome.check_refused()
    assert outcome.stderr == f"error: {fifo}:0: expected a regular file, found a FIFO\n"


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
@pytest.mark.parametrize("kind", ["scene", "log", "markers"])
def test_a_device_as_an_input_is_refused(workspace: Workspace, tmp_path: Path, device: str, kind: str) -> None:
    work = _work(tmp_path, "work")
    outcome = run_cli(workspace.command(kind, Path(device), work), timeout_s=10)
    outcome.check_refused()
    assert outcome.stderr == f"error: {device}:0: expected a regular file, found a character device\n"


def test_a_folder_as_a_log_is_refused(workspace: Workspace, tmp_path: Path) -> None:
    work = _work(tmp_path, "work")
    outcome = run_cli(workspace.command("log", work, work))
    outcome.check_refused()
    assert "expected a regular file, found a folder" in outcome.stderr


def _sparse(path: Path, size: int) -> Path:
    with path.open("wb") as handle:  # a hole: no disk space, no writing time
        handle.truncate(size)
    return path


def test_a_log_over_the_log_limit_is_refused_before_reading(workspace: Workspace, tmp_path: Path) -> None:
    work = _work(tmp_path, "work")
    path = _sparse(work / "huge.jsonl", LOG_MAX_BYTES + 1)
    outcome = run_cli(workspace.command("log", path, work), timeout_s=10)
    outcome.check_refused()
    assert outcome.stderr == f"error: {path}:0: expected a file of at most 4 GiB, found {LOG_MAX_BYTES + 1} bytes\n"


@pytest.mark.parametrize("kind", ["markers", "camera", "topics", "predicates"])
def test_a_yaml_file_over_its_limit_is_refused(workspace: Workspace, tmp_path: Path, kind: str) -> None:
    work = _work(tmp_path, "work")
    path = work / f"{kind}.yaml"
    path.write_text(workspace.valid_text(kind) + "#" * YAML_MAX_BYTES + "\n")
    outcome = run_cli(workspace.command(kind, path, work), timeout_s=10)
    outcome.check_refused()
    assert "expected a file of at most 1 MiB" in outcome.stderr


def test_a_scene_over_the_file_limit_is_refused(workspace: Workspace, tmp_path: Path) -> None:
    work = _work(tmp_path, "work")
    path = work / "scene.json"
    path.write_text(workspace.valid_text("scene").rstrip() + " " * FILE_MAX_BYTES + "\n")
    outcome = run_cli(workspace.command("scene", path, work), timeout_s=20)
    outcome.check_refused()
    assert "expected a file of at most 64 MiB" in outcome.stderr


# --- the readers themselves -------------------------------------------------------------------------------------


def _refused(call: Callable[[], object], match: str) -> None:
    with pytest.raises(InputError, match=match):
        call()


def test_a_duplicate_key_is_refused_naming_the_key_and_the_line() -> None:
    text = '{\n  "format": "onedemo-scene",\n  "poses": {\n    "red": [0],\n    "red": [1]\n  }\n}\n'
    _refused(lambda: loads_checked(text, Path("s.json")), r"^s\.json:3: expected a JSON document, found the key 'red'")


def test_a_duplicate_key_in_a_log_line_is_refused(tmp_path: Path, workspace: Workspace) -> None:
    work = _work(tmp_path, "work")
    lines = workspace.valid_text("log").splitlines()
    lines[1] = lines[1].replace('"t": ', '"t": 5.0, "t": ', 1)
    path = work / "dup.jsonl"
    path.write_text("\n".join(lines) + "\n")
    outcome = run_cli(workspace.command("log", path, work))
    outcome.check_refused()
    assert outcome.stderr == f"error: {path}:2: expected a JSON object, found the key 't' twice in one object\n"


def test_a_duplicate_yaml_key_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "camera.yaml"
    path.write_text("width: 640\nheight: 480\nwidth: 320\n")
    _refused(
        lambda: load_yaml_map(path, InputError), r"camera\.yaml:3: expected unique keys in a mapping, found 'width'"
    )


def test_a_yaml_alias_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "bomb.yaml"
    path.write_text('a: &a ["x", "x"]\nb: &b [*a, *a]\nc: [*b, *b]\n')
    _refused(lambda: load_yaml_map(path, InputError), r"bomb\.yaml:2: expected no aliases")


@pytest.mark.parametrize("suffix", [".json", ".yaml"])
def test_a_byte_order_mark_is_dropped_from_json_and_yaml_alike(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"bom{suffix}"
    path.write_bytes(b"\xef\xbb\xbf" + (b'{"a": 1}\n' if suffix == ".json" else b"a: 1\n"))
    if suffix == ".json":
        assert loads_checked(read_text(path), path) == {"a": 1}
    else:
        assert load_yaml_map(path, InputError) == {"a": 1}


def test_a_log_with_a_byte_order_mark_is_learned(workspace: Workspace, tmp_path: Path) -> None:
    work = _work(tmp_path, "work")
    path = work / "bom.jsonl"
    path.write_bytes(b"\xef\xbb\xbf" + workspace.log.read_bytes())
    assert run_cli(workspace.command("log", path, work), 120).code == 0


HUGE = "9" * 400


@pytest.mark.parametrize(
    ("kind", "old", "new"),
    [
        ("log", '"t": 0.0', f'"t": {HUGE}'),
        ("log", '"table_z": 0.0', f'"table_z": {HUGE}'),
        ("scene", '"table_z": 0.0', f'"table_z": {HUGE}'),
        ("scene", "[0.3, 0.0, 0.3, 1, 0, 0, 0]", f"[0.3, 0.0, 0.3, {HUGE}, 0, 0, 0]"),
        ("log", "[0.4, -0.15, 0.025, 0.0, 0.0, 0.0, 1.0]", f"[0.4, -0.15, {HUGE}, 0, 0, 0, 1]"),
        ("scene", "[0.05, 0.05, 0.05]", f"[0.05, {HUGE}, 0.05]"),
        ("markers", "marker_length: 0.04", f"marker_length: {HUGE}"),
        ("markers", "{id: 1,", f"{{id: {HUGE},"),
        ("markers", "[0.05, 0.05, 0.05]", f"[{HUGE}, 0.05, 0.05]"),
        ("topics", "rate_hz: 10", f"rate_hz: {HUGE}"),
        ("topics", "[0.4, 0.1, 0.0, 0, 0, 0, 1]", f"[0.4, 0.1, 0.0, 0, 0, 0, {HUGE}]"),
        ("predicates", "enter: 0.08", f"enter: {HUGE}"),
        ("camera", "width: 1280", f"width: {HUGE}"),
    ],
)
def test_a_400_digit_integer_in_a_numeric_field_is_one_error_line(
    workspace: Workspace, tmp_path: Path, kind: str, old: str, new: str
) -> None:
    work = _work(tmp_path, "work")
    valid = workspace.valid_text(kind)
    assert old in valid
    path = work / f"huge.{kind}"
    path.write_text(valid.replace(old, new, 1))
    outcome = run_cli(workspace.command(kind, path, work))
    outcome.check_refused()


def test_a_400_digit_integer_in_a_camera_matrix_is_one_error_line(workspace: Workspace, tmp_path: Path) -> None:
    work = _work(tmp_path, "work")
    camera = workspace.valid_text("camera")
    lines = camera.splitlines()
    first_number = next(i for i, line in enumerate(lines) if line.lstrip().startswith("- [") or "[" in line)
    lines[first_number] = lines[first_number].replace("[", f"[{HUGE}, ", 1)
    path = work / "camera.yaml"
    path.write_text("\n".join(lines) + "\n")
    run_cli(workspace.command("camera", path, work)).check_refused()


def test_valid_files_pass_the_checked_readers(workspace: Workspace) -> None:
    for kind in ("scene", "skill", "plan"):
        assert isinstance(loads_checked(workspace.valid_text(kind), Path(kind)), dict)
    for line in workspace.valid_text("log").splitlines():
        assert isinstance(json.loads(line), dict)


def test_simulate_on_bad_input_prints_one_line_only(workspace: Workspace, tmp_path: Path) -> None:
    work = _work(tmp_path, "work")
    path = work / "plan.json"
    path.write_text("[1, 2]\n")
    run_cli(workspace.command("plan", path, work)).check_refused()
