"""One teaching session: the physics loop, the recorder and the learner over one cell and one library.

A :class:`Session` composes three parts and answers the API with them:

- the **physics loop** (:class:`onedemo.pendant.physics.PhysicsLoop`): the one thread that owns the cell, samples
  it and renders the live image; every request that touches the cell is a job run there;
- the **recorder** (:class:`onedemo.pendant.recording.Recorder`): the demonstration framed by start, waypoint and
  stop, fed with every sampled frame, and the step the page's strip lights next;
- the **learner** (:class:`onedemo.pendant.learner.Learner`): a stopped segment written as a log and learned into
  the library as ``onedemo learn`` would, outside the physics thread, so the live view goes on meanwhile.

After every sample the session publishes the state document (with the wall-clock time of the sample, so the
page can measure how long a pose takes to reach its drawing) to the :class:`onedemo.pendant.live.Hub`.

**Guiding** (:mod:`onedemo.pendant.motion`): jogs and moves are the arm's straight ``movel`` lines in physics,
carrying what it holds, checked against the workspace first; a protective stop on the way (out of reach, a joint
limit, a contact) leaves the arm where it stopped and refuses the request with the controller's sentence. **The
drag** (:mod:`onedemo.pendant.arm`) takes the TCP towards a point as far as the arm can go and says what stopped
it. Every state carries the arm's joints and its points (forward kinematics) for the page's drawing.

**Plans and runs** (:mod:`onedemo.pendant.tasks`):
plan from the cell's current scene; run the plan's program on the live cell with every check, planning the same
goal again first when the cell has changed since. Plans and runs are one at a time per session (a lock): they
share the plan folder, and the validator and the program check are not made for several threads.
"""

from __future__ import annotations

import re
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from onedemo.app.plan import CellFile
from onedemo.demo.log_codec import EventKind, Record
from onedemo.geometry import Pose
from onedemo.pendant.arm import POINTS, arm_points, plan_drag
from onedemo.pendant.documents import ArmInfo, DragDoc, InfoDoc, LiveDoc, StateDoc
from onedemo.pendant.editing import LibraryEditor
from onedemo.pendant.learner import Learner
from onedemo.pendant.live import Hub
from onedemo.pendant.motion import above_target, check_reach, jog_target
from onedemo.pendant.physics import PhysicsLoop
from onedemo.pendant.recording import LOGS_DIR, Recorder, next_log
from onedemo.pendant.refused import PendantError
from onedemo.pendant.scenes import same_state
from onedemo.pendant.tasks import PlannedTask, plan_doc, plan_goal, run_plan
from onedemo.pendant.watched import WatchedCell
from onedemo.planning.options import PlanOptions
from onedemo.robot.kinematics import REACH_M
from onedemo.robot.protocol import ProtectiveStop
from onedemo.scene.files import Scene
from onedemo.scene.model import Observation
from onedemo.scene.predicates import default_predicates
from onedemo.sim.arm import JOINT_NAMES
from onedemo.sim.cell import Cell
from onedemo.sim.mjcf import CellConfig as SimConfig
from onedemo.view.network import layout

PLAN_DIR = "plan"
MAX_NAME = 255
"""The longest download name (a file name of the library or the plan folder)."""


@dataclass(frozen=True)
class Settings:
    """How a session runs.

    Attributes:
        library: The skill library folder (created when missing).
        out: The plan folder (``LIB/plan`` when ``None``).
        cell: The robot cell the programs are written for (``--cell``), or ``None`` for the built-in one.
        pace: Wall-clock seconds per simulated second: 1 is real time, 0 as fast as the physics runs.
        sample_hz: Rate of the network updates, the state stream and the recorded frames (simulated time).
        max_fps: Most images rendered per wall-clock second.
        render: Whether to render images at all.
        speed_m_s: Mean TCP speed of a jog or move.
        settle_s: Physics time after a motion or gripper change before the state is answered.
        planner: The planner's name.
        timeout_s: The planner's time limit.
    """

    library: Path
    out: Path | None = None
    cell: CellFile | None = None
    pace: float = 1.0
    sample_hz: float = 30.0
    max_fps: float = 30.0
    render: bool = True
    speed_m_s: float = 0.2
    settle_s: float = 0.15
    planner: str = "fast-downward"
    timeout_s: float = 60.0

    @property
    def planning(self) -> PlanOptions:
        """How the session plans: :attr:`planner` within :attr:`timeout_s`, a shortest plan when found in time."""
        return PlanOptions(self.planner, timeout_s=self.timeout_s)


class Session:
    """A teaching session over one cell and one library (see the module's description).

    Args:
        scene: The cell's starting scene.
        settings: How the session runs.
        hub: Where the live state and images go.
        watched: A real cell seen by a camera instead of the physics cell (``scene`` is then its empty start).
    """

    def __init__(
        self, scene: Scene, settings: Settings, hub: Hub | None = None, watched: WatchedCell | None = None
    ) -> None:
        self.settings = settings
        self.library = settings.library
        self.out = settings.out or settings.library / PLAN_DIR
        self.hub = hub or Hub()
        self.initial = scene
        self.watched = watched
        self.recorder = Recorder()
        editor = LibraryEditor(self.library, {}, settings.cell.config if settings.cell else None)
        self.learner = Learner(editor)
        self.words = default_predicates(close_to=True).words() | self.learner.predicates.words()
        editor.words = self.words
        self.editor = editor
        self._plan: PlannedTask | None = None
        self._planning = threading.Lock()
        s = settings
        config = SimConfig(robot=s.cell.config) if s.cell is not None else None  # the arm of --cell
        self.physics = PhysicsLoop(
            self.hub, self.learner.predicates, s.sample_hz, s.max_fps, s.pace, s.render, watched, config
        )
        self.physics.listener = self._sampled
        self.physics.call(lambda: self.physics.load(scene))

    @property
    def cell(self) -> Cell | WatchedCell:
        """The cell (physics thread only)."""
        return self.physics.cell

    @property
    def render_note(self) -> str | None:
        """Why there is no live image, if there is none."""
        return self.physics.render_note

    def close(self) -> None:
        """Stops the physics thread and wakes every stream."""
        self.physics.close()

    def _sampled(self, observation: Observation) -> None:
        """After each sample (physics thread): the frame recorded, the state published."""
        self.recorder.frame(observation)
        self.hub.publish_state(self._live_doc(observation))

    # --- state documents ------------------------------------------------------------------------------

    def _state_doc(self, observation: Observation | None = None) -> StateDoc:
        cell = self.physics.cell
        seen = observation if observation is not None else cell.observation()
        poses = {n: p.to_list() for n, p in seen.poses.items()}
        poses.update({n: p.to_list() for n, p in self.physics.header.fixed_poses.items()})
        segment = self.recorder.segment
        joints = cell.joints_deg if isinstance(cell, Cell) else None
        return {
            "t_s": round(cell.t_s, 6),
            "gripper_closed": cell.closed,
            "gripper_pose": cell.gripper_pose().to_list(),
            "poses": {n: [round(v, 6) for v in p] for n, p in sorted(poses.items())},
            "facts": self.physics.facts(),
            "recording": segment is not None,
            "waypoints": len(segment.waypoints) if segment is not None else 0,
            "held": cell.held,
            "next": self.recorder.next_step(self.learner.skills, self._planned()),
            "skills": self.learner.skills,
            "seq": self.hub.latest_state()[0],
            "joints_deg": [round(v, 3) for v in joints] if joints is not None else None,
            "arm": arm_points(cell.motion.kinematics, joints) if isinstance(cell, Cell) and joints is not None else [],
        }

    def _planned(self) -> bool:
        return self._plan is not None and self._plan.report.is_solved and not self._plan.ran

    def _live_doc(self, observation: Observation) -> dict[str, Any]:
        """The live stream's document (:class:`~onedemo.pendant.documents.LiveDoc`), as the hub takes it."""
        header = self.physics.header
        try:
            drawn = {n: [float(x), float(y)] for n, (x, y) in layout(self.physics.network).items()}
        except (KeyError, ValueError):  # a node not seen yet: no drawing this time
            drawn = {}
        doc: LiveDoc = {
            **self._state_doc(observation),
            "wall_ms": time.time() * 1000.0,
            "segment": self.recorder.segment.waypoints if self.recorder.segment is not None else [],
            "nodes": {n.name: {"kind": n.kind, "class": n.cls, "size": list(n.size_m)} for n in header.nodes},
            "layout": drawn,
        }
        return dict(doc)

    def _publish(self) -> None:
        """Publishes the state now (a change the physics did not make: a learned skill, a plan)."""
        self.physics.call(lambda: self.hub.publish_state(self._live_doc(self.physics.cell.observation())))

    def state(self) -> StateDoc:
        """``GET /api/state``: the state document of the pendant API."""
        return self.physics.call(self._state_doc)

    def scene(self) -> Scene:
        """The cell's current state as a scene."""
        return self.physics.call(lambda: self.physics.cell.scene("<teach pendant: current cell>"))

    def info(self) -> InfoDoc:
        """What the page needs once: the library, the plan folder, the nodes, the predicates, the arm."""
        header = self.physics.header
        return {
            "library": str(self.library),
            "plan_folder": str(self.out),
            "nodes": [{"name": n.name, "kind": n.kind, "class": n.cls, "size": list(n.size_m)} for n in header.nodes],
            "table_z": header.table_z,
            "predicates": {label: self.words.get(label, label) for label in sorted(self.words)},
            "render": self.physics.renders,
            "mode": "camera" if self.watched is not None else "simulation",
            "render_note": self.render_note,
            "arm": self.physics.call(self._arm_info),
        }

    def _arm_info(self) -> ArmInfo | None:
        cell = self.physics.cell
        if not isinstance(cell, Cell):
            return None
        arm = cell.config.robot.arm
        return {
            "joints": list(JOINT_NAMES),
            "limits_deg": list(arm.joint_limits_deg),
            "reach_m": REACH_M,
            "base": [round(v, 6) for v in arm.base.position],
            "points": list(POINTS),
        }

    # --- guiding the gripper --------------------------------------------------------------------------

    def set_scene(self, scene: Scene) -> StateDoc:
        """``POST /api/scene``: the cell reset to ``scene`` (refused while a segment is recorded)."""

        def job() -> StateDoc:
            if self.watched is not None:
                raise PendantError("expected a simulated cell to reset, found a real cell watched by a camera", 409)
            if self.recorder.recording:
                raise PendantError("expected no demonstration in progress, found one: press stop first", 409)
            if len({n.name for n in scene.header.nodes}) < 2:
                raise PendantError("scene: expected a gripper and at least one other node, found fewer", 422)
            self.physics.load(scene)  # a node without a pose is refused by the new cell (LogError), the old one goes on
            self._plan = None
            return self._state_doc()

        return self.physics.call(job)

    def jog(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0, dyaw: float = 0.0) -> StateDoc:
        """``POST /api/jog``: the gripper moved by a world offset and turned about the world z axis."""
        return self.physics.call(
            lambda: self._move(jog_target(self.physics.cell.gripper_pose(), dx, dy, dz, dyaw), "jog")
        )

    def move_to(self, pose: Pose) -> StateDoc:
        """``POST /api/move_to``: a straight-line move of the gripper to ``pose``."""
        return self.physics.call(lambda: self._move(pose, "move_to"))

    def move_above(self, node: str, x: float | None = None, y: float | None = None) -> StateDoc:
        """``POST /api/move_above``: the TCP above a node or a table point (:func:`.motion.above_target`)."""

        def job() -> StateDoc:
            cell = self.physics.cell
            target = above_target(self.physics.header, cell.gripper_pose(), cell.held, node, self._node_pose, x, y)
            return self._move(target, "move_above", long=True)

        return self.physics.call(job)

    def _node_pose(self, name: str) -> Pose:
        if self.watched is not None:  # an object the camera has not seen yet is a 409, not a missing key
            return self.watched.object_pose(name)
        if name in self.physics.header.fixed_poses:
            return self.physics.header.fixed_poses[name]
        return self.physics.cell.scene().observation.poses[name]

    def _move(self, target: Pose, what: str, long: bool = False) -> StateDoc:
        cell = self.physics.cell
        check_reach(self.physics.header, cell.gripper_pose(), target, what, long)
        stopped = self._movel(target)
        if stopped is not None:
            raise PendantError(f"{what}: the arm stopped on the way: {stopped}", 409)
        return self._state_doc()

    def _movel(self, target: Pose) -> str | None:
        """The arm's straight move to ``target`` in physics, recorded; the protective stop's words, if one ended it.

        A stop leaves the arm where it stopped and the session going: the next motion starts from there.
        """
        self.physics.restart_clock()
        stopped = None
        try:
            self.physics.cell.move_gripper(target, self.settings.speed_m_s)
        except ProtectiveStop as stop:
            stopped = stop.stop.words
        self.recorder.moved()
        self.physics.settle(self.settings.settle_s)
        return stopped

    def drag(self, x: float, y: float, z: float) -> DragDoc:
        """``POST /api/drag``: the TCP dragged towards ``(x, y, z)``, as far as the arm goes (:mod:`.arm`)."""

        def job() -> DragDoc:
            cell = self.physics.cell
            if not isinstance(cell, Cell):
                raise PendantError(
                    "drag: expected a simulated arm to drag, found a real cell watched by a camera: guide the robot "
                    "by hand",
                    409,
                )
            here = cell.gripper_pose()
            drag = plan_drag(cell.motion.kinematics, cell.joints_deg, here, (x, y, z), self.physics.header.table_z)
            stopped = self._movel(drag.target) if drag.target.distance_to(here) > 1e-4 else None
            message = drag.message if stopped is None else f"the arm stopped on the way: {stopped}"
            limit = drag.limit if stopped is None else None
            return {
                **self._state_doc(),
                "reached": drag.reached and stopped is None,
                "message": message,
                "limit": None
                if limit is None
                else {"kind": limit.kind, "joint": limit.joint, "value": round(limit.value, 3), "limit": limit.limit},
            }

        return self.physics.call(job)

    def gripper(self, closed: bool) -> StateDoc:
        """``POST /api/gripper``: closes (grasping what the TCP is in) or opens the gripper."""

        def job() -> StateDoc:
            cell = self.physics.cell
            self.physics.restart_clock()
            if closed != cell.closed:
                if closed:
                    cell.close_gripper()
                else:
                    cell.open_gripper()
                self.recorder.gripper(cell.gripper_pose())
            self.physics.settle(2 * self.settings.settle_s)  # a released object drops and settles
            return self._state_doc()

        return self.physics.call(job)

    # --- the three buttons ----------------------------------------------------------------------------

    def _press(self, kind: EventKind) -> None:
        self.physics.sample()
        self.recorder.press(kind, self.physics.cell.t_s)

    def waypoint(self) -> StateDoc:
        """``POST /api/waypoint``: records the gripper's pose and state as a waypoint of the segment."""

        def job() -> StateDoc:
            self.recorder.require("a waypoint")
            self._press("waypoint")
            self.recorder.waypoint(self.physics.cell.gripper_pose())
            self.physics.sample()
            return self._state_doc()

        return self.physics.call(job)

    def start(self) -> StateDoc:
        """``POST /api/segment/start``: begins a demonstration."""

        def job() -> StateDoc:
            self.recorder.start()
            self._press("start")
            self.physics.sample()
            return self._state_doc()

        return self.physics.call(job)

    def stop(self) -> dict[str, Any]:
        """``POST /api/segment/stop``: ends the demonstration, writes its log and learns it into the library."""

        def job() -> tuple[Path, list[Record]]:
            self.recorder.require("stop")
            self._press("stop")
            segment = self.recorder.stop()
            self.physics.sample()
            return next_log(self.library), segment.records

        log, records = self.physics.call(job)
        try:
            learned = self.learner.learn(log, self.physics.header, records)
        finally:
            self._publish()
        self.physics.predicates = self.learner.predicates
        return learned

    # --- the library ----------------------------------------------------------------------------------

    def library_doc(self) -> dict[str, Any]:
        """``GET /api/library``: every skill as a card and the domain."""
        return self.editor.library_doc()

    def rename(self, skill: str, name: str) -> dict[str, Any]:
        """``POST /api/skill/rename``: the library as saved."""
        return self.learner.edited(self.editor.rename(skill, name))

    def delete(self, skill: str) -> dict[str, Any]:
        """``POST /api/skill/delete``: the library as saved."""
        doc = self.learner.edited(self.editor.delete(skill))
        self._publish()
        return doc

    def strike(self, skill: str, precondition: str) -> dict[str, Any]:
        """``POST /api/skill/strike``: the library as saved."""
        return self.learner.edited(self.editor.strike(skill, precondition))

    # --- plans and runs -------------------------------------------------------------------------------

    def plan(self, goal_facts: str | None = None, goal: Scene | None = None) -> dict[str, Any]:
        """``POST /api/plan``: plans from the cell's current scene to the goal with the library's skills."""
        with self._planning:
            now = self.scene()
            init = Scene(str(self.out / "init.json"), now.header, now.observation)
            self._plan = self._plan_from(init, goal, goal_facts)
            doc = plan_doc(self._plan)
        self._publish()
        return doc

    def _plan_from(self, init: Scene, goal: Scene | None, goal_facts: str | None) -> PlannedTask:
        s = self.settings
        return plan_goal(self.library, self.out, init, goal, goal_facts, s.planning, s.cell)

    def run(self) -> dict[str, Any]:
        """``POST /api/run``: executes the last plan on the live cell from its current state, every step checked.

        When the cell has changed since the plan, the same goal is planned again from where it is now.
        """
        if self.watched is not None:
            raise PendantError(
                "expected a simulated cell to run the plan in, found a real cell watched by a camera: "
                "run program.drl or program.script on the robot",
                409,
            )
        with self._planning:
            doc = self._run_locked()
        self._publish()
        return doc

    def _run_locked(self) -> dict[str, Any]:
        plan = self._plan
        if plan is None:
            raise PendantError("expected a plan to run, found none: press plan first", 409)
        if not plan.report.is_solved:
            raise PendantError(f"expected a plan to run, found none: {plan.report.reason}", 409)
        now = self.scene()
        replanned = not same_state(now, plan.init)
        if replanned:
            init = Scene(str(self.out / "init.json"), now.header, now.observation)
            plan = self._plan = self._plan_from(init, plan.goal, plan.goal_facts)
            if not plan.report.is_solved:
                doc = plan_doc(plan)
                return {"goal_reached": False, "replanned": True, "status": doc["status"], "reason": doc["reason"],
                        "unmet": [], "steps": [], "final": None, "plan": doc}  # fmt: skip

        def job() -> dict[str, Any]:
            self.physics.restart_clock()
            assert isinstance(self.physics.cell, Cell)
            try:
                return run_plan(plan, self.physics.cell, self.library, self.learner.predicates, replanned)
            finally:
                plan.ran = True
                self.physics.sample(force_render=True)

        return self.physics.call(job)

    # --- files --------------------------------------------------------------------------------------

    def download(self, name: str) -> Path:
        """The file a download names: ``domain.pddl`` and ``logs/…`` of the library, or a plan folder file.

        Raises:
            PendantError: The name is too long, leaves the library or the plan folder, or the file does not exist.
        """
        shown = name if len(name) <= 80 else f"{name[:60]}… ({len(name)} characters)"
        if len(name) > MAX_NAME or not re.fullmatch(r"(logs/)?[A-Za-z0-9_.-]+", name) or ".." in name:
            raise PendantError(
                f"download: expected a file name of the library or the plan folder, found {shown!r}", 404
            )
        root = self.library if name == "domain.pddl" or name.startswith(f"{LOGS_DIR}/") else self.out
        try:
            path = (root / name).resolve()
            found = path.is_relative_to(root.resolve()) and path.is_file()
        except OSError:  # a name the file system refuses is no file of the library
            found = False
        if not found:
            raise PendantError(
                f"download: expected a file of the library or the plan folder, found none called {shown!r}", 404
            )
        return path
