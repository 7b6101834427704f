"""Where camera frames come from: a video file, a folder of images, or a live device.

Every source yields ``(t_s, image)`` pairs with ``t_s`` measured from the first frame. A video's time is its frame
index divided by its frame rate (the container's rate, or ``fps`` when it has none); an image folder is read in
sorted file-name order at ``fps`` frames per second. Each source checks that the frames have the size given in
``camera.yaml`` (the intrinsics hold for that size only) and turns unreadable input into a
:class:`~onedemo.errors.VisionError`.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from onedemo.errors import VisionError

Image = NDArray[np.uint8]
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")


def check_size(image: Image, size: tuple[int, int], where: str, line: int = 0) -> None:
    """Raises when ``image`` is not ``size = (width, height)``."""
    height, width = image.shape[:2]
    if (width, height) != size:
        raise VisionError(where, line, f"expected {size[0]}x{size[1]} images as in camera.yaml, found {width}x{height}")


def video_frames(path: Path, size: tuple[int, int], fps: float) -> Iterator[tuple[float, Image]]:
    """Frames of a video file.

    Raises:
        VisionError: The file is missing, cannot be decoded, holds no frame, or has the wrong size.
    """
    if not path.is_file():
        raise VisionError(str(path), 0, "expected a readable video file, found no such file")
    capture = cv2.VideoCapture(str(path))
    try:
        if not capture.isOpened():
            raise VisionError(str(path), 0, "expected a video OpenCV can decode, found an unreadable file")
        rate = float(capture.get(cv2.CAP_PROP_FPS)) or fps
        index = 0
        while True:
            ok, image = capture.read()
            if not ok:
                break
            frame = np.asarray(image, dtype=np.uint8)
            check_size(frame, size, str(path))
            yield index / rate, frame
            index += 1
        if index == 0:
            raise VisionError(str(path), 0, "expected a video with frames, found none that OpenCV can decode")
    finally:
        capture.release()


def image_files(folder: Path) -> list[Path]:
    """The image files of a folder in sorted name order.

    Raises:
        VisionError: The folder is missing or holds no image.
    """
    if not folder.is_dir():
        raise VisionError(str(folder), 0, "expected a folder of images, found no such folder")
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file())
    if not files:
        raise VisionError(str(folder), 0, f"expected image files ({', '.join(IMAGE_SUFFIXES)}), found none")
    return files


def read_image(path: Path) -> Image:
    """Reads one image file (colour as BGR).

    Raises:
        VisionError: OpenCV cannot decode it.
    """
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise VisionError(str(path), 0, "expected an image OpenCV can decode, found an unreadable file")
    return np.asarray(image, dtype=np.uint8)


def folder_frames(folder: Path, size: tuple[int, int], fps: float) -> Iterator[tuple[float, Image]]:
    """Frames of an image folder, ``1 / fps`` seconds apart."""
    for index, path in enumerate(image_files(folder)):
        image = read_image(path)
        check_size(image, size, str(path))
        yield index / fps, image


def open_device(device: int) -> cv2.VideoCapture:
    """Opens a camera device.

    Raises:
        VisionError: The device cannot be opened.
    """
    capture = cv2.VideoCapture(device)
    if not capture.isOpened():
        raise VisionError(f"--device {device}", 0, "expected a camera device OpenCV can open, found none")
    return capture
