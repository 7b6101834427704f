"""Routes of the task panel: plan to a goal, run the plan in the live cell, download the files."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import FileResponse

from onedemo.jsonfile import JsonObject
from onedemo.pendant import models
from onedemo.pendant.responses import PlanAnswer, Refusal, RunAnswer
from onedemo.pendant.routes import Current
from onedemo.pendant.scenes import scene_from_json

router = APIRouter(
    prefix="/api", tags=["plan and run"], responses={"4XX": {"model": Refusal, "description": "refused"}}
)


@router.post("/plan", response_model=PlanAnswer)
def plan(body: models.PlanRequest, s: Current) -> JsonObject:
    """Plans from the cell now to a goal; the plan in words, or why there is none (one plan at a time)."""
    goal = scene_from_json(body.goal_scene, "goal_scene") if body.goal_scene is not None else None
    return s.plan(body.goal_facts, goal)


@router.post("/run", response_model=RunAnswer)
def run(s: Current) -> JsonObject:
    """Executes the last plan in the live cell, every step checked; whether the goal was reached."""
    return s.run()


@router.get("/download/{name:path}", response_class=FileResponse, responses={200: {"content": {"text/plain": {}}}})
def download(name: str, s: Current) -> FileResponse:
    """A file of the library (``domain.pddl``, ``logs/…``) or of the plan folder (``program.drl``, …)."""
    path = s.download(name)
    return FileResponse(path, filename=path.name, media_type="text/plain; charset=utf-8")
