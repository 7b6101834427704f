"""The arm on the pendant: its joints and points in every state, and the drag of its TCP (POST /api/drag)."""

from __future__ import annotations

import math
from collections.abc import Iterator
from importlib import resources
from pathlib import Path

import pytest

from onedemo.app.plan import read_cell
from onedemo.pendant.scenes import read_start_scene
from onedemo.pendant.serve import open_pendant
from onedemo.pendant.session import Settings
from pendant.driver import TOKEN, Api, client_of

HOVER = 0.125
"""The TCP 10 cm above a 5 cm cube's centre."""


@pytest.fixture
def narrow(tmp_path: Path) -> Iterator[Api]:
    """A pendant whose robot cell (``--cell``) limits joint 1, the base, to ±20°."""
    text = (resources.files("onedemo") / "data" / "cell.yaml").read_text()
    path = tmp_path / "cell.yaml"
    path.write_text(text.replace("joint_limits_deg: [360.0,", "joint_limits_deg: [20.0,"))
    settings = Settings(tmp_path / "library", pace=0.0, render=False, cell=read_cell(path))
    with open_pendant(read_start_scene(None), settings, TOKEN) as app, client_of(app) as client:
        yield Api(client)


def _close(a: list[float], b: list[float], tol: float) -> bool:
    return math.dist(a, b) <= tol


def test_every_state_carries_the_arms_joints_and_its_points(api: Api) -> None:
    state = api.get("/api/state")
    assert len(state["joints_deg"]) == 6 and abs(state["joints_deg"][2]) > 30  # the elbow bent
    base, shoulder, elbow, wrist, flange, tcp = state["arm"]
    assert base == [0.0, 0.0, 0.0] and _close(shoulder, [0.0, 0.006, 0.1525], 1e-3)
    assert abs(math.dist(shoulder, elbow) - 0.411) < 1e-3 and abs(math.dist(elbow, wrist) - 0.368) < 1e-3
    assert abs(math.dist(wrist, flange) - 0.121) < 1e-3 and abs(math.dist(flange, tcp) - 0.15) < 1e-3
    assert _close(tcp, state["gripper_pose"][:3], 1e-3)  # forward kinematics of the measured joints is the TCP
    info = api.get("/api/info")
    assert info["arm"]["points"] == ["base", "shoulder", "elbow", "wrist", "flange", "tcp"]
    assert info["arm"]["limits_deg"] == [360.0, 360.0, 150.0, 360.0, 360.0, 360.0]
    jogged = api.post("/api/jog", {"dy": 0.1})
    assert jogged["joints_deg"][0] > state["joints_deg"][0] + 10  # the base turned to follow the jog
    assert _close(jogged["arm"][-1], jogged["gripper_pose"][:3], 1e-3)


def test_a_drag_within_reach_takes_the_tcp_there_with_its_orientation_kept(api: Api) -> None:
    start = api.get("/api/state")
    dragged = api.post("/api/drag", {"x": 0.45, "y": 0.12, "z": 0.2})
    assert dragged["reached"] is True and dragged["message"] == "" and dragged["limit"] is None
    assert _close(dragged["gripper_pose"][:3], [0.45, 0.12, 0.2], 0.002)
    turn = abs(sum(a * b for a, b in zip(dragged["gripper_pose"][3:], start["gripper_pose"][3:], strict=True)))
    assert turn > 0.9999  # the tool points as it pointed
    assert _close(dragged["arm"][-1], dragged["gripper_pose"][:3], 1e-3)


def test_a_drag_past_a_joint_limit_stops_at_the_limit_and_says_so_and_the_session_goes_on(narrow: Api) -> None:
    dragged = narrow.post("/api/drag", {"x": 0.3, "y": 0.3, "z": 0.3})  # 45° round the base, beyond ±20°
    assert dragged["reached"] is False
    assert dragged["limit"]["kind"] == "joint_limit" and dragged["limit"]["joint"] == 1
    assert 18.0 <= dragged["joints_deg"][0] <= 20.0  # as far as the base turns, and no farther
    message = dragged["message"]
    assert message.startswith("joint 1 (the base) is at its limit of ±20°: the arm stops there") and "\n" not in message
    x, y, _ = dragged["gripper_pose"][:3]
    assert abs(math.atan2(y, x) - math.radians(20)) < math.radians(2)  # on the line it was dragged along
    back = narrow.post("/api/drag", {"x": 0.4, "y": 0.0, "z": 0.2})  # no protective stop holds the arm
    assert back["reached"] is True and _close(back["gripper_pose"][:3], [0.4, 0.0, 0.2], 0.002)


def test_a_drag_out_of_reach_or_through_the_table_stops_at_the_edge(api: Api) -> None:
    far = api.post("/api/drag", {"x": 1.2, "y": 0.0, "z": 0.3})
    assert far["reached"] is False and far["limit"]["kind"] == "reach"
    assert far["message"].startswith("the arm is stretched as far as it reaches")
    assert 0.6 < far["gripper_pose"][0] < 0.9 and abs(far["gripper_pose"][1]) < 0.002
    down = api.post("/api/drag", {"x": 0.55, "y": 0.2, "z": -0.2})
    assert down["reached"] is False and down["limit"]["kind"] == "workspace"
    assert abs(down["gripper_pose"][2] - 0.013) < 0.002  # the jaws' tips 3 mm above the table
    up = api.post("/api/drag", {"x": 0.4, "y": 0.1, "z": 0.25})
    assert up["reached"] is True


def test_a_drag_body_is_strict_and_needs_the_token_and_the_pages_origin(api: Api) -> None:
    client = api.client
    for body in ({"x": "0.4", "y": 0.0, "z": 0.2}, {"x": 0.4, "y": 0.0}, {"x": 0.4, "y": 0.0, "z": 0.2, "w": 1}):
        answer = client.post("/api/drag", json=body, headers=api.headers)
        assert answer.status_code == 422 and "\n" not in answer.json()["error"], answer.text
    assert client.post("/api/drag", json={"x": 0.4, "y": 0.0, "z": 0.2}).status_code == 401
    foreign = {**api.headers, "Origin": "http://evil.example"}
    assert client.post("/api/drag", json={"x": 0.4, "y": 0.0, "z": 0.2}, headers=foreign).status_code == 403


def _drag(api: Api, x: float, y: float, z: float) -> None:
    assert api.post("/api/drag", {"x": x, "y": y, "z": z})["reached"] is True


def test_demonstrations_taught_by_dragging_learn_pick_and_place(api: Api, library: Path) -> None:
    poses = api.get("/api/state")["poses"]
    rx, ry, _ = poses["red"][:3]
    sx, sy, _ = poses["spot_3"][:3]
    api.post("/api/segment/start")  # pick red from spot_2
    _drag(api, rx, ry, HOVER)
    api.post("/api/waypoint")
    _drag(api, rx, ry, 0.025)
    api.post("/api/waypoint")
    assert api.post("/api/gripper", {"closed": True})["held"] == "red"
    _drag(api, rx, ry, HOVER)
    api.post("/api/waypoint")
    picked = api.post("/api/segment/stop")["skills"]
    api.post("/api/segment/start")  # place it on spot_3
    _drag(api, sx, sy, HOVER + 0.005)
    api.post("/api/waypoint")
    _drag(api, sx, sy, 0.03)
    api.post("/api/waypoint")
    assert api.post("/api/gripper", {"closed": False})["held"] is None
    _drag(api, sx, sy, HOVER + 0.005)
    api.post("/api/waypoint")
    placed = api.post("/api/segment/stop")["skills"]
    assert [c["name"] for c in picked] == ["pick_cube_from_spot"]
    assert [c["name"] for c in placed] == ["place_cube_on_spot"]
    assert "(is_occupying_spot ?cube ?spot)" in picked[0]["preconditions"]
    assert sorted(p.name for p in (library / "logs").glob("*.jsonl")) == ["teach-001.jsonl", "teach-002.jsonl"]
    state = api.get("/api/state")
    assert ["is_occupying_spot", "red", "spot_3"] in state["facts"]


def test_a_jog_the_arm_cannot_make_is_refused_in_one_line_and_the_next_jog_runs(api: Api) -> None:
    answer = api.client.post("/api/jog", json={"dx": 0.5}, headers=api.headers)  # the TCP 0.8 m out, pointing down
    assert answer.status_code == 409 and answer.json()["error"].startswith("jog: the arm stopped on the way: ")
    assert api.post("/api/jog", {"dz": 0.05})["gripper_pose"][2] > 0.34
