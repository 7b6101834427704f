from __future__ import annotations

from pathlib import Path

import pytest

from onedemo.cli import main
from onedemo.vision.live import Buttons


def test_keys_press_the_three_buttons() -> None:
    buttons = Buttons()
    assert buttons.press(ord("w"), 0.1).startswith("waypoint ignored")
    assert buttons.press(ord(" "), 0.5) == "start"
    assert buttons.press(ord("g"), 1.0) == "gripper closed"
    assert buttons.press(ord("w"), 1.5) == "waypoint"
    assert buttons.press(ord("x"), 1.6) == ""
    assert buttons.press(ord("g"), 2.0) == "gripper open"
    script = buttons.script(3.0, "--device 0")
    assert [(e.t_s, e.kind) for e in script.events] == [(0.5, "start"), (1.5, "waypoint"), (3.0, "stop")]
    assert [(c.t_s, c.closed) for c in script.gripper] == [(1.0, True), (2.0, False)]


def test_a_second_space_stops_the_skill() -> None:
    buttons = Buttons()
    buttons.press(ord(" "), 0.0)
    buttons.press(ord(" "), 1.0)
    assert [e.kind for e in buttons.script(2.0, "dev").events] == ["start", "stop"]


def test_live_recording_without_a_gui_is_one_clear_error(
    camera_yaml: Path, markers_yaml: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import cv2

    if "GUI" in cv2.getBuildInformation() and "NONE" not in cv2.getBuildInformation().split("GUI")[1][:40]:
        pytest.skip("this OpenCV has a GUI")
    args = ["record", "--camera", str(camera_yaml), "--markers", str(markers_yaml), "--device", "0"]
    assert main([*args, "--out", str(tmp_path / "log.jsonl")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("error: --device 0: expected an OpenCV with GUI support")
