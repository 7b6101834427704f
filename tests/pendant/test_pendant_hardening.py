"""The pendant against a room full of viewers, concurrent plans, hostile requests and foreign pages."""

from __future__ import annotations

import contextlib
import json
import selectors
import socket
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi import FastAPI

from onedemo.pendant.routes.streams import LIVE_BUDGET_EVENTS, VIDEO_BUDGET_FPS, VIDEO_FPS
from pendant.driver import TOKEN, Api, http_exchange, request_bytes, teach_four

GOALS = (
    "(is_occupying_spot red spot_2) (is_stacked_on green yellow)",
    "(is_occupying_spot red spot_2)",
)
"""Two goals from the taught end state (red on green on spot_3)."""


@contextmanager
def open_streams(port: int, count: int) -> Iterator[list[socket.socket]]:
    """``count`` streams held open (half state events, half video), read by one thread as a browser reads them."""
    sockets = []
    for i in range(count):
        sock = socket.create_connection(("127.0.0.1", port))
        path = f"/api/live?token={TOKEN}" if i % 2 == 0 else f"/api/video?token={TOKEN}"
        sock.sendall(f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
        sockets.append(sock)
    for sock in sockets:  # every stream answered: its first item (the latest state or image) came at once
        sock.settimeout(30)
        assert sock.recv(4096).startswith(b"HTTP/1.1 200")
    stop = threading.Event()

    def drain() -> None:
        with selectors.DefaultSelector() as selector:
            for sock in sockets:
                sock.setblocking(False)
                selector.register(sock, selectors.EVENT_READ)
            while not stop.is_set():
                for key, _ in selector.select(0.1):
                    with contextlib.suppress(BlockingIOError):
                        key.fileobj.recv(1 << 16)  # type: ignore[union-attr]

    reader = threading.Thread(target=drain, daemon=True)
    reader.start()
    try:
        yield sockets
    finally:
        stop.set()
        reader.join(timeout=5)
        for sock in sockets:
            sock.close()


def _timed(call: Any) -> float:
    start = time.perf_counter()
    answer = call()
    assert answer.status_code == 200, answer.text
    return time.perf_counter() - start


def _controls(client: httpx.Client) -> dict[str, float]:
    """Seconds a jog, a state read, start, waypoint and stop take (the stop refused: nothing changed)."""
    took = {
        "jog": _timed(lambda: client.post("/api/jog", json={"dz": 0.02})),
        "state": _timed(lambda: client.get("/api/state")),
        "start": _timed(lambda: client.post("/api/segment/start")),
        "waypoint": _timed(lambda: client.post("/api/waypoint")),
    }
    start = time.perf_counter()
    assert client.post("/api/segment/stop").status_code == 422
    took["stop"] = time.perf_counter() - start
    assert client.get("/api/state").json()["recording"] is False
    return took


def test_sixty_open_streams_leave_the_controls_answering_at_once(served: tuple[FastAPI, int]) -> None:
    _, port = served
    base, headers = f"http://127.0.0.1:{port}", {"Authorization": f"Bearer {TOKEN}"}
    with httpx.Client(base_url=base, headers=headers, timeout=60) as client:
        alone = _controls(client)  # the same controls without viewers: the physics' own time
        with open_streams(port, 60):
            watched = _controls(client)
    late = {k: round(watched[k] - alone[k], 3) for k in alone}
    # with a worker thread per stream, each request waited for a thread: up to a second, whatever it asked;
    # the jog's own physics and images share the two cores with thirty video streams, so it gets more room
    assert max(late[k] for k in ("state", "start", "waypoint", "stop")) < 0.5, (late, alone)
    assert late["jog"] < 1.5, (late, alone)


def _frames_per_stream(port: int, count: int, seconds: float) -> list[int]:
    """Images each of ``count`` open ``/api/video`` streams delivers in ``seconds`` (after its first)."""
    sockets = []
    for _ in range(count):
        sock = socket.create_connection(("127.0.0.1", port))
        sock.sendall(f"GET /api/video?token={TOKEN} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
        sockets.append(sock)
    received = [b""] * count
    with selectors.DefaultSelector() as selector:
        for i, sock in enumerate(sockets):
            sock.setblocking(False)
            selector.register(sock, selectors.EVENT_READ, i)
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            for key, _ in selector.select(0.1):
                with contextlib.suppress(BlockingIOError):
                    received[key.data] += key.fileobj.recv(1 << 20)  # type: ignore[union-attr]
    for sock in sockets:
        sock.close()
    return [r.count(b"--frame\r\n") - 1 for r in received]


def test_many_video_streams_share_a_budget_of_images_and_each_keeps_moving(served: tuple[FastAPI, int]) -> None:
    _, port = served
    frames = _frames_per_stream(port, 40, 3.0)
    # forty streams at 30 images a second would send 3,600 images; together they get the budget's 240 a second
    assert sum(frames) <= 1.25 * VIDEO_BUDGET_FPS * 3.0, frames
    assert min(frames) >= 3, frames  # every viewer's image still moves: 6 a second each
    assert sorted(frames)[20] <= VIDEO_FPS * 3.0 / 3, frames  # a third of the rate of a lone stream, or less


def _events_per_stream(port: int, count: int, seconds: float) -> list[int]:
    """States each of ``count`` open ``/api/live`` streams delivers in ``seconds`` while the gripper jogs."""
    sockets = []
    for _ in range(count):
        sock = socket.create_connection(("127.0.0.1", port))
        sock.sendall(f"GET /api/live?token={TOKEN} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
        sockets.append(sock)
    received = [b""] * count
    moving = threading.Event()

    def jog() -> None:
        with httpx.Client(base_url=f"http://127.0.0.1:{port}", headers={"Authorization": f"Bearer {TOKEN}"}) as c:
            n = 0
            while not moving.is_set():
                c.post("/api/jog", json={"dy": 0.03 if n % 2 == 0 else -0.03}, timeout=60)
                n += 1

    jogger = threading.Thread(target=jog, daemon=True)
    jogger.start()
    with selectors.DefaultSelector() as selector:
        for i, sock in enumerate(sockets):
            sock.setblocking(False)
            selector.register(sock, selectors.EVENT_READ, i)
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            for key, _ in selector.select(0.1):
                with contextlib.suppress(BlockingIOError):
                    received[key.data] += key.fileobj.recv(1 << 20)  # type: ignore[union-attr]
    moving.set()
    jogger.join(timeout=60)
    for sock in sockets:
        sock.close()
    return [r.count(b"\ndata: ") - 1 for r in received]  # after the first (the latest state, at once)


def test_many_state_streams_share_a_budget_of_states_and_each_keeps_moving(served: tuple[FastAPI, int]) -> None:
    _, port = served
    events = _events_per_stream(port, 40, 3.0)
    # the physics publishes a state every 1/30 s of simulated time, here faster than the wall clock: forty
    # streams sending each would send thousands; together they get the budget's 600 a second
    assert sum(events) <= 1.25 * LIVE_BUDGET_EVENTS * 3.0, events
    assert min(events) >= 3, events  # every page's view still moves


def test_streams_beyond_the_cap_are_refused_with_503(served: tuple[FastAPI, int]) -> None:
    app, port = served
    app.state.streams.cap = 4
    with open_streams(port, 4):
        refused = httpx.get(f"http://127.0.0.1:{port}/api/live?token={TOKEN}", timeout=30)
        assert refused.status_code == 503 and "at most 4 open live streams" in refused.json()["error"]
        assert httpx.get(f"http://127.0.0.1:{port}/api/state?token={TOKEN}", timeout=30).status_code == 200
    deadline = time.monotonic() + 10  # closed streams are counted out as they end
    while app.state.streams.open and time.monotonic() < deadline:
        time.sleep(0.05)
    assert app.state.streams.open == 0


def test_twenty_concurrent_plans_never_mix_the_plan_folder(api: Api, library: Path) -> None:
    teach_four(api.post)

    def plan(i: int) -> dict[str, Any]:
        answer = api.client.post("/api/plan", json={"goal_facts": GOALS[i % 2]}, headers=api.headers)
        assert answer.status_code == 200, answer.text
        value: dict[str, Any] = answer.json()
        return value

    with ThreadPoolExecutor(max_workers=20) as pool:
        answers = list(pool.map(plan, range(20)))
    for i, answer in enumerate(answers):
        assert answer["status"] == "solved"
        assert sorted(answer["goal"]) == sorted(f"({g})" for g in GOALS[i % 2].strip("()").split(") ("))
    folder = library / "plan"
    written = json.loads((folder / "plan.json").read_text())
    problem = (folder / "problem.pddl").read_text()
    goal = problem.split("(:goal", 1)[1]
    assert all(fact in goal for fact in written["goal"])
    assert goal.count("(is_") == len(written["goal"])


def test_hostile_requests_get_one_line_4xx_and_the_connection_stays_open(
    served: tuple[FastAPI, int], capfd: pytest.CaptureFixture[str]
) -> None:
    _, port = served
    nested = "(" * 10_000 + ")" * 10_000
    cases = [
        ("GET", "/api/download/" + "a" * 5000, b"", 404, "download"),
        ("POST", "/api/move_to", json.dumps({"pose": [0.3, 0, 0.3, 1e200, 0, 0, 1]}).encode(), 422, "pose.3"),
        ("POST", "/api/plan", json.dumps({"goal_facts": nested}).encode(), 422, "nested at most"),
        ("POST", "/api/jog", b'{"dx": "0.01"}', 422, "field 'dx'"),
        ("POST", "/api/jog", b'{"dx": true}', 422, "field 'dx'"),
        ("POST", "/api/gripper", b'{"closed": "yes"}', 422, "field 'closed'"),
        ("POST", "/api/jog", b'{"dx": 0.01, "dx": 0.02}', 422, "'dx' twice"),
        ("POST", "/api/jog", b'{"dx": NaN}', 422, "JSON number"),
    ]
    with socket.create_connection(("127.0.0.1", port), timeout=60) as sock:
        for method, path, body, status, words in cases:
            got, _, answer = http_exchange(sock, request_bytes(method, path, port, body))
            error = json.loads(answer)["error"]
            assert got == status and words in error and "\n" not in error, (path, body[:40], error)
            assert "/tmp" not in error and str(Path.cwd()) not in error
            ok, _, state = http_exchange(sock, request_bytes("GET", "/api/state", port))  # the same connection
            assert ok == 200 and json.loads(state)["recording"] is False
    err = capfd.readouterr().err
    assert "Traceback" not in err
    assert sum("refused with" in line for line in err.splitlines()) == len(cases)


def test_a_bug_is_one_line_with_a_request_id_and_the_connection_survives(
    served: tuple[FastAPI, int], capfd: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    app, port = served

    def broken() -> dict[str, Any]:
        raise KeyError("a bug")

    monkeypatch.setattr(app.state.session, "info", broken)  # a fault injected where no real bug is known
    with socket.create_connection(("127.0.0.1", port), timeout=60) as sock:
        status, _, body = http_exchange(sock, request_bytes("GET", "/api/info", port))
        error = json.loads(body)["error"]
        assert status == 500 and error.startswith("internal error (request r") and "KeyError" in error
        assert http_exchange(sock, request_bytes("GET", "/api/state", port))[0] == 200
    lines = [line for line in capfd.readouterr().err.splitlines() if "failed" in line]
    assert len(lines) == 1 and "GET /api/info failed: KeyError" in lines[0]
    assert "Traceback" not in capfd.readouterr().err


def test_a_chunked_body_over_the_limit_is_413(served: tuple[FastAPI, int]) -> None:
    _, port = served
    chunk = b"x" * 2**16
    body = b"".join(b"%x\r\n%s\r\n" % (len(chunk), chunk) for _ in range(40)) + b"0\r\n\r\n"  # 2.5 MiB
    headers = {"Transfer-Encoding": "chunked", "Content-Type": "application/json"}
    with socket.create_connection(("127.0.0.1", port), timeout=60) as sock:
        sock.sendall(request_bytes("POST", "/api/scene", port, headers=headers))
        with contextlib.suppress(BrokenPipeError, ConnectionResetError):  # answered before the body ended
            sock.sendall(body)
        answer = b""
        while b"}" not in answer and (chunk := sock.recv(65536)):
            answer += chunk
    assert answer.startswith(b"HTTP/1.1 413") and b"at most" in answer


def test_a_foreign_host_or_origin_is_refused(served: tuple[FastAPI, int]) -> None:
    _, port = served
    base, token = f"http://127.0.0.1:{port}", {"Authorization": f"Bearer {TOKEN}"}
    rebound = httpx.get(f"{base}/api/state", headers={**token, "Host": f"evil.example:{port}"}, timeout=30)
    assert rebound.status_code == 421 and "evil.example" in rebound.json()["error"]
    assert httpx.get(f"{base}/", headers={"Host": "evil.example"}, timeout=30).status_code == 421
    foreign = httpx.post(f"{base}/api/jog", json={"dz": 0.01}, headers={**token, "Origin": "http://evil.example"})
    assert foreign.status_code == 403 and "Origin" in foreign.json()["error"]
    own = httpx.post(f"{base}/api/jog", json={"dz": 0.01}, headers={**token, "Origin": base}, timeout=30)
    assert own.status_code == 200
    for host in (f"localhost:{port}", f"127.0.0.2:{port}", f"[::1]:{port}"):
        assert httpx.get(f"{base}/api/state", headers={**token, "Host": host}, timeout=30).status_code == 200


def test_the_token_is_traded_once_for_an_httponly_strict_cookie(served: tuple[FastAPI, int]) -> None:
    _, port = served
    base = f"http://127.0.0.1:{port}"
    with httpx.Client(base_url=base, timeout=30) as browser:
        first = browser.get(f"/?token={TOKEN}")
        assert first.status_code == 303 and first.headers["location"] == "/"
        cookie = first.headers["set-cookie"]
        assert "HttpOnly" in cookie and "SameSite=Strict" in cookie and TOKEN not in cookie
        assert browser.get("/").status_code == 200
        assert browser.get("/api/state").status_code == 200  # the cookie alone, no token in the URL
        assert browser.post("/api/jog", json={"dz": 0.01}).status_code == 200
    forged = httpx.get(f"{base}/api/state", cookies={"onedemo_session": "forged"}, timeout=30)
    assert forged.status_code == 401
    assert httpx.get(f"{base}/api/state", timeout=30).status_code == 401
    assert httpx.get(f"{base}/api/state?token={TOKEN}", timeout=30).status_code == 200  # API clients as before


def test_the_openapi_document_describes_every_endpoints_answer(api: Api) -> None:
    paths = api.client.get("/openapi.json").json()["paths"]
    for path in ("/api/state", "/api/jog", "/api/segment/stop", "/api/library", "/api/plan", "/api/run"):
        method = "get" if path in ("/api/state", "/api/library") else "post"
        schema = paths[path][method]["responses"]["200"]["content"]["application/json"]["schema"]
        assert "$ref" in schema, path
    assert {"/api/live", "/api/video", "/api/frame.jpg", "/api/download/{name}"} <= set(paths)
    assert api.client.get("/favicon.ico").status_code == 200


def test_four_demonstrations_answer_in_plain_words(api: Api) -> None:
    cards = teach_four(api.post)
    unstack = next(c for c in cards if c["name"] == "unstack_cube_from_cube")
    assert "green sits on yellow" in unstack["needs"] and "the gripper holds nothing" in unstack["needs"]
    assert "the gripper holds green" in unstack["afterwards"]
    stack = next(c for c in cards if c["name"] == "stack_cube_on_cube")
    assert stack["frame"]["sentence"] == (
        "The motion is replayed relative to green where it was at the end, because the gripper released red "
        "and then red sits on green."
    )
    for card in cards:
        shown = [*card["needs"], *card["afterwards"], *card["takes"], card["frame"]["sentence"], *card["warnings"]]
        assert not any("?" in text for text in shown), card["name"]
