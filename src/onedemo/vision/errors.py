"""The error raised for bad camera, marker, events, video and image inputs."""

from __future__ import annotations

from onedemo.errors import InputError


class VisionError(InputError):
    """A camera file, markers file, events file, video or image folder is missing or malformed."""
