"""A library is one unit: concurrent learns wait for each other, and a killed learn leaves its before or after state.

The crash tests fork a child that runs a real learn and kill it: at random moments (SIGKILL, the delay drawn from a
seeded generator, half of the kills aimed at the commit), and deterministically before each file operation of the
commit (the child's ``os`` functions are wrapped in the child only, so production code has no test hook). After
each kill the next open must find the library equal, file for file, to its state before or after the learn.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from onedemo.app.learn import learn_into_library
from onedemo.demo.log import write_log
from onedemo.demo.synthetic import KinematicTeacher
from onedemo.demo.teacher import teach_paper_skills
from onedemo.errors import LibraryError
from onedemo.library import load_library, locked
from onedemo.library.commit import JOURNAL_FILE, STAGING_PREFIX
from onedemo.library.lock import LOCK_FILE
from onedemo.scene.cells import paper_cell
from onedemo.skill.conditions import PAPER

State = dict[str, bytes]
FILE_OPERATIONS = ("fsync", "replace", "rename", "unlink", "rmdir")


def _log(path: Path, script: Callable[[KinematicTeacher], None]) -> Path:
    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    script(teacher)
    write_log(path, header, teacher.records)
    return path


def _state(lib: Path) -> State:
    """Every file of the library but its lock, by relative path."""
    return {
        str(file.relative_to(lib)): file.read_bytes()
        for file in sorted(lib.rglob("*"))
        if file.is_file() and file.name != LOCK_FILE
    }


def _leftovers(lib: Path) -> list[str]:
    return sorted(
        str(p.relative_to(lib))
        for p in lib.rglob("*")
        if p.name.endswith(".tmp") or p.name.startswith(STAGING_PREFIX) or p.name == JOURNAL_FILE
    )


# --- concurrent learns --------------------------------------------------------------------------------------------


def _learn_command(log: Path, lib: Path) -> list[str]:
    return [sys.executable, "-m", "onedemo", "learn", str(log), "--library", str(lib)]


def _after_a_long_idle(cube: str) -> Callable[[KinematicTeacher], None]:
    """A pick after 300 s of idle frames, so that a learn holds the library for about 0.3 s and two overlap."""

    def script(teacher: KinematicTeacher) -> None:
        teacher.idle(300)
        teacher.pick(cube)

    return script


@pytest.mark.slow
def test_two_learns_at_once_keep_both_skills(tmp_path: Path) -> None:
    unstack = _log(tmp_path / "unstack.jsonl", _after_a_long_idle("green"))
    pick = _log(tmp_path / "pick.jsonl", _after_a_long_idle("red"))
    waited = 0
    for run in range(10):
        lib = tmp_path / f"lib{run}"
        children = [
            subprocess.Popen(_learn_command(log, lib), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            for log in (unstack, pick)
        ]
        errors = [child.communicate(timeout=120)[1].decode() for child in children]
        assert [child.returncode for child in children] == [0, 0], errors
        assert sorted(s.name for s in load_library(lib).skills) == ["pick_cube_from_spot", "unstack_cube_from_cube"]
        domain = (lib / "domain.pddl").read_text()
        assert "(:action pick_cube_from_spot" in domain and "(:action unstack_cube_from_cube" in domain
        assert all(err.count("waiting for another learn") <= 1 for err in errors)
        waited += sum(err.count("waiting for another learn") for err in errors)
    print(f"\n{waited} of 10 runs had a learn wait for the other")


def test_a_learn_waits_for_the_lock_and_says_so_once(tmp_path: Path) -> None:
    log = _log(tmp_path / "pick.jsonl", lambda t: t.pick("red"))
    lib = tmp_path / "lib"
    with locked(lib):
        child = subprocess.Popen(_learn_command(log, lib), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        assert child.stderr is not None
        line = child.stderr.readline()
        assert line == f"waiting for another learn into {lib} to finish (at most 60 s)\n"
        time.sleep(0.3)
        assert child.poll() is None and not (lib / "skills").exists()
    rest = child.communicate(timeout=120)[1]
    assert child.returncode == 0 and "waiting" not in rest
    assert [s.name for s in load_library(lib).skills] == ["pick_cube_from_spot"]


def test_a_learn_that_waits_too_long_refuses_naming_the_lock(tmp_path: Path) -> None:
    lib = tmp_path / "lib"
    told: list[str] = []
    caught: list[BaseException] = []

    def second() -> None:
        try:
            with locked(lib, timeout_s=0.2, on_wait=told.append):
                pass
        except LibraryError as err:
            caught.append(err)

    with locked(lib):
        waiter = threading.Thread(target=second)
        waiter.start()
        waiter.join(timeout=10)
    assert told == [f"waiting for another learn into {lib} to finish (at most 0.2 s)"]
    assert [str(e) for e in caught] == [
        f"{lib / LOCK_FILE}:0: expected the library to be free, found it locked for 0.2 s"
    ]


def test_the_lock_is_reentrant_and_a_failed_first_learn_leaves_no_folder(tmp_path: Path) -> None:
    lib = tmp_path / "lib"
    with locked(lib), locked(lib), locked(lib, shared=True):
        assert load_library(lib, must_exist=False).skills == ()
    assert not lib.exists()


def test_a_tampered_journal_cannot_touch_files_outside_the_library(tmp_path: Path) -> None:
    lib = tmp_path / "lib"
    learn_into_library([_log(tmp_path / "pick.jsonl", lambda t: t.pick("red"))], lib)
    (tmp_path / "victim").write_text("keep me")
    journal = '{"staging": ".staging-x", "write": {}, "delete": ["../victim"]}'
    (lib / JOURNAL_FILE).write_text(journal)
    with pytest.raises(LibraryError, match="expected a commit journal naming library files, found other paths"):
        load_library(lib)
    assert (tmp_path / "victim").read_text() == "keep me"


# --- killed learns ------------------------------------------------------------------------------------------------


def _three_rounds(teacher: KinematicTeacher) -> None:
    for _ in range(3):
        teach_paper_skills(teacher)


class Scenario:
    """A library learned from three rounds of the paper's skills with the paper's rules (12 skills), and a learn
    of the same log with the default rules, which replaces every skill: 12 records change."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.log = _log(root / "teach.jsonl", _three_rounds)
        self.template = root / "template"
        learn_into_library([self.log], self.template, method=PAPER)
        self.before = _state(self.template)
        after = root / "after"
        shutil.copytree(self.template, after)
        learn_into_library([self.log], after)
        self.after = _state(after)
        self.changed = sum(self.before.get(k) != v for k, v in self.after.items())

    def fresh(self, name: str) -> Path:
        lib = self.root / name
        shutil.copytree(self.template, lib)
        return lib

    def fork_learn(self, lib: Path, before_operation: int = -1, count_to: Path | None = None) -> int:
        """Forks a child that learns into ``lib`` and exits 0; it dies (exit 9) just before file operation number
        ``before_operation``, if there is one; with ``count_to`` it writes there how many it made."""
        pid = os.fork()
        if pid:
            return pid
        try:
            count = _die_before(before_operation)
            learn_into_library([self.log], lib)
            if count_to is not None:
                count_to.write_text(str(count[0]))
            os._exit(0)
        except BaseException:
            os._exit(3)

    def check(self, lib: Path) -> str:
        """Opens the library (which recovers it) and says which state it is in; fails on anything else."""
        load_library(lib)
        state = _state(lib)
        assert _leftovers(lib) == []
        if state == self.before:
            return "before"
        assert state == self.after, sorted(k for k in {*state, *self.after} if state.get(k) != self.after.get(k))
        return "after"


def _die_before(limit: int) -> list[int]:
    """In a forked child: count the file operations and die, as by SIGKILL, just before number ``limit``."""
    count = [0]

    def wrap(real: Callable[..., Any]) -> Callable[..., Any]:
        def operation(*args: Any, **kwargs: Any) -> Any:
            if count[0] == limit:
                os._exit(9)
            count[0] += 1
            return real(*args, **kwargs)

        return operation

    for name in FILE_OPERATIONS:
        setattr(os, name, wrap(getattr(os, name)))
    return count


def _wait(pid: int) -> int:
    return os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])


@pytest.fixture(scope="module")
def scenario(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Scenario]:
    yield Scenario(tmp_path_factory.mktemp("crash"))


def _count_operations(scenario: Scenario) -> int:
    """How many file operations a whole learn makes."""
    lib = scenario.fresh("count")
    assert _wait(scenario.fork_learn(lib, count_to=scenario.root / "count.txt")) == 0
    shutil.rmtree(lib)
    return int((scenario.root / "count.txt").read_text())


@pytest.mark.slow
def test_a_learn_killed_before_any_file_operation_leaves_before_or_after(scenario: Scenario) -> None:
    assert scenario.changed == 12
    operations = _count_operations(scenario)
    seen = []
    for limit in range(operations + 1):
        lib = scenario.fresh(f"op{limit}")
        code = _wait(scenario.fork_learn(lib, before_operation=limit))
        assert code == (0 if limit == operations else 9)
        seen.append(scenario.check(lib))
        shutil.rmtree(lib)
    first_after = seen.index("after")
    assert seen == ["before"] * first_after + ["after"] * (len(seen) - first_after)
    assert 0 < first_after < operations
    print(f"\n{operations + 1} kill points, before up to operation {first_after - 1}, after from {first_after}")


@pytest.mark.slow
def test_a_learn_killed_at_random_moments_leaves_before_or_after(scenario: Scenario) -> None:
    rng = np.random.default_rng(20261215)
    calibration = scenario.fresh("calibration")
    start = time.perf_counter()
    pid = scenario.fork_learn(calibration)
    staged, _ = _poll_for_staging(calibration, pid)
    assert _wait(pid) == 0 and staged is not None and scenario.check(calibration) == "after"
    learn_s = time.perf_counter() - start
    commit_s = learn_s - (staged - start)
    outcomes = {"before": 0, "after": 0, "interrupted": 0}
    for run in range(60):
        lib = scenario.fresh(f"kill{run}")
        pid = scenario.fork_learn(lib)
        if run % 2:  # aim at the commit: wait for its staging folder, then up to the commit's duration
            _, code = _poll_for_staging(lib, pid)
            delay_s = float(rng.uniform(0.0, 1.2 * commit_s))
        else:
            code, delay_s = None, float(rng.uniform(0.0, 1.1 * learn_s))
        if code is None:
            time.sleep(delay_s)
            os.kill(pid, signal.SIGKILL)
            _wait(pid)
        outcomes["interrupted"] += bool(_leftovers(lib))
        outcomes[scenario.check(lib)] += 1
        shutil.rmtree(lib)
    print(f"\nlearn {learn_s * 1000:.0f} ms, commit {commit_s * 1000:.1f} ms, 60 kills: {outcomes}")
    assert outcomes["before"] + outcomes["after"] == 60


def _poll_for_staging(lib: Path, pid: int) -> tuple[float | None, int | None]:
    """When a staging folder appeared in ``lib``, or the child's exit code if it ended before one was seen."""
    while True:
        if any(name.startswith(STAGING_PREFIX) for name in os.listdir(lib)):
            return time.perf_counter(), None
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return None, os.waitstatus_to_exitcode(status)
        time.sleep(0.0002)
