"""The cell's fixed ArUco camera: where it stands, its calibration as ``camera.yaml``, and a reusable renderer.

The camera (:class:`~onedemo.sim.aruco.ArucoConfig`, added to the MJCF by :func:`onedemo.sim.aruco.add_camera`)
stands ``distance_m`` from a point ``target_height_m`` above the table's centre, ``elevation_deg`` above the
horizontal, in the direction ``azimuth_deg`` (``0``: on the ``+x`` side, facing the robot across the table), and
looks at that point with the image's x axis horizontal.

Its calibration is exact, derived from the model rather than estimated: MuJoCo renders a pinhole image whose
vertical field of view is the camera's ``fovy``, with square pixels and the optical axis through the image's
centre, so ``fy = fx = (height / 2) / tan(fovy / 2)`` and, in OpenCV's convention of integer coordinates at pixel
centres, ``cx = (width - 1) / 2`` and ``cy = (height - 1) / 2``; there is no distortion. A MuJoCo camera looks down
its ``-z`` axis with ``y`` up, so OpenCV's camera frame (``z`` forward, ``y`` down) is MuJoCo's turned by 180° about
``x``: ``camera2world = [cam_xmat · diag(1, -1, -1) | cam_xpos]``. :func:`camera_of` returns it as a
:class:`~onedemo.vision.camera.Camera`, which :func:`onedemo.vision.camera.write_camera` writes as ``camera.yaml``.
"""

from __future__ import annotations

from types import TracebackType

import cv2
import mujoco
import numpy as np
from numpy.typing import NDArray

from onedemo.geometry import FloatArray, Pose
from onedemo.sim.aruco import ArucoConfig
from onedemo.sim.cell import Cell
from onedemo.sim.render import RenderError
from onedemo.vision.camera import Camera

_FLAGS = mujoco.mjtRndFlag


def intrinsics(width: int, height: int, fovy_deg: float) -> FloatArray:
    """``K`` of a MuJoCo camera of vertical field of view ``fovy_deg`` rendering ``width × height`` images."""
    f = (height / 2.0) / np.tan(np.radians(fovy_deg) / 2.0)
    return np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])


def camera_of(cell: Cell) -> Camera:
    """The exact calibration of the cell's ArUco camera (write it with :func:`onedemo.vision.camera.write_camera`).

    Raises:
        ValueError: The cell was built without :attr:`~onedemo.sim.mjcf.CellConfig.aruco`.
    """
    config = aruco_of(cell)
    camera_id = cell.model.camera(config.camera).id
    fovy = float(cell.model.cam_fovy[camera_id])
    rotation = cell.data.cam_xmat[camera_id].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = rotation, cell.data.cam_xpos[camera_id]
    k = intrinsics(config.width, config.height, fovy)
    return Camera.from_arrays((config.width, config.height), k, np.zeros(5), Pose.from_matrix(m))


class CameraRenderer:
    """Renders grey images of the cell from its ArUco camera, reusing one OpenGL context (close it when done).

    Args:
        cell: A cell built with :attr:`~onedemo.sim.mjcf.CellConfig.aruco`.

    Raises:
        RenderError: No offscreen OpenGL context could be made.
    """

    def __init__(self, cell: Cell) -> None:
        self._config = aruco_of(cell)
        try:
            self._renderer = mujoco.Renderer(cell.model, self._config.height, self._config.width)
        except Exception as err:  # the GL backends raise assorted types
            raise RenderError(f"offscreen rendering failed: {err}") from err
        flags = self._renderer.scene.flags
        for flag in (_FLAGS.mjRND_SHADOW, _FLAGS.mjRND_REFLECTION, _FLAGS.mjRND_SKYBOX):
            flags[flag] = False

    def rgb(self, cell: Cell) -> NDArray[np.uint8]:
        """The current view as an RGB array of ``height × width × 3``."""
        self._renderer.update_scene(cell.data, camera=self._config.camera)
        return np.asarray(self._renderer.render(), dtype=np.uint8)

    def grey(self, cell: Cell) -> NDArray[np.uint8]:
        """The current view as a grey image (what the detector reads)."""
        return np.asarray(cv2.cvtColor(self.rgb(cell), cv2.COLOR_RGB2GRAY), dtype=np.uint8)

    def close(self) -> None:
        """Frees the OpenGL context."""
        self._renderer.close()

    def __enter__(self) -> CameraRenderer:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, value: BaseException | None, traceback: TracebackType | None
    ) -> None:
        self.close()


def aruco_of(cell: Cell) -> ArucoConfig:
    """The cell's tags and camera.

    Raises:
        ValueError: The cell was built without :attr:`~onedemo.sim.mjcf.CellConfig.aruco`.
    """
    if cell.config.aruco is None:
        raise ValueError("expected a cell built with CellConfig(aruco=ArucoConfig()), got one without tags")
    return cell.config.aruco
