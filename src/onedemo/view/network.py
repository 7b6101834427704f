"""Drawing a semantic network: nodes as labelled circles, binary triplets as labelled arrows.

Nodes are laid out by their xy position in the cell (top view), so the picture reads like the table;
unary facts (``is_gripper_empty``, ``is_clear_from_top``, …) are written under their node. Static type
facts are shown as the node's class. PNG or SVG by the file's suffix.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from onedemo.scene.network import SemanticNetwork
from onedemo.scene.predicates import is_static

COLOURS = {"gripper": "#f4a261", "spot": "#cccccc", "object": "#8ecae6"}


def draw_network(network: SemanticNetwork, out: Path, title: str = "") -> None:
    """Writes a picture of ``network`` to ``out`` (``.png`` or ``.svg``)."""
    fig, ax = plt.subplots(figsize=(9, 7))
    position: dict[str, tuple[float, float]] = {}
    for name in sorted(network.nodes):
        x, y, z = network.poses[name].position
        # top view with the robot at the bottom: world y to the right, x up; stacked nodes fan out
        position[name] = (y + 0.03 * (z // 0.04), x + 0.04 * (z // 0.04))
    for fact in sorted(network.facts):
        if len(fact.nodes) != 2:
            continue
        (x0, y0), (x1, y1) = position[fact.nodes[0]], position[fact.nodes[1]]
        ax.annotate("", xy=(x1, y1), xytext=(x0, y0), arrowprops={"arrowstyle": "->", "color": "#555", "lw": 1.2})
        ax.text(
            (x0 + x1) / 2,
            (y0 + y1) / 2,
            fact.label,
            fontsize=7,
            color="#333",
            ha="center",
            bbox={"boxstyle": "round", "fc": "white", "ec": "none", "alpha": 0.8},
        )
    for name, node in sorted(network.nodes.items()):
        x, y = position[name]
        ax.scatter([x], [y], s=900, color=COLOURS[node.kind], edgecolors="black", zorder=3)
        ax.text(x, y, f"{name}\n({node.cls})", fontsize=8, ha="center", va="center", zorder=4)
        unary = [f.label for f in sorted(network.facts) if f.nodes == (name,) and not is_static(f.label)]
        if unary:
            ax.text(x, y - 0.035, "\n".join(unary), fontsize=6, ha="center", va="top", color="#2a6f97")
    ax.set_title(title or f"semantic network at t = {network.t_s:.2f} s")
    ax.set_xlabel("world y (m)")
    ax.set_ylabel("world x (m)")
    ax.margins(0.25)
    ax.set_aspect("equal", adjustable="datalim")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
