"""The physics cell: a MuJoCo world built from a scene, a mocap gripper, grasping by weld, and its live scene.

:class:`Cell` compiles the MJCF of :mod:`onedemo.sim.mjcf` and owns the simulation state. The gripper is a mocap
body: :meth:`Cell.move_gripper` drives its TCP along a straight Cartesian segment (positions on the line, the
orientation slerped) with a minimum-jerk time law, one target per physics step, so a held body is carried
smoothly. :meth:`Cell.close_gripper` looks for the object whose box contains the TCP (within a tolerance) and is
narrow enough along the finger axis; if there is one, the weld between the gripper and that body is switched on
with the current relative pose as its reference, so the grasp never makes the object jump. Opening switches the
weld off and the body falls under gravity onto whatever is below it. Objects are free bodies, so a badly placed
object slides off or topples.

The state maps back to onedemo's world model: :meth:`Cell.observation` gives an exact
:class:`onedemo.scene.model.Observation` (every object's geometric centre, the TCP, the gripper state),
:meth:`Cell.scene` a scene file's content, :meth:`Cell.network` the semantic network grounded from it with the
real update function. Everything is deterministic: no randomness is used, equal inputs give equal states.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from onedemo.errors import LogError
from onedemo.frozen import FrozenMap
from onedemo.geometry import FloatArray, Pose
from onedemo.scene.files import Scene
from onedemo.scene.model import OBJECT, SPOT, Header, Observation
from onedemo.scene.network import SemanticNetwork
from onedemo.scene.predicates import PredicateSet
from onedemo.scene.update import initial_network, update
from onedemo.sim.mjcf import GRIPPER_BODY, CellConfig, body_name, build_mjcf, finger_position, mjcf_assets

Observer = Callable[["Cell"], None]
"""Called after every physics step (recorders sample the cell through it)."""


class Cell:
    """A simulated tabletop cell.

    Args:
        header: The nodes of the scene.
        poses: The pose of every object and of the gripper; spots may take theirs from ``header.fixed_poses``.
        closed: Whether the gripper starts closed (it then grasps whatever its TCP is in).
        config: Physical parameters.
        source: Name of the scene, for error messages.

    Raises:
        LogError: An object, spot or the gripper has no pose.
    """

    def __init__(
        self,
        header: Header,
        poses: Mapping[str, Pose],
        closed: bool = False,
        config: CellConfig | None = None,
        source: str = "<cell>",
    ) -> None:
        self.header = header
        self.config = config or CellConfig()
        self.source = source
        all_poses = dict(header.fixed_poses)
        all_poses.update(poses)
        for node in header.nodes:
            if node.name not in all_poses:
                raise LogError(source, 0, f"expected a pose for {node.name!r} to build the cell, found none")
        xml = build_mjcf(header, all_poses, self.config)
        self.model = mujoco.MjModel.from_xml_string(xml, mjcf_assets(header, self.config))
        self.data = mujoco.MjData(self.model)
        self.observers: list[Observer] = []
        self._objects = [n for n in header.nodes if n.kind == OBJECT]
        self._spot_poses = {n.name: all_poses[n.name] for n in header.nodes if n.kind == SPOT}
        index = {n.name: i for i, n in enumerate(header.nodes)}
        self._body = {n.name: self.model.body(body_name(index[n.name], n.name)).id for n in self._objects}
        self._weld = {n.name: self.model.equality(f"hold_{body_name(index[n.name], n.name)}").id for n in self._objects}
        self._mocap = int(self.model.body_mocapid[self.model.body(GRIPPER_BODY).id])
        self._fingers = [self.model.geom(f"finger_{side}").id for side in ("left", "right")]
        self.held: str | None = None
        self.closed = False
        self._initial = (self.data.qpos.copy(), self.data.mocap_pos.copy(), self.data.mocap_quat.copy(), closed)
        self.reset()

    @classmethod
    def from_scene(cls, scene: Scene, config: CellConfig | None = None) -> Cell:
        """The cell of a scene file (or of a log's final state)."""
        return cls(scene.header, scene.observation.poses, scene.observation.gripper_closed, config, scene.source)

    # --- state ----------------------------------------------------------------------------------------

    def reset(self) -> None:
        """Back to the initial state (fast: no recompilation), then lets objects settle."""
        qpos, mocap_pos, mocap_quat, closed = self._initial
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = qpos
        self.data.mocap_pos[:] = mocap_pos
        self.data.mocap_quat[:] = mocap_quat
        self.data.eq_active[:] = 0
        self.held, self.closed = None, False
        self._set_fingers(self.config.max_opening_m)
        mujoco.mj_forward(self.model, self.data)
        if closed:
            self.close_gripper()
        self._run(self.config.settle_s)
        self.data.time = 0.0

    @property
    def t_s(self) -> float:
        """Simulated time since the start (or the last reset) in seconds."""
        return float(self.data.time)

    def gripper_pose(self) -> Pose:
        """The TCP pose (gripper2world)."""
        w, x, y, z = self.data.mocap_quat[self._mocap]
        return Pose.from_list([*self.data.mocap_pos[self._mocap], x, y, z, w])

    def object_pose(self, name: str) -> Pose:
        """The pose of an object's geometric centre."""
        body = self._body[name]
        w, x, y, z = self.data.xquat[body]
        return Pose.from_list([*self.data.xpos[body], x, y, z, w])

    def observation(self) -> Observation:
        """What a perfect camera sees now: every object, the gripper, and spots without a fixed pose."""
        poses = {node.name: self.object_pose(node.name) for node in self._objects}
        poses[self.header.gripper.name] = self.gripper_pose()
        poses.update({n: p for n, p in self._spot_poses.items() if n not in self.header.fixed_poses})
        return Observation(round(self.t_s, 6), FrozenMap(poses), self.closed)

    def scene(self, source: str = "<sim>") -> Scene:
        """The current state as a scene (write it with :func:`onedemo.scene.files.write_scene`)."""
        return Scene(source, self.header, self.observation())

    def network(
        self, previous: SemanticNetwork | None = None, predicates: PredicateSet | None = None
    ) -> SemanticNetwork:
        """The semantic network of the current state: h(previous, y) (hysteresis against ``previous``)."""
        start = previous if previous is not None else initial_network(self.header)
        return update(start, self.observation(), self.header, predicates)

    # --- acting ---------------------------------------------------------------------------------------

    def wait(self, seconds: float) -> None:
        """Runs the physics with the gripper standing still."""
        self._run(seconds)

    def move_gripper(self, target: Pose, speed_m_s: float = 0.25, min_duration_s: float = 0.1) -> None:
        """Moves the TCP along a straight line to ``target`` (minimum-jerk timing, mean speed ``speed_m_s``)."""
        start = self.gripper_pose()
        distance = start.distance_to(target)
        angle = start.angle_to(target)
        duration = max(distance / max(speed_m_s, 1e-6), angle / 1.5, min_duration_s)
        steps = max(1, int(np.ceil(duration / self.model.opt.timestep)))
        p0, p1 = np.asarray(start.position), np.asarray(target.position)
        slerp = Slerp([0.0, 1.0], Rotation.from_quat([start.quaternion, target.quaternion]))
        tau = np.arange(1, steps + 1) / steps
        s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        positions = (1 - s)[:, None] * p0 + s[:, None] * p1
        quats = slerp(s).as_quat()[:, [3, 0, 1, 2]]  # MuJoCo's order: w, x, y, z
        pos, quat = self.data.mocap_pos, self.data.mocap_quat
        for i in range(steps):
            pos[self._mocap] = positions[i]
            quat[self._mocap] = quats[i]
            self._step()

    def close_gripper(self) -> str | None:
        """Closes the fingers; grasps (welds) the object the TCP is in, if any, and returns its name."""
        self.closed = True
        if self.held is not None:
            return self.held
        found = self._graspable()
        if found is None:
            self._set_fingers(0.0)
            return None
        name, width = found
        mujoco.mj_forward(self.model, self.data)
        self._activate_weld(name)
        self.held = name
        self._set_fingers(width)
        return name

    def open_gripper(self) -> None:
        """Opens the fingers and releases the held object."""
        if self.held is not None:
            self.data.eq_active[self._weld[self.held]] = 0
        self.held, self.closed = None, False
        self._set_fingers(self.config.max_opening_m)

    def place_by_hand(self, name: str, pose: Pose) -> None:
        """Puts an object somewhere, as a person would between two steps (it is released first if held)."""
        if self.held == name:
            self.open_gripper()
        joint = self.model.body_jntadr[self._body[name]]
        adr, vadr = self.model.jnt_qposadr[joint], self.model.jnt_dofadr[joint]
        x, y, z, w = pose.quaternion
        self.data.qpos[adr : adr + 7] = [*pose.position, w, x, y, z]
        self.data.qvel[vadr : vadr + 6] = 0.0
        mujoco.mj_forward(self.model, self.data)

    # --- internals ------------------------------------------------------------------------------------

    def _run(self, seconds: float) -> None:
        steps = max(0, round(seconds / self.model.opt.timestep))
        if not self.observers and steps:
            mujoco.mj_step(self.model, self.data, nstep=steps)  # one call: no observer needs each step
            return
        for _ in range(steps):
            self._step()

    def _step(self) -> None:
        mujoco.mj_step(self.model, self.data)
        for observer in self.observers:
            observer(self)

    def _graspable(self) -> tuple[str, float] | None:
        """The object whose box holds the TCP (nearest centre first) and its width between the fingers."""
        tcp = self.gripper_pose()
        finger_axis = tcp.rotation()[:, 1]
        best: tuple[float, str, float] | None = None
        for node in self._objects:
            pose = self.object_pose(node.name)
            rotation = pose.rotation()
            p_in_object = rotation.T @ (np.asarray(tcp.position) - np.asarray(pose.position))
            half = np.asarray(node.size_m) / 2 + self.config.grasp_tolerance_m
            if np.any(np.abs(p_in_object) > half):
                continue
            width = float(np.abs(rotation.T @ finger_axis) @ np.asarray(node.size_m))
            if width > self.config.max_opening_m:
                continue
            distance = float(np.linalg.norm(p_in_object))
            if best is None or distance < best[0]:
                best = (distance, node.name, width)
        return None if best is None else (best[1], best[2])

    def _activate_weld(self, name: str) -> None:
        body = self._body[name]
        gripper_id = self.model.body(GRIPPER_BODY).id
        relpose = _relative(
            self.data.xpos[gripper_id], self.data.xquat[gripper_id], self.data.xpos[body], self.data.xquat[body]
        )
        weld = self._weld[name]
        self.model.eq_data[weld, 0:3] = 0.0
        self.model.eq_data[weld, 3:10] = relpose
        self.data.eq_active[weld] = 1

    def _set_fingers(self, opening_m: float) -> None:
        for geom, side in zip(self._fingers, ("left", "right"), strict=True):
            self.model.geom_pos[geom] = finger_position(side, opening_m)


def _relative(pos1: FloatArray, quat1: FloatArray, pos2: FloatArray, quat2: FloatArray) -> FloatArray:
    """Pose of frame 2 in frame 1 as MuJoCo's weld ``relpose``: position then quaternion wxyz."""
    inverse = np.zeros(4)
    mujoco.mju_negQuat(inverse, quat1)
    position = np.zeros(3)
    mujoco.mju_rotVecQuat(position, pos2 - pos1, inverse)
    quat = np.zeros(4)
    mujoco.mju_mulQuat(quat, inverse, quat2)
    return np.concatenate([position, quat])
