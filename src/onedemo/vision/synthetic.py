"""Synthetic camera images of planar textures (ArUco tags, ChArUco boards) for tests and benchmarks.

A planar texture of ``pixel_m`` metres per texel is placed in the camera frame by ``plane2camera``. A texel
``(u, v)`` (column, row; origin at the texture's top-left corner) sits at ``A @ (u, v, 1)`` in the plane's own frame,
and the plane point ``(x, y, 0)`` projects to the image through the homography ``K @ [r1 r2 t]``; so the texture is
drawn with one ``cv2.warpPerspective`` by ``K @ [r1 r2 t] @ A``. Images are rendered at ``supersample`` times the
resolution and shrunk with area averaging, which anti-aliases the edges the way a real lens and sensor do; seeded
Gaussian noise is optional. No lens distortion is applied.
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from onedemo.geometry import FloatArray, Pose
from onedemo.vision.detect import aruco_dictionary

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
