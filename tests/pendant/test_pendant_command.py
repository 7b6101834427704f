"""``onedemo teach`` as a process: its URL and token, bad input, and one owner per library."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from onedemo.cli import main
from onedemo.errors import LibraryError
from onedemo.library.lock import locked, owned


def _onedemo(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "onedemo", *args], capture_output=True, text=True, timeout=120)


@pytest.fixture
def teach(tmp_path: Path) -> Iterator[tuple[str, Path, subprocess.Popen[str]]]:
    """A running ``onedemo teach`` on a free port: its URL, its library and the process."""
    library = tmp_path / "library"
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    process = subprocess.Popen(
        [sys.executable, "-m", "onedemo", "teach", "--library", str(library), "--port", "0", "--token", "t0k3n"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    assert process.stdout is not None
    url = process.stdout.readline().strip()
    try:
        yield url, library, process
    finally:
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
            process.wait(timeout=30)


def test_teach_prints_a_localhost_url_with_its_token_and_serves_the_api(
    teach: tuple[str, Path, subprocess.Popen[str]],
) -> None:
    url, _, process = teach
    assert url.startswith("http://127.0.0.1:") and url.endswith("/?token=t0k3n")
    base = url.split("/?")[0]
    assert httpx.get(f"{base}/api/state", timeout=30).status_code == 401
    state = httpx.get(f"{base}/api/state", headers={"Authorization": "Bearer t0k3n"}, timeout=30)
    assert state.status_code == 200 and state.json()["recording"] is False
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=30) == 0


def test_a_second_teach_or_a_learn_on_a_library_in_use_is_refused_at_once(
    teach: tuple[str, Path, subprocess.Popen[str]], paper_log: Path
) -> None:
    _, library, process = teach
    learn = _onedemo("learn", str(paper_log), "--library", str(library))
    assert learn.returncode == 2 and learn.stdout == ""
    assert f"in use by onedemo teach (process {process.pid})" in learn.stderr
    assert learn.stderr.count("\n") == 1 and "Traceback" not in learn.stderr
    second = _onedemo("teach", "--library", str(library), "--port", "0")
    assert second.returncode == 2 and f"process {process.pid}" in second.stderr
    assert not (library / "skills").exists()


def test_teach_refuses_bad_input_with_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "scene.json"
    bad.write_text('{"format": "onedemo-scene", "version": 1, "objects": []}\n')
    for args, words in (
        (["--scene", str(bad)], f"{bad}:1:"),
        (["--port", "70000"], "--port: expected a port from 0 to 65535"),
        (["--pace", "-1"], "--pace: expected a number of at least 0"),
        (["--scene", str(tmp_path / "missing.json")], "missing.json"),
    ):
        assert main(["teach", "--library", str(tmp_path / "lib"), *args]) == 2, args
        err = capsys.readouterr().err
        assert err.startswith("error: ") and words in err and err.count("\n") == 1
    assert not (tmp_path / "lib").exists()


def test_an_owned_library_refuses_other_owners_but_not_its_own_writes(tmp_path: Path) -> None:
    library = tmp_path / "library"
    with owned(library):
        with locked(library):  # the owner's own learn goes through
            pass
        with pytest.raises(LibraryError, match="expected a library this process does not own yet"), owned(library):
            pass
    with owned(library), locked(library):  # released: the next owner gets it
        pass


def test_the_camera_path_needs_its_three_inputs_and_a_device_that_opens(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    lib = ["teach", "--library", str(tmp_path / "lib")]
    assert main([*lib, "--camera", str(tmp_path / "camera.yaml")]) == 2
    assert "--markers: expected --camera, --markers and --device together" in capsys.readouterr().err
    assert main([*lib, "--camera", "c.yaml", "--markers", "m.yaml", "--device", "0", "--scene", "s.json"]) == 2
    assert "--scene: expected either --scene or a camera, found both" in capsys.readouterr().err
    assert main([*lib, "--camera", str(tmp_path / "none.yaml"), "--markers", "m.yaml", "--device", "0"]) == 2
    assert "none.yaml" in capsys.readouterr().err
