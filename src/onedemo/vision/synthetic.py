"""Synthetic camera images of planar textures (ArUco tags, ChArUco boards) for tests and benchmarks.

A planar texture of ``pixel_m`` metres per texel is placed in the camera frame by ``plane2camera``. A texel
``(u, v)`` (column, row; origin at the texture's top-left corner) sits at ``A @ (u, v, 1)`` in the plane's own frame,
and the plane point ``(x, y, 0)`` projects to the image through the homography ``K @ [r1 r2 t]``; so the texture is
drawn with one ``cv2.warpPerspective`` by ``K @ [r1 r2 t] @ A``. Images are rendered at ``supersample`` times the
resolution and shrunk with area averaging, which anti-aliases the edges the way a real lens and sensor do; seeded
Gaussian noise is optional. No lens distortion is applied. :func:`render_markers` draws every tag of a
:class:`~onedemo.vision.markers.MarkerMap` for given object poses, seen by a calibrated camera.
"""

from __future__ import annotations

from collections.abc import Mapping

import cv2
import numpy as np
from numpy.typing import NDArray

from onedemo.geometry import FloatArray, Pose
from onedemo.vision.camera import Camera
from onedemo.vision.detect import aruco_dictionary
from onedemo.vision.markers import MarkerMap

Image = NDArray[np.uint8]


def marker_texture(dictionary: str, marker_id: int, pixels_per_cell: int = 20, quiet_cells: int = 1) -> Image:
    """An ArUco marker with a white quiet zone of ``quiet_cells`` cells on every side (grey uint8 image)."""
    d = aruco_dictionary(dictionary)
    cells = d.markerSize + 2
    side = cells * pixels_per_cell
    tag = cv2.aruco.generateImageMarker(d, marker_id, side, borderBits=1)
    pad = quiet_cells * pixels_per_cell
    return np.asarray(cv2.copyMakeBorder(tag, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=255), dtype=np.uint8)


def centred_texel_map(texture: Image, pixel_m: float) -> FloatArray:
    """``A`` for a texture centred on the plane origin, x to the right and y up (the ArUco marker frame)."""
    h, w = texture.shape[:2]
    return np.array([[pixel_m, 0, -w * pixel_m / 2], [0, -pixel_m, h * pixel_m / 2], [0, 0, 1]], dtype=float)


def corner_texel_map(pixel_m: float) -> FloatArray:
    """``A`` for a texture with its top-left corner at the origin, x to the right and y down (a ChArUco board)."""
    return np.array([[pixel_m, 0, 0], [0, pixel_m, 0], [0, 0, 1]], dtype=float)


def render_planes(
    planes: list[tuple[Image, FloatArray, Pose]],
    k: FloatArray,
    size: tuple[int, int],
    *,
    background: Image | None = None,
    supersample: int = 2,
    noise_sigma: float = 0.0,
    rng: np.random.Generator | None = None,
) -> Image:
    """Draws planar textures into a grey image of ``size = (width, height)``.

    Args:
        planes: ``(texture, A, plane2camera)`` triples, drawn in order (later ones on top).
        k: The camera matrix.
        size: Image width and height in pixels.
        background: A grey image of ``size`` to draw on; mid grey when omitted.
        supersample: Render at this many times the resolution, then shrink with area averaging.
        noise_sigma: Standard deviation of additive Gaussian noise in grey levels (needs ``rng``).
        rng: The random generator for the noise.
    """
    width, height = size
    scale = np.diag([supersample, supersample, 1.0])
    k_big = scale @ k
    k_big[0, 2] = supersample * (k[0, 2] + 0.5) - 0.5
    k_big[1, 2] = supersample * (k[1, 2] + 0.5) - 0.5
    big_size = (width * supersample, height * supersample)
    if background is None:
        canvas: Image = np.full((big_size[1], big_size[0]), 128, dtype=np.uint8)
    else:
        canvas = np.asarray(cv2.resize(background, big_size, interpolation=cv2.INTER_LINEAR), dtype=np.uint8)
    for texture, texel_map, plane2camera in planes:
        m = plane2camera.matrix()
        homography = k_big @ np.column_stack([m[:3, 0], m[:3, 1], m[:3, 3]]) @ texel_map
        homography = homography @ np.array([[1, 0, 0.5], [0, 1, 0.5], [0, 0, 1]])  # texel centres
        warped = cv2.warpPerspective(texture, homography, big_size, flags=cv2.INTER_LINEAR)
        mask = cv2.warpPerspective(np.full_like(texture, 255), homography, big_size, flags=cv2.INTER_NEAREST)
        canvas = np.where(mask > 0, warped, canvas).astype(np.uint8)
    image = cv2.resize(canvas, size, interpolation=cv2.INTER_AREA)
    if noise_sigma > 0:
        if rng is None:
            raise ValueError("noise needs a random generator")
        noisy = image.astype(float) + rng.normal(0.0, noise_sigma, image.shape)
        return np.asarray(np.clip(np.rint(noisy), 0, 255), dtype=np.uint8)
    return np.asarray(image, dtype=np.uint8)


def look_at(eye: FloatArray, target: FloatArray, up: FloatArray) -> Pose:
    """``camera2world`` of a camera at ``eye`` looking at ``target`` (OpenCV axes: z forward, y down)."""
    z = np.asarray(target, float) - np.asarray(eye, float)
    z /= np.linalg.norm(z)
    x = np.cross(z, np.asarray(up, float))
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, z, eye
    return Pose.from_matrix(m)


def default_intrinsics(width: int = 1280, height: int = 720, fov_deg: float = 60.0) -> FloatArray:
    """A distortion-free ``K`` with the given horizontal field of view (the paper's camera is 1280x720)."""
    f = width / 2.0 / np.tan(np.radians(fov_deg) / 2.0)
    return np.array([[f, 0, (width - 1) / 2.0], [0, f, (height - 1) / 2.0], [0, 0, 1]], dtype=float)


def render_markers(
    camera: Camera,
    markers: MarkerMap,
    poses: Mapping[str, Pose],
    *,
    pixels_per_cell: int = 12,
    noise_sigma: float = 0.0,
    rng: np.random.Generator | None = None,
    background: Image | None = None,
) -> Image:
    """Draws the tags of the objects at ``poses`` (object2world) as ``camera`` sees them.

    Each marker is drawn at ``camera2world⁻¹ @ object2world @ marker2object`` with a one-cell white quiet zone;
    markers behind the camera or facing away from it are not drawn, farther ones are drawn first.
    """
    if camera.camera2world is None:
        raise ValueError("the camera needs camera2world to render a scene")
    world2camera = camera.camera2world.inverse()
    planes: list[tuple[float, tuple[Image, FloatArray, Pose]]] = []
    cells = aruco_dictionary(markers.dictionary).markerSize + 2
    for marker_id, marker in sorted(markers.markers.items()):
        if marker.obj not in poses:
            continue
        marker2camera = world2camera @ poses[marker.obj] @ marker.marker2object
        position = np.asarray(marker2camera.position)
        normal = marker2camera.rotation()[:, 2]
        if position[2] <= 0 or float(normal @ position) >= 0:
            continue
        texture = marker_texture(markers.dictionary, marker_id, pixels_per_cell)
        texel_map = centred_texel_map(texture, marker.length_m / (cells * pixels_per_cell))
        planes.append((float(position[2]), (texture, texel_map, marker2camera)))
    ordered = [plane for _, plane in sorted(planes, key=lambda p: -p[0])]
    return render_planes(
        ordered,
        camera.k,
        (camera.width, camera.height),
        background=background,
        noise_sigma=noise_sigma,
        rng=rng,
    )
