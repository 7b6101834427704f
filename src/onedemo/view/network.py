"""Drawing a semantic network: nodes as labelled circles, binary triplets as labelled arrows.

The layout is a schematic side view of the cell that keeps every node apart: spots on the bottom row in
the order of their world y, each object in the column of the spot under it (or a column of its own) and
in the row of its height rank, the gripper on top above the node nearest to it. Unary facts
(``is_gripper_empty``, ``is_clear_from_top``, …) are written under their node; the static type facts show as
the node's class. PNG or SVG by the file's suffix.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from onedemo.scene.network import SemanticNetwork
from onedemo.scene.predicates import is_static

COLOURS = {"gripper": "#f4a261", "spot": "#d9d9d9", "object": "#8ecae6"}
SAME_COLUMN_M = 0.06


def layout(network: SemanticNetwork) -> dict[str, tuple[float, float]]:
    """Column and row of every node in the schematic side view."""
    names = sorted(network.nodes)
    xy = {n: network.poses[n].position[:2] for n in names}
    anchors = [n for n in names if network.nodes[n].kind == "spot"]
    column_of: dict[str, str] = {}
    objects = sorted(
        (n for n in names if network.nodes[n].kind == "object"), key=lambda n: network.poses[n].position[2]
    )
    for name in objects:
        near = [a for a in anchors if math.dist(xy[a], xy[name]) < SAME_COLUMN_M]
        if near:
            column_of[name] = min(near, key=lambda a: math.dist(xy[a], xy[name]))
        else:
            anchors.append(name)
            column_of[name] = name
    order = sorted(anchors, key=lambda a: (xy[a][1], xy[a][0], a))
    x_of = {a: float(i) for i, a in enumerate(order)}
    position: dict[str, tuple[float, float]] = {}
    height: dict[str, int] = {}
    for name in anchors:
        if network.nodes[name].kind == "spot":
            position[name] = (x_of[name], 0.0)
    for name in objects:
        column = column_of[name]
        height[column] = height.get(column, 0) + 1
        position[name] = (x_of[column], float(height[column]))
    top = max((y for _, y in position.values()), default=0.0) + 1.5
    for name in names:
        if network.nodes[name].kind == "gripper":
            others = [n for n in names if n != name]
            nearest = min(others, key=lambda n: network.poses[n].distance_to(network.poses[name]), default=None)
            position[name] = (position[nearest][0] if nearest else 0.0, top)
    return position


def draw_network(network: SemanticNetwork, out: Path, title: str = "") -> None:
    """Writes a picture of ``network`` to ``out`` (``.png`` or ``.svg``)."""
    position = layout(network)
    width = max((x for x, _ in position.values()), default=0.0) + 2
    fig, ax = plt.subplots(figsize=(max(6.0, 2.2 * width), 6.5))
    for fact in sorted(network.facts):
        if len(fact.nodes) != 2:
            continue
        (x0, y0), (x1, y1) = position[fact.nodes[0]], position[fact.nodes[1]]
        ax.annotate(
            "",
            xy=(x1, y1),
            xytext=(x0, y0),
            arrowprops={
                "arrowstyle": "-|>",
                "color": "#555",
                "lw": 1.3,
                "shrinkA": 22,
                "shrinkB": 22,
                "connectionstyle": "arc3,rad=0.25",
            },
        )
        ax.text(
            (x0 + x1) / 2 + 0.12 * (y1 - y0),
            (y0 + y1) / 2 - 0.12 * (x1 - x0),
            fact.label,
            fontsize=7,
            color="#333",
            ha="center",
            va="center",
            bbox={"boxstyle": "round", "fc": "white", "ec": "#bbb"},
        )
    for name, (x, y) in sorted(position.items()):
        node = network.nodes[name]
        ax.scatter([x], [y], s=1600, color=COLOURS[node.kind], edgecolors="black", zorder=3)
        ax.text(x, y, f"{name}\n({node.cls})", fontsize=8, ha="center", va="center", zorder=4)
        unary = [f.label for f in sorted(network.facts) if f.nodes == (name,) and not is_static(f.label)]
        if unary:
            ax.text(x, y - 0.32, "\n".join(unary), fontsize=6.5, ha="center", va="top", color="#1d5f8a", zorder=4)
    ax.set_title(title or f"semantic network at t = {network.t_s:.2f} s")
    ax.set_xlim(-0.8, width - 1.2)
    ax.set_ylim(-1.0, max((y for _, y in position.values()), default=0.0) + 0.8)
    ax.axis("off")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
