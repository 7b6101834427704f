"""The live side of the pendant: the latest state document and camera image, handed from physics to the streams.

The physics thread publishes into a :class:`Hub`; each stream (``/api/live`` server-sent events, ``/api/video``
motion JPEG) waits on it for anything newer than what it sent last. A hub keeps only the latest state and the latest
frame, each with a sequence number, so a slow reader skips to the newest instead of falling behind, and the thread
that publishes never waits for a reader. A state is encoded as its server-sent event once, when it is published,
not once per reader. Streams are coroutines on the server's event loop, not threads: each loop
that has readers registers one :class:`LoopSignal`, a future that the publishing thread resolves through
``call_soon_threadsafe`` (once per loop and publish, however many readers wait on it, and not again while a wake-up
is pending), after which each reader takes the latest item. A thousand readers thus cost the physics thread one
wake-up per publish and hold no worker thread, so they never delay a jog or a stop. :class:`FrameRenderer` draws the
cell from its overview camera into a JPEG with one persistent MuJoCo renderer (made in the physics thread, where its
OpenGL context lives); shadows and reflections are switched off, which makes a 640×480 frame several times cheaper
to draw.
"""

from __future__ import annotations

import asyncio
import io
import json
import threading
from typing import Any

import mujoco
import numpy as np
from PIL import Image

from onedemo.sim.cell import Cell

WIDTH, HEIGHT = 640, 480
"""Size of the live image."""


class LoopSignal:
    """The wake-up of every reader on one event loop: a future resolved (and renewed) when the hub publishes.

    Args:
        loop: The event loop whose coroutines wait.
    """

    def __init__(self, loop: asyncio.AbstractEventLoop) -> None:
        self.loop = loop
        self.pending = False
        self._future: asyncio.Future[None] = loop.create_future()

    def fire(self) -> None:
        """Wakes every waiting reader (runs in the loop)."""
        self.pending = False
        if not self._future.done():
            self._future.set_result(None)
        self._future = self.loop.create_future()

    async def wait(self, timeout_s: float) -> None:
        """Returns at the next publish, or after ``timeout_s``."""
        await asyncio.wait((self._future,), timeout=timeout_s)


class Hub:
    """The latest state document and the latest JPEG frame, each numbered, for any number of waiting readers."""

    def __init__(self) -> None:
        self._changed = threading.Condition()
        self._state: dict[str, Any] | None = None
        self._state_seq = 0
        self._event = b""
        self._frame: bytes | None = None
        self._frame_seq = 0
        self._signals: dict[asyncio.AbstractEventLoop, LoopSignal] = {}
        self.closed = False

    def signal(self) -> LoopSignal:
        """The running event loop's signal (made at its first reader)."""
        loop = asyncio.get_running_loop()
        with self._changed:
            found = self._signals.get(loop)
            if found is None:
                found = self._signals[loop] = LoopSignal(loop)
            return found

    def latest_state(self) -> tuple[int, dict[str, Any] | None]:
        """The latest state and its number, without waiting."""
        with self._changed:
            return self._state_seq, self._state

    def latest_event(self) -> tuple[int, bytes]:
        """The latest state as one server-sent event (``data: {json}``, encoded once for every reader) and its number.

        The bytes are empty before the first state.
        """
        with self._changed:
            return self._state_seq, self._event

    def latest_frame(self) -> tuple[int, bytes | None]:
        """The latest frame and its number, without waiting."""
        with self._changed:
            return self._frame_seq, self._frame

    def _wake(self) -> None:
        """Wakes the threads waiting in :meth:`next_state` and every loop's readers (holding the lock)."""
        self._changed.notify_all()
        for loop, signal in list(self._signals.items()):
            if signal.pending:
                continue
            signal.pending = True
            try:
                loop.call_soon_threadsafe(signal.fire)
            except RuntimeError:  # the loop is closed: its readers are gone
                del self._signals[loop]

    def publish_state(self, doc: dict[str, Any]) -> None:
        """Makes ``doc`` the latest state (its ``seq`` field is set here) and wakes the readers."""
        with self._changed:
            self._state_seq += 1
            self._state = {**doc, "seq": self._state_seq}
            self._event = b"data: " + json.dumps(self._state).encode() + b"\n\n"
            self._wake()

    def publish_frame(self, jpeg: bytes) -> None:
        """Makes ``jpeg`` the latest frame and wakes the readers."""
        with self._changed:
            self._frame_seq += 1
            self._frame = jpeg
            self._wake()

    def next_state(self, after: int, timeout_s: float) -> tuple[int, dict[str, Any] | None]:
        """The latest state if it is newer than ``after`` (waiting up to ``timeout_s``), else ``None``."""
        with self._changed:
            self._changed.wait_for(lambda: self.closed or self._state_seq > after, timeout_s)
            if self._state_seq > after and self._state is not None:
                return self._state_seq, self._state
            return after, None

    def next_frame(self, after: int, timeout_s: float) -> tuple[int, bytes | None]:
        """The latest frame if it is newer than ``after`` (waiting up to ``timeout_s``), else ``None``."""
        with self._changed:
            self._changed.wait_for(lambda: self.closed or self._frame_seq > after, timeout_s)
            if self._frame_seq > after and self._frame is not None:
                return self._frame_seq, self._frame
            return after, None

    def close(self) -> None:
        """Wakes every reader for good (the server is stopping)."""
        with self._changed:
            self.closed = True
            self._wake()


class FrameRenderer:
    """JPEG images of a cell from its ``overview`` camera, with one renderer kept for the cell's model.

    Args:
        cell: The cell to draw.
        width: Image width in pixels.
        height: Image height in pixels.
        quality: JPEG quality.
    """

    def __init__(self, cell: Cell, width: int = WIDTH, height: int = HEIGHT, quality: int = 80) -> None:
        self.cell = cell
        self.quality = quality
        self._renderer = mujoco.Renderer(cell.model, height, width)

    def rgb(self) -> np.ndarray[Any, np.dtype[np.uint8]]:
        """The current image as an RGB array."""
        self._renderer.update_scene(self.cell.data, camera="overview")
        flags = self._renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        return np.asarray(self._renderer.render(), dtype=np.uint8)

    def jpeg(self) -> bytes:
        """The current image as JPEG bytes."""
        buffer = io.BytesIO()
        Image.fromarray(self.rgb()).save(buffer, format="JPEG", quality=self.quality)
        return buffer.getvalue()

    def close(self) -> None:
        """Frees the renderer and its OpenGL context."""
        self._renderer.close()
