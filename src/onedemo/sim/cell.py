"""The physics cell: a MuJoCo world built from a scene, the M0609 arm with its gripper, and its live scene.

:class:`Cell` compiles the MJCF of :mod:`onedemo.sim.mjcf` and owns the simulation state. The arm starts at the
inverse kinematics of the scene's gripper pose (the solution nearest ``robot.home_deg``). :meth:`Cell.move_gripper`
is the controller's ``movel`` (:meth:`onedemo.sim.motion.ArmMotion.linear`: the TCP on a straight line, the
project's inverse kinematics every centimetre, the joints read off a spline through them at every control step) and
:meth:`Cell.move_joints` its ``movej``; the joint path is fed to the joint servos, its velocity as feed-forward,
linearly interpolated between control steps. A path that ends early (out of reach, a joint limit, a joint's
speed, a singularity) runs up to where it ends; then :class:`onedemo.robot.protocol.ProtectiveStop` is raised
and the arm stands there.

**Grasping is physics.** :meth:`Cell.close_gripper` switches the jaws' valve and lets them close: both jaws push
inwards with ``gripper.force_n`` until they meet a part (or close fully); a part is held only by the friction
of the pads squeezing it, so a part wider than the stroke is never held and a part that slips falls.
:attr:`Cell.held` is the object both pads touch. Opening pulls the jaws apart and the part drops.

**Contacts count.** At every control step (``control_every`` physics steps, 16 ms) while the arm is driven,
the contacts of the links, the palm, the jaws and the held part are read with their normal forces: a force
above ``limits.contact_force_n`` between two bodies, a link touching anything, or the jaws or the palm touching
the table or an object the current step does not handle (:meth:`Cell.set_handled`; ``None``: every object may
be touched) is a protective stop of kind ``contact`` naming both bodies. A contact set already found allowed
the step before only has its forces summed again. A stopped cell stops watching until it moves again.

The state maps back to onedemo's world model: :meth:`Cell.observation` gives an exact
:class:`onedemo.scene.model.Observation` (every object's geometric centre, the TCP site's pose, the valve's
state), :meth:`Cell.scene` a scene file's content, :meth:`Cell.network` the semantic network grounded from it
with the real update function. Everything is deterministic: no randomness is used, equal inputs give equal states.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping

import mujoco
import numpy as np

from onedemo.errors import LogError
from onedemo.frozen import FrozenMap
from onedemo.geometry import FloatArray, Pose
from onedemo.robot.protocol import ProtectiveStop, Stop
from onedemo.scene.files import Scene
from onedemo.scene.model import OBJECT, SPOT, Header, Observation
from onedemo.scene.network import SemanticNetwork
from onedemo.scene.predicates import PredicateSet
from onedemo.scene.update import initial_network, update
from onedemo.sim.arm import FINGER_JOINTS, JOINT_NAMES, LINK_NAMES, TCP_SITE
from onedemo.sim.mjcf import CellConfig, body_name, build_mjcf, mjcf_assets
from onedemo.sim.motion import ArmMotion, JointPath

Observer = Callable[["Cell"], None]
"""Called after every physics step (recorders sample the cell through it)."""

TABLE = "table"
ANGULAR_SPEED_RAD_S = 1.5
"""The TCP's rotation speed of a straight move (the orientation is slerped at most this fast)."""
JAW_CLOSING_S = 0.4
"""The longest a closing of the jaws is waited for (a full stroke takes about 0.2 s)."""
JAW_RESTING_M_S = 0.005
JAW_CHECK_EVERY = 5
_ARM, _PAD, _PALM, _OBJECT, _TABLE = 1, 2, 3, 4, 5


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
        self._xml = build_mjcf(header, all_poses, self.config)
        self.model = mujoco.MjModel.from_xml_string(self._xml, mjcf_assets(header, self.config))
        self.data = mujoco.MjData(self.model)
        self.observers: list[Observer] = []
        self._objects = [n for n in header.nodes if n.kind == OBJECT]
        self._spot_poses = {n.name: all_poses[n.name] for n in header.nodes if n.kind == SPOT}
        index = {n.name: i for i, n in enumerate(header.nodes)}
        self._body = {n.name: self.model.body(body_name(index[n.name], n.name)).id for n in self._objects}
        self.motion = ArmMotion(self.config.robot)
        self._qadr = np.array([self.model.jnt_qposadr[self.model.joint(name).id] for name in JOINT_NAMES])
        self._servos = np.array([self.model.actuator(f"servo{i}").id for i in range(1, 7)])
        self._servo_slice = slice(int(self._servos[0]), int(self._servos[0]) + 6)
        assert np.array_equal(self._servos, np.arange(self._servo_slice.start, self._servo_slice.stop))
        self._jaw_actuators = np.array([self.model.actuator(f"jaw_{side}").id for side in ("left", "right")])
        gain, bias = self.model.actuator_gainprm[self._servos, 0], self.model.actuator_biasprm[self._servos, 2]
        self._lead = -bias / gain  # the servo's kv / kp: a velocity feed-forward through the position target
        self._jaw_dofs = np.array([self.model.jnt_dofadr[self.model.joint(n).id] for n in FINGER_JOINTS])
        self._pads = [self.model.geom(f"pad_{side}").id for side in ("left", "right")]
        self._site = self.model.site(TCP_SITE).id
        self._label, self._geom_kind, self._object_of_geom = self._geom_tables()
        self._is_arm = (self._geom_kind >= _ARM) & (self._geom_kind <= _PALM)
        names = sorted(set(self._label))
        self._label_id = np.array([names.index(label) for label in self._label])
        self._allowed = np.ones(len(self._objects) + 1, dtype=bool)
        self._count = 0
        self._checked: tuple[bytes, np.ndarray] = (b"", np.zeros(0, dtype=int))
        """The contacts found allowed at the last check (their geoms' bytes) and the rows whose forces count."""
        self.handled: frozenset[str] | None = None
        self.watching = False
        self.stop: Stop | None = None
        self.closed = False
        gripper = all_poses[header.gripper.name]
        q, stop = self.motion.reach(gripper, self.motion.home)
        if stop is not None:
            raise LogError(source, 0, f"expected a gripper pose the M0609 can take, found one it cannot: {stop.words}")
        qpos = self.data.qpos.copy()
        qpos[self._qadr] = q
        self._q = q
        self._initial = (qpos, q.copy(), closed)
        self.reset()

    @classmethod
    def from_scene(cls, scene: Scene, config: CellConfig | None = None) -> Cell:
        """The cell of a scene file (or of a log's final state)."""
        return cls(scene.header, scene.observation.poses, scene.observation.gripper_closed, config, scene.source)

    # --- state ----------------------------------------------------------------------------------------

    def reset(self) -> None:
        """Back to the initial state (fast: no recompilation), then lets objects settle."""
        qpos, q, closed = self._initial
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = qpos
        self._q = q.copy()
        self.data.ctrl[self._servos] = q
        self.watching, self.stop = False, None
        self.set_handled(None)
        self.open_gripper()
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
        """The TCP pose (gripper2world): the pose of the ``tcp`` site."""
        return _pose(self.data.site_xpos[self._site], self.data.site_xmat[self._site])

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
        """Runs the physics with the arm standing still."""
        self._run(seconds)

    def move_gripper(self, target: Pose, speed_m_s: float = 0.25, min_duration_s: float = 0.1) -> None:
        """The controller's ``movel``: the TCP on a straight line to ``target`` (minimum jerk, mean ``speed_m_s``).

        Raises:
            ProtectiveStop: The line leaves the arm's reach, passes a joint limit or a singularity, needs a joint
                faster than its limit, or a contact stops it; the arm stands where it stopped.
        """
        start = self.motion.tcp(self._q)
        duration = max(
            start.distance_to(target) / max(speed_m_s, 1e-6),
            start.angle_to(target) / ANGULAR_SPEED_RAD_S,
            min_duration_s,
        )
        dt = self.model.opt.timestep * self.config.control_every
        self._follow(self.motion.linear(self._q, target, duration, dt))

    def move_joints(self, q_deg: tuple[float, ...], speed_deg_s: float = 30.0, acc_deg_s2: float = 60.0) -> None:
        """The controller's ``movej(posj(q_deg), vel=speed_deg_s, acc=acc_deg_s2)``: every joint to ``q_deg``.

        Raises:
            ProtectiveStop: A joint target beyond its limit (nothing moves) or a contact on the way.
        """
        dt = self.model.opt.timestep * self.config.control_every
        speed, acc = math.radians(speed_deg_s), math.radians(acc_deg_s2)
        self._follow(self.motion.joint(self._q, np.radians(q_deg), speed, acc, dt))

    @property
    def joints_deg(self) -> tuple[float, ...]:
        """The arm's joint position now, degrees (``posj`` order)."""
        return tuple(float(v) for v in np.degrees(self.data.qpos[self._qadr]))

    def close_gripper(self) -> str | None:
        """Switches the jaws' valve to close and lets them close (until they stop); returns the object they hold."""
        self.closed = True
        self._checked = (b"", self._checked[1])
        self.data.ctrl[self._jaw_actuators] = 1.0
        step = self.model.opt.timestep
        for _ in range(round(JAW_CLOSING_S / step / JAW_CHECK_EVERY)):
            self._run(JAW_CHECK_EVERY * step)
            if np.all(np.abs(self.data.qvel[self._jaw_dofs]) < JAW_RESTING_M_S):
                break
        return self.held

    def open_gripper(self) -> None:
        """Switches the jaws' valve to open: the pads let go and a held part falls."""
        self.closed = False
        self._checked = (b"", np.zeros(0, dtype=int))
        self.data.ctrl[self._jaw_actuators] = -1.0

    @property
    def held(self) -> str | None:
        """The object both pads touch now (``None`` when the gripper is open or holds nothing)."""
        n = self.data.ncon
        if not self.closed or n == 0:
            return None
        index = self._held_index(self.data.contact.geom[:n])
        return None if index < 0 else self._objects[index].name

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

    def mjcf(self) -> str:
        """The MJCF text of the cell at its initial scene, with an ``init`` keyframe: the objects and the arm's joints.

        ``mujoco.MjModel.from_xml_path`` loads it (the cell's tag textures aside: a cell with ArUco tags needs
        their files beside it); ``mujoco.mj_resetDataKeyframe(model, data, 0)`` puts the arm where the scene has it.
        """
        root = ET.fromstring(self._xml)
        qpos, q, _ = self._initial
        ctrl = np.zeros(self.model.nu)
        ctrl[self._servos] = q
        ctrl[self._jaw_actuators] = -1.0
        keyframe = ET.SubElement(root, "keyframe")
        ET.SubElement(
            keyframe,
            "key",
            name="init",
            qpos=" ".join(f"{v:.10g}" for v in qpos),
            ctrl=" ".join(f"{v:.10g}" for v in ctrl),
        )
        return ET.tostring(root, encoding="unicode")

    # --- internals ------------------------------------------------------------------------------------

    def _follow(self, path: JointPath) -> None:
        """Feeds a joint path to the servos (its velocity as feed-forward), then raises its stop if it has one."""
        self.watching, self.stop = True, None
        every = self.config.control_every
        if len(path.q):
            previous = np.vstack([self._q[None], path.q[:-1]])
            share = (np.arange(1, every + 1) / every)[None, :, None]
            targets = previous[:, None] + (path.q - previous)[:, None] * share + (self._lead * path.qdot)[:, None]
            if self.observers:
                servos = self.data.ctrl[self._servo_slice]
                for i, target in enumerate(targets.reshape(-1, 6)):
                    servos[:] = target
                    self._step()
                    if (i + 1) % every == 0:
                        self._q = path.q[i // every]
            else:
                self._drive(targets.reshape(-1, 6), path.q, every)
        self.data.ctrl[self._servo_slice] = self._q
        if path.stop is not None:
            self._halt(path.stop)

    def _drive(self, targets: np.ndarray, q: np.ndarray, every: int) -> None:
        """:meth:`_follow`'s loop without observers: ``_step`` written out, the same steps in the same order."""
        model, data, step = self.model, self.data, mujoco.mj_step
        servos = data.ctrl[self._servo_slice]
        count = self._count
        for i, target in enumerate(targets):
            servos[:] = target
            step(model, data)
            count += 1
            if count % every == 0:
                self._count = count
                if data.ncon:
                    self._contacts()
            if (i + 1) % every == 0:
                self._q = q[i // every]
        self._count = count

    def _halt(self, stop: Stop) -> None:
        """A protective stop: the servos hold where the arm is, the cell stops watching, the stop is raised."""
        self._q = self.data.qpos[self._qadr].copy()
        self.data.ctrl[self._servos] = self._q
        self.watching = False
        self.stop = stop
        raise ProtectiveStop(stop)

    def _run(self, seconds: float) -> None:
        steps = max(0, round(seconds / self.model.opt.timestep))
        if self.observers:
            for _ in range(steps):
                self._step()
            return
        if not self.watching:
            if steps:
                mujoco.mj_step(self.model, self.data, nstep=steps)  # one call: nothing needs each step
            return
        every = self.config.control_every
        while steps > 0:  # watched: one call up to each control step, where the contacts are checked
            chunk = min(steps, every - self._count % every)
            mujoco.mj_step(self.model, self.data, nstep=chunk)
            self._count += chunk
            steps -= chunk
            if self._count % every == 0 and self.data.ncon:
                self._contacts()

    def _step(self) -> None:
        mujoco.mj_step(self.model, self.data)
        self._count += 1
        if self.watching and self._count % self.config.control_every == 0 and self.data.ncon:
            self._contacts()
        for observer in self.observers:
            observer(self)

    def _held_index(self, geoms: np.ndarray) -> int:
        """The index of the object both pads touch in these contacts (the first by index), else -1."""
        owner = self._object_of_geom
        left, right = self._pads
        on_left = owner[np.concatenate([geoms[geoms[:, 0] == left, 1], geoms[geoms[:, 1] == left, 0]])]
        on_right = owner[np.concatenate([geoms[geoms[:, 0] == right, 1], geoms[geoms[:, 1] == right, 0]])]
        both = np.intersect1d(on_left[on_left >= 0], on_right[on_right >= 0])
        return int(both[0]) if both.size else -1

    def _contacts(self) -> None:
        """Checks the contacts of the arm, the jaws and the held part (see the module docstring)."""
        n = self.data.ncon
        geoms = self.data.contact.geom[:n]
        signature = geoms.tobytes()
        limit = self.config.robot.limits.contact_force_n
        if signature == self._checked[0]:  # the same contacts as a step ago, which were allowed: only forces
            address = self.data.contact.efc_address[:n][self._checked[1]]
            if np.abs(self.data.efc_force[address[address >= 0]]).sum() <= limit:
                return
        arm = self._is_arm[geoms]
        touching = arm.any(axis=1)
        if not touching.any():
            self._checked = (signature, np.zeros(0, dtype=int))
            return  # nothing touches the arm or the jaws, so nothing is held either
        held = self._held_index(geoms) if self.closed else -1
        owner = self._object_of_geom[geoms]
        relevant = touching | (owner == held).any(axis=1) if held >= 0 else touching
        rows = np.flatnonzero(relevant)
        pairs, arm_rows = geoms[rows], arm[rows]
        # the arm's side and the other side of every contact that involves the arm
        arm_side = np.where(arm_rows[:, 0], pairs[:, 0], pairs[:, 1])
        other = np.where(arm_rows[:, 0], pairs[:, 1], pairs[:, 0])
        mixed = arm_rows[:, 0] != arm_rows[:, 1]
        allowed = self._allowed.copy()
        if held >= 0:
            allowed[held] = True
        other_owner = self._object_of_geom[other]
        touchable = allowed[other_owner]  # index -1 (not an object) is the last entry, False
        bad = mixed & ((self._geom_kind[arm_side] == _ARM) | ~touchable)
        # the pads squeezing the held part is the grip itself, not a force on the arm from outside
        grip = mixed & (self._geom_kind[arm_side] == _PAD) & (other_owner == held) if held >= 0 else ~mixed & mixed
        address = self.data.contact.efc_address[:n][rows]
        normal = np.where((address >= 0) & ~grip, np.abs(self.data.efc_force[np.maximum(address, 0)]), 0.0)
        if bad.any():
            c = int(np.flatnonzero(bad)[0])
            pair = self._pair(int(arm_side[c]), int(other[c]))
            same = (self._label_id[arm_side] == self._label_id[arm_side[c]]) & (
                self._label_id[other] == self._label_id[other[c]]
            )
            force = float(normal[same].sum())
            words = f"{pair[0]} touched {pair[1]}, which the step does not handle"
            self._halt(Stop("contact", pair, force, words))
        self._checked = (signature, rows[~grip])
        if normal.sum() <= limit:
            return
        a = self._label_id[pairs[:, 0]]
        b = self._label_id[pairs[:, 1]]
        key = np.minimum(a, b) * len(self._label) + np.maximum(a, b)
        _, inverse = np.unique(key, return_inverse=True)
        totals = np.bincount(inverse, weights=normal)
        worst = int(np.argmax(totals))
        if totals[worst] > limit:
            first = int(np.flatnonzero(inverse == worst)[0])
            pair = self._pair(int(pairs[first, 0]), int(pairs[first, 1]))
            force = float(totals[worst])
            words = f"a contact force of {force:.0f} N between {pair[0]} and {pair[1]}, above the limit of {limit:g} N"
            self._halt(Stop("contact", pair, force, words))

    def _pair(self, g0: int, g1: int) -> tuple[str, str]:
        first, second = sorted((self._label[g0], self._label[g1]))
        return first, second

    def set_handled(self, objects: frozenset[str] | None) -> None:
        """The objects the jaws may touch from now on (``None``: every object), e.g. the current step's."""
        self.handled = objects
        self._checked = (b"", np.zeros(0, dtype=int))
        self._allowed = np.array([objects is None or n.name in objects for n in self._objects] + [False])

    def _geom_tables(self) -> tuple[list[str], np.ndarray, np.ndarray]:
        """Each geom's label (a node's name, a link, a jaw, ``table``), its kind and the index of its object."""
        model = self.model
        objects = {self._body[n.name]: i for i, n in enumerate(self._objects)}
        arm_bodies = {model.body(name).id: name for name in LINK_NAMES}
        labels, kinds, owner = [], np.zeros(model.ngeom, dtype=int), np.full(model.ngeom, -1)
        for g in range(model.ngeom):
            body = int(model.geom_bodyid[g])
            name = model.geom(g).name
            if body in objects:
                labels.append(self._objects[objects[body]].name)
                kinds[g], owner[g] = _OBJECT, objects[body]
            elif g in self._pads:
                labels.append(model.body(body).name)
                kinds[g] = _PAD
            elif name in ("palm", "tool_body"):
                labels.append("gripper")
                kinds[g] = _PALM
            elif body in arm_bodies:
                labels.append(arm_bodies[body])
                kinds[g] = _ARM
            else:
                labels.append(TABLE if name == TABLE else name or "world")
                kinds[g] = _TABLE if name == TABLE else 0
        return labels, kinds, owner


def _pose(position: FloatArray, rotation9: FloatArray) -> Pose:
    """A pose from a position and a row-major 3×3 rotation (MuJoCo's ``xmat``)."""
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation9, dtype=float))
    w, x, y, z = quat
    if w < 0:
        w, x, y, z = -w, -x, -y, -z
    return Pose.from_list([*position, x, y, z, w])
