"""The pendant's web server: the page, the JSON API over a :class:`~onedemo.pendant.session.Session`, the streams.

:func:`create_app` builds the FastAPI application around one session, handed to the routes through a dependency.
Routes only parse, call the session and return its document. Three guards stand in front of them:

- **Token.** Every ``/api`` request must carry the session token, as ``Authorization: Bearer T`` or ``?token=T``
  (the page's image and event stream cannot set headers); without it the answer is 401. The page, its static
  files and ``/openapi.json`` are public: they hold nothing of the session.
- **Body size.** A request body larger than :data:`MAX_BODY_BYTES` is refused with 413 before it is read whole.
- **One-line errors.** A refused request answers HTTP 4xx with ``{"error": "<one line>"}``: the session's own
  refusals (:class:`~onedemo.pendant.session.PendantError`), bad input in onedemo's words (the same line as the
  command line prints), and request bodies that do not fit the models, naming the field.

``/api/live`` streams the state documents as server-sent events and ``/api/video`` the rendered images as motion
JPEG; both wait on the session's hub in a worker thread, so the event loop never blocks.
"""

from __future__ import annotations

import asyncio
import hmac
import json
import math
from collections.abc import AsyncIterator
from importlib import resources
from typing import Annotated, Any
from urllib.parse import parse_qs

import anyio
from fastapi import Depends, FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, Response, StreamingResponse
from fastapi.staticfiles import StaticFiles
from starlette.exceptions import HTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from onedemo.errors import InputError, error_line
from onedemo.geometry import Pose
from onedemo.pendant import models
from onedemo.pendant.refused import PendantError
from onedemo.pendant.scenes import scene_from_json
from onedemo.pendant.session import Session
from onedemo.scene.files import format_scene

MAX_BODY_BYTES = 2 * 2**20
"""The largest request body accepted (2 MiB: a scene of a few thousand objects)."""
KEEPALIVE_S = 15.0


class _Guard:
    """ASGI middleware: the token on ``/api``, and the body size limit on every request."""

    def __init__(self, app: ASGIApp, token: str) -> None:
        self.app = app
        self.token = token

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope.get("headers", [])}
        if scope["path"].startswith("/api") and not self._authorised(scope, headers):
            await _error(
                401, "expected the session token (Authorization: Bearer T or ?token=T), found none that matches"
            )(scope, receive, send)
            return
        length = headers.get("content-length", "")
        if length.isdigit() and int(length) > MAX_BODY_BYTES:
            await _error(413, f"expected a request body of at most {MAX_BODY_BYTES} bytes, found {length}")(
                scope, receive, send
            )
            return
        seen = 0

        async def limited() -> Message:
            nonlocal seen
            message = await receive()
            seen += len(message.get("body", b""))
            if seen > MAX_BODY_BYTES:
                raise PendantError(f"expected a request body of at most {MAX_BODY_BYTES} bytes, found more", 413)
            return message

        await self.app(scope, limited, send)

    def _authorised(self, scope: Scope, headers: dict[str, str]) -> bool:
        given = headers.get("authorization", "")
        if given.lower().startswith("bearer ") and hmac.compare_digest(given[7:].strip(), self.token):
            return True
        query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
        return any(hmac.compare_digest(t, self.token) for t in query.get("token", []))


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status)


def _validation_line(err: RequestValidationError) -> str:
    first = err.errors()[0] if err.errors() else {}
    where = [str(p) for p in first.get("loc", ()) if p != "body"]
    field = f"field '{'.'.join(where)}': " if where else ""
    found = first.get("input")
    shown = json.dumps(found)[:80] if isinstance(found, str | int | float | bool | None) else type(found).__name__
    return f"request body: {field}{first.get('msg', 'invalid')}, found {shown}"


def _current(request: Request) -> Session:
    found: Session = request.app.state.session
    return found


use = Annotated[Session, Depends(_current)]
"""The session of the app, for a route (a dependency, not a global)."""


def create_app(session: Session, token: str) -> FastAPI:
    """The pendant's application: page, API and streams over ``session``, guarded by ``token``."""
    app = FastAPI(title="onedemo teach pendant", version="1", docs_url=None, redoc_url=None)
    app.state.session = session

    @app.exception_handler(PendantError)
    async def refused(_: Request, err: PendantError) -> JSONResponse:
        return _error(err.status, err.message)

    @app.exception_handler(InputError)
    async def bad_input(_: Request, err: InputError) -> JSONResponse:
        return _error(422, error_line(err))

    @app.exception_handler(RequestValidationError)
    async def bad_body(_: Request, err: RequestValidationError) -> JSONResponse:
        return _error(422, _validation_line(err))

    @app.exception_handler(Exception)
    async def failed(_: Request, err: Exception) -> JSONResponse:  # a bug: still one line, never a traceback
        return _error(500, f"internal error: {type(err).__name__}: {' '.join(str(err).split())}")

    @app.exception_handler(HTTPException)
    async def http_error(_: Request, err: HTTPException) -> JSONResponse:
        return _error(err.status_code, str(err.detail))

    static = resources.files("onedemo.pendant") / "static"
    app.mount("/static", StaticFiles(directory=str(static)), name="static")

    @app.get("/", response_class=HTMLResponse, include_in_schema=False)
    def page() -> HTMLResponse:
        return HTMLResponse((static / "index.html").read_text(encoding="utf-8"))

    @app.get("/api/state")
    def state(s: use) -> dict[str, Any]:
        """The cell now: gripper, poses, facts, the segment being recorded."""
        return s.state()

    @app.get("/api/info")
    def info(s: use) -> dict[str, Any]:
        """What the page needs once: the nodes, the predicates in words, the folders."""
        return s.info()

    @app.get("/api/scene")
    def get_scene(s: use) -> Response:
        """The cell now as a scene file (to keep as a goal, or to reset to later): the very text of the file."""
        return Response(format_scene(s.scene()), media_type="application/json")

    @app.post("/api/scene")
    def set_scene(body: dict[str, Any], s: use) -> dict[str, Any]:
        """Resets the cell to a scene (a scene file's JSON)."""
        return s.set_scene(scene_from_json(body))

    @app.post("/api/reset")
    def reset(s: use) -> dict[str, Any]:
        """Resets the cell to the scene the session started from."""
        return s.set_scene(s.initial)

    @app.post("/api/jog")
    def jog(body: models.Jog, s: use) -> dict[str, Any]:
        """Moves the gripper by a world offset (m) and turns it about z (rad), in physics."""
        return s.jog(body.dx, body.dy, body.dz, body.dyaw)

    @app.post("/api/move_to")
    def move_to(body: models.MoveTo, s: use) -> dict[str, Any]:
        """A straight-line move of the gripper to a pose."""
        if math.fsum(q * q for q in body.pose[3:]) < 1e-12:
            raise PendantError(f"move_to: field 'pose': expected a unit quaternion, found {body.pose[3:]}", 422)
        return s.move_to(Pose.from_list(body.pose))

    @app.post("/api/move_above")
    def move_above(body: models.MoveAbove, s: use) -> dict[str, Any]:
        """Moves the gripper 10 cm above a node, or above a table point (the top view's click)."""
        return s.move_above(body.node, body.x, body.y)

    @app.post("/api/gripper")
    def gripper(body: models.Gripper, s: use) -> dict[str, Any]:
        """Closes or opens the gripper."""
        return s.gripper(body.closed)

    @app.post("/api/waypoint")
    def waypoint(s: use) -> dict[str, Any]:
        """The waypoint button."""
        return s.waypoint()

    @app.post("/api/segment/start")
    def start(s: use) -> dict[str, Any]:
        """The start button: begins a demonstration."""
        return s.start()

    @app.post("/api/segment/stop")
    def stop(s: use) -> dict[str, Any]:
        """The stop button: ends the demonstration, saves its log, learns it; the skills understood."""
        return s.stop()

    @app.get("/api/library")
    def library(s: use) -> dict[str, Any]:
        """Every skill as a card, and the domain."""
        return s.library_doc()

    @app.post("/api/skill/rename")
    def rename(body: models.Rename, s: use) -> dict[str, Any]:
        """Renames a skill; the library as saved."""
        return s.editor.rename(body.skill, body.name)

    @app.post("/api/skill/delete")
    def delete(body: models.SkillRef, s: use) -> dict[str, Any]:
        """Deletes a skill; the library as saved."""
        return s.editor.delete(body.skill)

    @app.post("/api/skill/strike")
    def strike(body: models.Strike, s: use) -> dict[str, Any]:
        """Strikes out a precondition (kept as a user edit); the library as saved."""
        return s.editor.strike(body.skill, body.precondition)

    @app.post("/api/plan")
    def plan(body: models.Plan, s: use) -> dict[str, Any]:
        """Plans from the cell now to a goal; the plan in words, or why there is none."""
        goal = scene_from_json(body.goal_scene, "goal_scene") if body.goal_scene is not None else None
        return s.plan(body.goal_facts, goal)

    @app.post("/api/run")
    def run(s: use) -> dict[str, Any]:
        """Executes the last plan in the live cell, every step checked; whether the goal was reached."""
        return s.run()

    @app.get("/api/download/{name:path}")
    def download(name: str, s: use) -> FileResponse:
        """A file of the library (``domain.pddl``, ``logs/…``) or of the plan folder (``program.drl``, …)."""
        path = s.download(name)
        return FileResponse(path, filename=path.name, media_type="text/plain; charset=utf-8")

    @app.get("/api/frame.jpg")
    def frame(s: use) -> Response:
        """The latest live image."""
        _, jpeg = s.hub.next_frame(0, 0.0)
        if jpeg is None:
            raise PendantError(s.render_note or "expected a live image, found none yet", 404)
        return Response(jpeg, media_type="image/jpeg")

    @app.get("/api/live")
    async def live(request: Request, s: use, max_events: int = 0) -> StreamingResponse:
        """Server-sent events: every state document (with the network's layout) as it changes."""
        return StreamingResponse(_events(request, s, max_events), media_type="text/event-stream")

    @app.get("/api/video")
    async def video(request: Request, s: use) -> StreamingResponse:
        """The live image as motion JPEG (``multipart/x-mixed-replace``)."""
        return StreamingResponse(_frames(request, s), media_type="multipart/x-mixed-replace; boundary=frame")

    app.add_middleware(_Guard, token=token)
    return app


async def _events(request: Request, session: Session, max_events: int) -> AsyncIterator[str]:
    seq, latest = session.hub.next_state(0, 0.0)  # the latest state at once: the page draws without waiting
    assert latest is not None  # the session published its first state when it loaded the cell
    yield f"data: {json.dumps(latest)}\n\n"
    sent, quiet = 1, 0.0
    while not session.hub.closed and (max_events <= 0 or sent < max_events):
        seq, latest = await anyio.to_thread.run_sync(session.hub.next_state, seq, 1.0)
        if latest is not None:
            yield f"data: {json.dumps(latest)}\n\n"
            sent, quiet = sent + 1, 0.0
            continue
        if await request.is_disconnected():
            return
        quiet += 1.0
        if quiet >= KEEPALIVE_S:
            quiet = 0.0
            yield ": keepalive\n\n"


async def _frames(request: Request, session: Session) -> AsyncIterator[bytes]:
    seq = 0
    while not session.hub.closed:
        seq, jpeg = await anyio.to_thread.run_sync(session.hub.next_frame, seq, 1.0)
        if jpeg is not None:
            yield b"--frame\r\nContent-Type: image/jpeg\r\nContent-Length: %d\r\n\r\n" % len(jpeg) + jpeg + b"\r\n"
        elif await request.is_disconnected():
            return
        await asyncio.sleep(0)
