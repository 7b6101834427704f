"""Routes of the cell: its state, its scene, and guiding the arm (jog, move, drag, gripper)."""

from __future__ import annotations

import math
from typing import Any

from fastapi import APIRouter
from fastapi.responses import Response

from onedemo.geometry import Pose
from onedemo.pendant import models
from onedemo.pendant.documents import DragDoc, InfoDoc, StateDoc
from onedemo.pendant.refused import PendantError
from onedemo.pendant.responses import DragAnswer, Info, Refusal, State
from onedemo.pendant.routes import Current
from onedemo.pendant.scenes import scene_from_json
from onedemo.scene.files import format_scene

router = APIRouter(prefix="/api", tags=["cell"], responses={"4XX": {"model": Refusal, "description": "refused"}})


@router.get("/state", response_model=State)
def state(s: Current) -> StateDoc:
    """The cell now: gripper, poses, facts, the segment being recorded, the strip's next step."""
    return s.state()


@router.get("/info", response_model=Info)
def info(s: Current) -> InfoDoc:
    """What the page needs once: the nodes, the predicates in words, the folders."""
    return s.info()


@router.get("/scene", response_class=Response, responses={200: {"content": {"application/json": {}}}})
def get_scene(s: Current) -> Response:
    """The cell now as a scene file (to keep as a goal, or to reset to later): the very text of the file."""
    return Response(format_scene(s.scene()), media_type="application/json")


@router.post("/scene", response_model=State)
def set_scene(body: dict[str, Any], s: Current) -> StateDoc:
    """Resets the cell to a scene (a scene file's JSON)."""
    return s.set_scene(scene_from_json(body))


@router.post("/reset", response_model=State)
def reset(s: Current) -> StateDoc:
    """Resets the cell to the scene the session started from."""
    return s.set_scene(s.initial)


@router.post("/jog", response_model=State)
def jog(body: models.Jog, s: Current) -> StateDoc:
    """Moves the gripper by a world offset (m) and turns it about z (rad), in physics."""
    return s.jog(body.dx, body.dy, body.dz, body.dyaw)


@router.post("/move_to", response_model=State)
def move_to(body: models.MoveTo, s: Current) -> StateDoc:
    """A straight-line move of the gripper to a pose."""
    quaternion = body.pose[3:]
    if math.hypot(*quaternion) < 1e-6:
        raise PendantError(f"move_to: field 'pose': expected a unit quaternion, found {quaternion}", 422)
    return s.move_to(Pose.from_list(body.pose))


@router.post("/move_above", response_model=State)
def move_above(body: models.MoveAbove, s: Current) -> StateDoc:
    """Moves the gripper 10 cm above a node, or above a table point (the top view's click)."""
    return s.move_above(body.node, body.x, body.y)


@router.post("/drag", response_model=DragAnswer)
def drag(body: models.Drag, s: Current) -> DragDoc:
    """Drags the TCP towards a point: the arm follows as far as it can and says what stopped it."""
    return s.drag(body.x, body.y, body.z)


@router.post("/gripper", response_model=State)
def gripper(body: models.Gripper, s: Current) -> StateDoc:
    """Closes or opens the gripper."""
    return s.gripper(body.closed)
