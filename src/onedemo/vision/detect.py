"""ArUco marker detection and object localisation in one image.

:class:`MarkerDetector` finds the markers of a :class:`~onedemo.vision.markers.MarkerMap` with OpenCV's
``cv2.aruco.ArucoDetector`` (sub-pixel corner refinement), then estimates each marker's pose from its four
corners with ``cv2.solvePnP`` and ``SOLVEPNP_IPPE_SQUARE`` (the planar-square solver: the marker's corners are
``(-L/2, L/2, 0)``, ``(L/2, L/2, 0)``, ``(L/2, -L/2, 0)``, ``(-L/2, -L/2, 0)`` in the marker frame). Unknown ids are
ignored. :func:`locate` turns marker poses into object poses in the world,
``object2world = camera2world @ marker2camera @ inverse(marker2object)``; when several markers of one object are
seen, one ``solvePnP`` over all their corners (no longer coplanar) refines the pose of the best-reprojected one.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from onedemo.geometry import FloatArray, Pose
from onedemo.vision.camera import Camera
from onedemo.vision.markers import MarkerMap


@dataclass(frozen=True)
class Detection:
    """One marker seen in one image.

    Attributes:
        marker_id: The marker's id.
        marker2camera: The marker's pose in the camera frame.
        reprojection_px: RMS distance between the detected corners and the corners reprojected from the pose.
        corners_px: The four detected corners, shape (4, 2).
    """

    marker_id: int
    marker2camera: Pose
    reprojection_px: float
    corners_px: FloatArray


@dataclass(frozen=True)
class Sighting:
    """An object located in the world from its markers (``marker_id``: the best-reprojected one)."""

    obj: str
    object2world: Pose
    marker_id: int
    reprojection_px: float


def marker_corners(length_m: float) -> FloatArray:
    """The four corners of a square marker of side ``length_m`` in its own frame, in ArUco's order."""
    h = length_m / 2.0
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]], dtype=np.float64)


def aruco_dictionary(name: str) -> cv2.aruco.Dictionary:
    """The OpenCV predefined dictionary called ``name`` (``DICT_4X4_50``, …)."""
    return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, name))


class MarkerDetector:
    """Detects the markers of a marker map and estimates their poses.

    Args:
        markers: The markers file contents: dictionary, ids and side lengths.
        camera: The intrinsics used by ``solvePnP``.
    """

    def __init__(self, markers: MarkerMap, camera: Camera) -> None:
        params = cv2.aruco.DetectorParameters()
        params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        self._detector = cv2.aruco.ArucoDetector(aruco_dictionary(markers.dictionary), params)
        self._lengths = {marker_id: marker.length_m for marker_id, marker in markers.markers.items()}
        self._camera = camera

    def detect(self, image: NDArray[np.uint8]) -> list[Detection]:
        """Detects the known markers in a BGR or grey image; sorted by id."""
        grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        corners, ids, _ = self._detector.detectMarkers(grey)
        if ids is None:
            return []
        out = []
        for quad, marker_id in zip(corners, ids.ravel(), strict=True):
            length = self._lengths.get(int(marker_id))
            if length is not None:
                out.append(self._pose(int(marker_id), np.asarray(quad, dtype=np.float64).reshape(4, 2), length))
        return sorted(out, key=lambda d: d.marker_id)

    def _pose(self, marker_id: int, quad: FloatArray, length_m: float) -> Detection:
        points = marker_corners(length_m)
        camera = self._camera
        _, rvec, tvec = cv2.solvePnP(points, quad, camera.k, camera.dist, flags=cv2.SOLVEPNP_IPPE_SQUARE)
        pose, error = _pose_and_error(points, quad, np.asarray(rvec, float), np.asarray(tvec, float), camera)
        return Detection(marker_id, pose, error, quad)


def locate(
    detections: list[Detection], markers: MarkerMap, camera2world: Pose, camera: Camera | None = None
) -> dict[str, Sighting]:
    """Object poses in the world from the detected markers, one per object.

    With one marker of an object in view, its pose gives the object's. With several and a ``camera``, one
    ``solvePnP`` over all their corners (in the object frame, started from the best-reprojected marker's pose)
    fits the object: the corners are no longer coplanar, which pins down the depth far better than one tag.
    """
    groups: dict[str, list[Detection]] = {}
    for detection in detections:
        groups.setdefault(markers.markers[detection.marker_id].obj, []).append(detection)
    found: dict[str, Sighting] = {}
    for obj, group in groups.items():
        best = min(group, key=lambda d: d.reprojection_px)
        object2camera = best.marker2camera @ markers.markers[best.marker_id].marker2object.inverse()
        error = best.reprojection_px
        if camera is not None and len(group) > 1:
            object2camera, error = _fit_object(group, markers, object2camera, camera)
        found[obj] = Sighting(obj, camera2world @ object2camera, best.marker_id, error)
    return found


def _fit_object(group: list[Detection], markers: MarkerMap, guess: Pose, camera: Camera) -> tuple[Pose, float]:
    points, pixels = [], []
    for detection in group:
        marker = markers.markers[detection.marker_id]
        m = marker.marker2object.matrix()
        points.append(marker_corners(marker.length_m) @ m[:3, :3].T + m[:3, 3])
        pixels.append(detection.corners_px)
    obj, pix = np.vstack(points), np.vstack(pixels)
    rvec0 = Rotation.from_quat(guess.quaternion).as_rotvec().reshape(3, 1)
    tvec0 = np.asarray(guess.position, dtype=float).reshape(3, 1)
    _, rvec, tvec = cv2.solvePnP(
        obj, pix, camera.k, camera.dist, rvec0, tvec0, useExtrinsicGuess=True, flags=cv2.SOLVEPNP_ITERATIVE
    )
    return _pose_and_error(obj, pix, np.asarray(rvec, float), np.asarray(tvec, float), camera)


def _pose_and_error(
    obj: FloatArray, pix: FloatArray, rvec: FloatArray, tvec: FloatArray, camera: Camera
) -> tuple[Pose, float]:
    projected, _ = cv2.projectPoints(obj, rvec, tvec, camera.k, camera.dist)
    error = float(np.sqrt(np.mean(np.sum((projected.reshape(-1, 2) - pix) ** 2, axis=1))))
    quat = Rotation.from_rotvec(np.asarray(rvec, dtype=float).ravel()).as_quat()
    return Pose.from_list([*np.asarray(tvec, dtype=float).ravel(), *quat]), error
