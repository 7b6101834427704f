"""The real-camera path of the pendant: the cell as a calibrated camera sees its ArUco-tagged objects, live.

With ``onedemo teach --camera camera.yaml --markers markers.yaml --device N`` there is no simulated gripper: a
person guides the real robot (or moves the objects) and the page watches, shows what the robot sees, and gives
the three buttons. :class:`WatchedCell` stands where the physics cell stands in a
:class:`~onedemo.pendant.session.Session`: the session's thread calls :meth:`WatchedCell.tick` whenever it has no
request to serve. Each tick reads one image from a :class:`FrameSource`, detects the tags
(:class:`onedemo.vision.detect.MarkerDetector`), keeps those seen within :data:`MAX_VIEW_DEG` of head-on
(:func:`onedemo.sim.aruco_recorder.facing_camera`, the rule of the simulated camera's recordings), and locates
each tagged object in the world through the markers' offsets and the camera's extrinsics
(:func:`onedemo.vision.detect.locate`). The gripper is located by its tags too, unless the robot reports its TCP
(``tcp``), which then is the gripper's pose, as in the paper's set-up.

The observation of a tick holds what that image shows only, so, as in a log, an object out of view keeps its
last pose in the network. The gripper button sets the gripper state the frames carry (a camera cannot see it);
start, waypoint and stop write the events as in simulation, and stop learns the segment from the recorded
detections. Moving the gripper from the page is refused: the camera shows the cell as it is.

:class:`DeviceSource` reads a camera device with OpenCV; tests use a simulated camera instead.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Protocol

import cv2
import numpy as np
from numpy.typing import NDArray

from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.pendant.refused import PendantError
from onedemo.scene.files import Scene
from onedemo.scene.model import Observation
from onedemo.sim.aruco_recorder import MAX_VIEW_DEG, facing_camera
from onedemo.vision.camera import Camera
from onedemo.vision.detect import MarkerDetector, locate
from onedemo.vision.markers import MarkerMap
from onedemo.vision.record import camera2world_of
from onedemo.vision.source import open_device

Image = NDArray[np.uint8]


class FrameSource(Protocol):
    """Where the images come from: a camera device, or a simulated camera in tests."""

    def read(self) -> Image | None:
        """The next image (grey, BGR or RGB), or ``None`` when there is none yet."""

    def close(self) -> None:
        """Frees the device."""


class DeviceSource:
    """A camera device read with OpenCV.

    Args:
        device: The device's index.

    Raises:
        VisionError: The device cannot be opened.
    """

    def __init__(self, device: int) -> None:
        self.capture = open_device(device)

    def read(self) -> Image | None:
        """The next image, or ``None`` when the device gave none."""
        ok, image = self.capture.read()
        return np.asarray(image, dtype=np.uint8) if ok else None

    def close(self) -> None:
        """Releases the device."""
        self.capture.release()


class WatchedCell:
    """The cell as the camera sees it, in the role of the physics cell (see the module's description).

    Args:
        camera: The calibrated camera (with its extrinsics).
        markers: The tags and the cell's nodes.
        source: Where the images come from.
        clock: Wall-clock seconds (``time.monotonic``), for the frames' ``t``.
        tcp: The robot's own TCP pose, read with each image, when the robot reports it (as in the paper's set-up,
            where the arm guided by hand knows its TCP); the gripper's tags locate it otherwise.

    Raises:
        VisionError: The camera has no extrinsics.
    """

    def __init__(
        self,
        camera: Camera,
        markers: MarkerMap,
        source: FrameSource,
        clock: Callable[[], float] = time.monotonic,
        tcp: Callable[[], Pose] | None = None,
    ) -> None:
        self.camera = camera
        self.markers = markers
        self.header = markers.header
        self.source = source
        self.clock = clock
        self.tcp = tcp
        self.closed = False
        self.held: str | None = None
        self._camera2world = camera2world_of(camera, "--camera")
        self._detector = MarkerDetector(markers, camera)
        self._t0 = clock()
        self._known: dict[str, Pose] = {}
        self._seen: dict[str, Pose] = {}
        self.frames = 0

    @property
    def t_s(self) -> float:
        """Seconds since the camera started watching."""
        return self.clock() - self._t0

    def tick(self) -> bytes | None:
        """Reads and locates one image; its JPEG for the live view, or ``None`` when there was no image."""
        image = self.source.read()
        if image is None:
            return None
        grey = image if image.ndim == 2 else np.asarray(cv2.cvtColor(image, cv2.COLOR_BGR2GRAY), dtype=np.uint8)
        detections = facing_camera(self._detector.detect(grey), MAX_VIEW_DEG)
        found = locate(detections, self.markers, self._camera2world, self.camera)
        self._seen = {name: sighting.object2world for name, sighting in sorted(found.items())}
        if self.tcp is not None:
            self._seen[self.header.gripper.name] = self.tcp()
        self._known.update(self._seen)
        self.frames += 1
        ok, jpeg = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 80])
        return bytes(jpeg) if ok else None

    def observation(self) -> Observation:
        """The objects seen in the latest image (an object out of view keeps its last pose in the network)."""
        return Observation(round(self.t_s, 6), FrozenMap(self._seen), self.closed)

    def scene(self, source: str = "<camera>") -> Scene:
        """Every object at its last seen pose (the spots at their fixed poses), as a scene."""
        return Scene(source, self.header, Observation(round(self.t_s, 6), FrozenMap(dict(self._known)), self.closed))

    def gripper_pose(self) -> Pose:
        """The gripper's last seen pose (the origin until its tag has been seen)."""
        return self._known.get(self.header.gripper.name, Pose((0.0, 0.0, 0.0)))

    def object_pose(self, name: str) -> Pose:
        """An object's last seen pose.

        Raises:
            PendantError: The object has not been seen yet.
        """
        if name in self._known:
            return self._known[name]
        if name in self.header.fixed_poses:
            return self.header.fixed_poses[name]
        raise PendantError(f"expected {name!r} seen by the camera, found it not seen yet", 409)

    def close_gripper(self) -> None:
        """The gripper button: the frames say closed from now on."""
        self.closed = True

    def open_gripper(self) -> None:
        """The gripper button: the frames say open from now on."""
        self.closed = False

    def wait(self, seconds: float) -> None:
        """Nothing to simulate: the cell moves by itself."""

    def move_gripper(self, target: Pose, speed_m_s: float = 0.25) -> None:
        """Refused: the camera watches a real cell, whose gripper a person guides."""
        raise PendantError("expected a simulated gripper to move, found a real cell watched by a camera", 409)

    def close(self) -> None:
        """Frees the image source."""
        self.source.close()
