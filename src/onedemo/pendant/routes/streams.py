"""Routes of the live view: the state as server-sent events, the image as motion JPEG, the latest image.

Both streams are async generators on the server's event loop: they wait on the hub's
:class:`~onedemo.pendant.live.LoopSignal` and hold no worker thread, so any number of viewers leaves the
thread pool to the controls (a jog, a stop, a state read). A server takes at most ``max_streams`` open streams
(:data:`MAX_STREAMS` by default); one more is answered 503 with a one-line reason, before anything is streamed.
Each stream starts with the latest item at once (the page draws without waiting: no black start). ``/api/live``
then sends each newer state, skipping to the newest when a reader is slow, and a comment every
:data:`KEEPALIVE_S` seconds of quiet, so a closed page is noticed. ``/api/video`` sends the newest image
:data:`VIDEO_FPS` times a second on a schedule, as a camera does — the same image again while the cell stands
still — each part numbered by its image (``X-Frame``), so a client can tell new images from repeated ones. The
video streams of a server share :data:`VIDEO_BUDGET_FPS` images a second: up to eight streams get 30 each, more
share the budget (a hundred open videos get 2.4 each), so a room full of viewers cannot take the processor from
the controls. Each state is encoded once for every ``/api/live`` reader
(:meth:`~onedemo.pendant.live.Hub.latest_event`), and the ``/api/live`` streams share
:data:`LIVE_BUDGET_EVENTS` states a second the same way: a lone page gets every state the physics publishes (30 a
second while the arm moves), a hundred open pages get 6 a second each, always the newest. Without the budget a
hundred pages meant 3,000 sends a second on the event loop, whose share of the interpreter the physics thread then
lacked: a jog took a quarter of a second longer.
"""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator, Iterator
from contextlib import contextmanager

from fastapi import APIRouter, Request
from fastapi.responses import Response, StreamingResponse

from onedemo.pendant.live import Hub
from onedemo.pendant.refused import PendantError
from onedemo.pendant.responses import Refusal
from onedemo.pendant.routes import Current

VIDEO_FPS = 30.0
"""Images a second ``/api/video`` sends: the newest one each time, the same again while the cell stands still."""
VIDEO_BUDGET_FPS = 240.0
"""Images a second all ``/api/video`` streams of a server send together (:data:`VIDEO_FPS` each up to eight)."""
CATCH_UP_S = 1.0
"""How far behind its schedule a video stream catches up (a longer stall starts the schedule afresh)."""
STATES_FPS = 30.0
"""States a second the physics publishes while the arm moves (the session's ``sample_hz``)."""
LIVE_BUDGET_EVENTS = 600.0
"""States a second all ``/api/live`` streams of a server send together (every state, up to twenty streams)."""
MAX_STREAMS = 256
"""Open ``/api/live`` and ``/api/video`` streams a server takes at once (a hundred pages with both)."""
KEEPALIVE_S = 15.0
WAIT_S = 1.0

router = APIRouter(prefix="/api", tags=["streams"], responses={"4XX": {"model": Refusal, "description": "refused"}})


class StreamCount:
    """The open streams of one server, against its cap.

    Args:
        cap: The most streams open at once.
    """

    def __init__(self, cap: int = MAX_STREAMS) -> None:
        self.cap = cap
        self.open = 0
        self.videos = 0

    def admit(self) -> None:
        """Refuses a stream beyond the cap.

        Raises:
            PendantError: ``cap`` streams are open (503).
        """
        if self.open >= self.cap:
            raise PendantError(
                f"expected at most {self.cap} open live streams, found {self.open}: close a pendant page or tab", 503
            )

    @contextmanager
    def held(self, video: bool = False) -> Iterator[None]:
        """Counts one stream (a video with ``video``, else a state stream) while the block runs."""
        self.open += 1
        self.videos += video
        try:
            yield
        finally:
            self.open -= 1
            self.videos -= video

    def live_period_s(self) -> float:
        """Seconds one state stream waits after a send: none while the budget covers every stream's states."""
        lives = self.open - self.videos
        return lives / LIVE_BUDGET_EVENTS if lives * STATES_FPS > LIVE_BUDGET_EVENTS else 0.0

    def video_period_s(self) -> float:
        """Seconds between two images of one video stream: 1/30 s, or the budget's share when many are open."""
        return max(1.0 / VIDEO_FPS, self.videos / VIDEO_BUDGET_FPS)


def _count(request: Request) -> StreamCount:
    found: StreamCount = request.app.state.streams
    return found


@router.get("/frame.jpg", response_class=Response, responses={200: {"content": {"image/jpeg": {}}}})
def frame(s: Current) -> Response:
    """The latest live image."""
    _, jpeg = s.hub.latest_frame()
    if jpeg is None:
        raise PendantError(s.render_note or "expected a live image, found none yet", 404)
    return Response(jpeg, media_type="image/jpeg")


@router.get("/live", response_class=StreamingResponse, responses={200: {"content": {"text/event-stream": {}}}})
async def live(request: Request, s: Current, max_events: int = 0) -> StreamingResponse:
    """Server-sent events: every state document (with the network's layout) as it changes."""
    count = _count(request)
    count.admit()
    return StreamingResponse(_events(s.hub, count, max_events), media_type="text/event-stream")


@router.get("/video", response_class=StreamingResponse, responses={200: {"content": {"multipart/x-mixed-replace": {}}}})
async def video(request: Request, s: Current, max_frames: int = 0) -> StreamingResponse:
    """The live image as motion JPEG (``multipart/x-mixed-replace``), the latest image first."""
    count = _count(request)
    count.admit()
    return StreamingResponse(_frames(s.hub, count, max_frames), media_type="multipart/x-mixed-replace; boundary=frame")


async def _events(hub: Hub, count: StreamCount, max_events: int) -> AsyncIterator[bytes]:
    with count.held():
        signal = hub.signal()
        seq, sent, quiet = 0, 0, 0.0
        while not hub.closed and (max_events <= 0 or sent < max_events):
            latest_seq, event = hub.latest_event()
            if event and latest_seq > seq:
                seq, sent, quiet = latest_seq, sent + 1, 0.0
                yield event
                period = count.live_period_s()
                if period > 0:  # many readers share the budget: the newest state after the pause, not each one
                    await asyncio.sleep(period)
                continue
            await signal.wait(WAIT_S)
            if hub.latest_event()[0] == seq:
                quiet += WAIT_S
                if quiet >= KEEPALIVE_S:
                    quiet = 0.0
                    yield b": keepalive\n\n"


async def _frames(hub: Hub, count: StreamCount, max_frames: int) -> AsyncIterator[bytes]:
    with count.held(video=True):
        signal, loop = hub.signal(), asyncio.get_running_loop()
        sent = 0
        due = loop.time()
        while not hub.closed and (max_frames <= 0 or sent < max_frames):
            seq, jpeg = hub.latest_frame()
            if jpeg is None:
                await signal.wait(WAIT_S)
                continue
            sent += 1
            head = b"--frame\r\nContent-Type: image/jpeg\r\nContent-Length: %d\r\nX-Frame: %d\r\n\r\n" % (
                len(jpeg),
                seq,
            )
            yield head + jpeg + b"\r\n"
            # on a schedule: late sends are made up, a stall of a second or more starts it afresh
            due += count.video_period_s()
            delay = due - loop.time()
            if delay < -CATCH_UP_S:
                due = loop.time()
            elif delay > 0:
                await asyncio.sleep(delay)
