"""A minimal tf buffer: the latest transform of every frame to its parent, and chains up to the world.

tf2 publishes ``child2parent`` transforms (``geometry_msgs/TransformStamped``: ``header.frame_id`` is the parent,
``child_frame_id`` the child). The buffer keeps the latest one per child, static or not (no interpolation: a bag
replayed in order gives the most recent value at every instant), and :meth:`TfBuffer.lookup` composes the chain
``frame2world = parent2world @ frame2parent`` until it reaches the world frame. A missing link or a cycle means the
frame cannot be placed yet.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from onedemo.geometry import Pose

MAX_DEPTH = 64


@dataclass
class TfBuffer:
    """Latest ``child → (parent, child2parent)`` of every frame seen."""

    links: dict[str, tuple[str, Pose]] = field(default_factory=dict)

    def set(self, parent: str, child: str, child2parent: Pose) -> None:
        """Records a transform."""
        self.links[child.lstrip("/")] = (parent.lstrip("/"), child2parent)

    def lookup(self, frame: str, world: str) -> Pose | None:
        """``frame2world``, or ``None`` when the chain to ``world`` is incomplete."""
        frame, world = frame.lstrip("/"), world.lstrip("/")
        pose = Pose.identity()
        for _ in range(MAX_DEPTH):
            if frame == world:
                return pose
            link = self.links.get(frame)
            if link is None:
                return None
            frame, child2parent = link
            pose = child2parent @ pose
        return None
