"""The pendant's physics loop: the one thread that owns the cell, samples it and publishes what it sees.

**One physics thread.** Everything that touches the MuJoCo cell (jogs, moves, the gripper, resets, runs, and the
live image, whose OpenGL context belongs to the thread that made it) runs in the loop's own thread:
:meth:`PhysicsLoop.call` hands it a job and waits for the answer, so requests from several browser tabs are
served one after the other and never interleave inside the physics.

**Live sampling.** An observer of the cell runs after every physics step. Every ``1 / sample_hz`` of simulated
time it reads the exact observation, updates the semantic network with the update function and its hysteresis
(:func:`onedemo.scene.update.update`, against the previous sample) and hands the observation to the loop's
listener (the session records it and publishes the state document); at most ``max_fps`` times a second of
wall-clock time it also renders the image into the :class:`~onedemo.pendant.live.Hub`, on a schedule of
``1 / max_fps`` (so the jitter of the samples does not skip every other frame; a renderer that falls more than a
period behind starts the schedule afresh). With ``pace`` 1 the
thread sleeps so that simulated time follows the wall clock (a person sees the motion as it happens); 0 runs as
fast as it can. The cell is built with the session's robot cell (``--cell``: the arm's base, joint limits and
speeds, the TCP offset), so the arm the teacher guides is the one the programs are written for. **A real cell**
(:mod:`onedemo.pendant.watched`): a cell a camera watches stands in for the physics cell; the thread then looks
at it whenever no job waits.
"""

from __future__ import annotations

import concurrent.futures
import queue
import threading
import time
from collections.abc import Callable
from typing import Any, TypeVar

from onedemo.pendant.live import FrameRenderer, Hub
from onedemo.pendant.watched import WatchedCell
from onedemo.scene.files import Scene
from onedemo.scene.model import Observation
from onedemo.scene.network import SemanticNetwork
from onedemo.scene.predicates import PredicateSet
from onedemo.scene.update import initial_network, update
from onedemo.sim.cell import Cell
from onedemo.sim.mjcf import CellConfig

_T = TypeVar("_T")
Listener = Callable[[Observation], None]


class PhysicsLoop:
    """The cell, its thread, its network and its live image (see the module's description).

    Args:
        hub: Where the live images go.
        predicates: The relations the network is grounded with.
        sample_hz: Rate of the network updates (simulated time).
        max_fps: Most images rendered per wall-clock second.
        pace: Wall-clock seconds per simulated second.
        render: Whether to render images at all.
        watched: A real cell seen by a camera instead of the physics cell.
        config: The physics cell's parameters and robot (the default cell's when ``None``).
    """

    def __init__(
        self,
        hub: Hub,
        predicates: PredicateSet,
        sample_hz: float,
        max_fps: float,
        pace: float,
        render: bool,
        watched: WatchedCell | None = None,
        config: CellConfig | None = None,
    ) -> None:
        self.hub = hub
        self.config = config
        self.predicates = predicates
        self.sample_hz, self.max_fps, self.pace, self.render = sample_hz, max_fps, pace, render
        self.watched = watched
        self.listener: Listener = lambda _: None
        self.render_note: str | None = None
        self._renderer: FrameRenderer | None = None
        self._loaded = False
        self._jobs: queue.Queue[tuple[Callable[[], Any], concurrent.futures.Future[Any]] | None] = queue.Queue()
        self._thread = threading.Thread(target=self._serve, name="pendant-physics", daemon=True)
        self._thread.start()

    @property
    def renders(self) -> bool:
        """Whether there is a live image (rendered, or the camera's)."""
        return self._renderer is not None or self.watched is not None

    def call(self, job: Callable[[], _T]) -> _T:
        """Runs ``job`` in the physics thread and returns its result (or raises its exception)."""
        if threading.current_thread() is self._thread:
            return job()
        future: concurrent.futures.Future[_T] = concurrent.futures.Future()
        self._jobs.put((job, future))
        return future.result()

    def close(self) -> None:
        """Stops the physics thread and wakes every stream."""
        if self._thread.is_alive():
            self._jobs.put(None)
            self._thread.join(timeout=10)
        self.hub.close()

    def _serve(self) -> None:
        while True:
            try:  # a watched cell is looked at whenever no request waits
                item = self._jobs.get(timeout=None if self.watched is None else 1.0 / self.sample_hz)
            except queue.Empty:
                if self._loaded:
                    self._look()
                continue
            if item is None:
                self._free()
                return
            job, future = item
            try:
                future.set_result(job())
            except BaseException as err:  # handed to the waiting request, which answers with it
                future.set_exception(err)

    def _free(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
        if self.watched is not None:
            self.watched.close()

    def load(self, scene: Scene) -> None:
        """Builds the cell of ``scene`` (physics thread); the network starts afresh, the first image at once."""
        self.cell: Cell | WatchedCell = (
            self.watched if self.watched is not None else Cell.from_scene(scene, self.config)
        )
        self.header = self.cell.header
        self.network: SemanticNetwork = initial_network(self.header)
        self._next_sample_s = 0.0
        self._next_render = 0.0
        self.restart_clock()
        if isinstance(self.cell, Cell):
            self.cell.observers.append(self._observe)
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self.render and isinstance(self.cell, Cell):
            try:
                self._renderer = FrameRenderer(self.cell)
            except Exception as err:  # the GL backends raise assorted types: the page then shows the top view only
                self.render_note = f"no live image: offscreen rendering failed ({err})"
        self.sample(force_render=True)
        self._loaded = True

    def _look(self) -> None:
        """One image of the watched cell: the live view, the network, the recorded frame."""
        assert self.watched is not None
        try:
            jpeg = self.watched.tick()
        except Exception as err:  # a camera that fails for a moment (a dropped frame): say so, look again
            self.render_note = f"the camera failed: {type(err).__name__}: {err}"
            return
        if jpeg is not None:
            self.hub.publish_frame(jpeg)
            self.sample()

    def _observe(self, cell: Cell) -> None:
        if cell.t_s + 1e-9 < self._next_sample_s:
            return
        self.sample()
        if self.pace > 0:
            wall0, sim0 = self._anchor
            delay = wall0 + (cell.t_s - sim0) * self.pace - time.perf_counter()
            if delay > 0:
                time.sleep(delay)

    def sample(self, force_render: bool = False) -> Observation:
        """Updates the network from the cell, maybe renders an image, and hands the observation on."""
        self._next_sample_s = self.cell.t_s + 1.0 / self.sample_hz
        observation = self.cell.observation()
        self.network = update(self.network, observation, self.header, self.predicates)
        now = time.perf_counter()
        if self._renderer is not None and (force_render or now >= self._next_render):
            period = 1.0 / self.max_fps  # on a schedule, so samples' jitter does not skip every other frame
            behind = now - self._next_render >= period
            self._next_render = now + period if behind else self._next_render + period
            self.hub.publish_frame(self._renderer.jpeg())
        self.listener(observation)
        return observation

    def restart_clock(self) -> None:
        """Simulated time follows the wall clock from now (before a motion, after a pause)."""
        self._anchor = (time.perf_counter(), self.cell.t_s)

    def settle(self, seconds: float) -> None:
        """Simulates ``seconds`` more and samples with an image."""
        self.cell.wait(seconds)
        self.sample(force_render=True)

    def facts(self) -> list[list[str]]:
        """The network's facts, sorted, as ``[label, node…]``."""
        return [[f.label, *f.nodes] for f in sorted(self.network.facts, key=lambda f: (f.label, f.nodes))]
