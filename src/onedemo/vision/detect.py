"""ArUco marker detection and object localisation in one image.

:class:`MarkerDetector` finds the markers of a :class:`~onedemo.vision.markers.MarkerMap` with OpenCV's
``cv2.aruco.ArucoDetector`` (sub-pixel corner refinement), then estimates each marker's pose from its four
corners with ``cv2.solvePnP`` and ``SOLVEPNP_IPPE_SQUARE`` (the planar-square solver: the marker's corners are
``(-L/2, L/2, 0)``, ``(L/2, L/2, 0)``, ``(L/2, -L/2, 0)``, ``(-L/2, -L/2, 0)`` in the marker frame). Unknown ids are
ignored. :func:`locate` turns marker poses into object poses in the world,
``object2world = camera2world @ marker2camera @ inverse(marker2object)``; when several markers of one object are
seen, the one with the smallest reprojection error wins.
"""

from __future__ import annotations

from collections.abc import Mapping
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
    """An object located in the world from one of its markers."""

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
        self._k = camera.k
        self._dist = camera.dist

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
        _, rvec, tvec = cv2.solvePnP(points, quad, self._k, self._dist, flags=cv2.SOLVEPNP_IPPE_SQUARE)
        projected, _ = cv2.projectPoints(points, rvec, tvec, self._k, self._dist)
        error = float(np.sqrt(np.mean(np.sum((projected.reshape(4, 2) - quad) ** 2, axis=1))))
        quat = Rotation.from_rotvec(np.asarray(rvec, dtype=float).ravel()).as_quat()
        pose = Pose.from_list([*np.asarray(tvec, dtype=float).ravel(), *quat])
        return Detection(marker_id, pose, error, quad)


def locate(detections: list[Detection], markers: MarkerMap, camera2world: Pose) -> dict[str, Sighting]:
    """Object poses in the world from the detected markers, one per object (the best-reprojected marker)."""
    best: dict[str, Sighting] = {}
    for detection in detections:
        marker = markers.markers[detection.marker_id]
        current = best.get(marker.obj)
        if current is not None and current.reprojection_px <= detection.reprojection_px:
            continue
        object2world = camera2world @ detection.marker2camera @ marker.marker2object.inverse()
        best[marker.obj] = Sighting(marker.obj, object2world, detection.marker_id, detection.reprojection_px)
    return best


def lengths_by_id(markers: MarkerMap) -> Mapping[int, float]:
    """Marker id → side length in metres."""
    return {marker_id: marker.length_m for marker_id, marker in markers.markers.items()}
