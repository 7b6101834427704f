"""Looking at a demonstration: the use case behind ``onedemo graph``.

:func:`draw_network_at` reads a log, grounds it frame by frame and draws the semantic network after the latest
frame at or before the asked time (:func:`onedemo.demo.segment.network_at`, :func:`onedemo.view.network.draw_network`).
"""

from __future__ import annotations

from pathlib import Path

from onedemo.demo.log import read_log
from onedemo.demo.segment import network_at
from onedemo.errors import InputError
from onedemo.scene.network import SemanticNetwork
from onedemo.view.network import draw_network


def draw_network_at(log: Path, t_s: float, out: Path) -> SemanticNetwork:
    """Draws the network of ``log`` at ``t_s`` into ``out`` (PNG or SVG) and returns it.

    Raises:
        InputError: The output is neither .png nor .svg, the time is outside the log's frames, or the log is
            malformed.
    """
    if out.suffix.lower() not in (".png", ".svg"):
        raise InputError(str(out), 0, f"expected a .png or .svg output file, found {out.suffix or 'none'}")
    demo = read_log(log)
    times = [frame.t_s for frame in demo.frames]
    if not times or not times[0] <= t_s <= times[-1]:
        span = f"{times[0]:.2f}..{times[-1]:.2f} s" if times else "no frames"
        raise InputError("--at", 0, f"expected a time within the log's frames ({span}), found {t_s:g} s")
    network = network_at(demo, t_s)
    draw_network(network, out, title=f"{log.name} at t = {network.t_s:.2f} s")
    return network
