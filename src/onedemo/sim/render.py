"""Headless images of the cell: MuJoCo's offscreen renderer to RGB arrays and PNG files.

The OpenGL backend comes from ``MUJOCO_GL`` (``egl`` unless set, see :mod:`onedemo.sim`). When the renderer
cannot make a context with it, :func:`render_rgb` switches MuJoCo's context class to OSMesa (software rendering)
and tries once more; when that fails too, :class:`RenderError` says why, and callers that only want
pictures (``simulate``, ``demo``) skip them with a note instead of failing the run.
"""

from __future__ import annotations

import importlib
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray
from PIL import Image

from onedemo.sim.cell import Cell

_state: dict[str, str] = {}


class RenderError(RuntimeError):
    """No OpenGL backend (EGL or OSMesa) could render offscreen."""


def render_rgb(cell: Cell, width: int = 640, height: int = 480, camera: str = "overview") -> NDArray[np.uint8]:
    """Renders the cell from a named camera (``overview`` or ``top``) into an RGB array of ``height × width × 3``."""
    try:
        return _render(cell, width, height, camera)
    except Exception as first:  # the GL backends raise assorted types; any failure means "try the next one"
        if _state.get("backend") == "osmesa":
            raise RenderError(f"offscreen rendering failed: {first}") from first
        try:
            context = importlib.import_module("mujoco.osmesa").GLContext
            setattr(importlib.import_module("mujoco.rendering.classic.gl_context"), "GLContext", context)  # noqa: B010
            _state["backend"] = "osmesa"
            return _render(cell, width, height, camera)
        except Exception as second:
            raise RenderError(f"offscreen rendering failed with EGL ({first}) and OSMesa ({second})") from second


def save_png(cell: Cell, path: Path | str, width: int = 640, height: int = 480, camera: str = "overview") -> Path:
    """Renders the cell and writes a PNG; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(render_rgb(cell, width, height, camera)).save(path)
    return path


def _render(cell: Cell, width: int, height: int, camera: str) -> NDArray[np.uint8]:
    with mujoco.Renderer(cell.model, height, width) as renderer:
        renderer.update_scene(cell.data, camera=camera)
        return np.asarray(renderer.render(), dtype=np.uint8)
