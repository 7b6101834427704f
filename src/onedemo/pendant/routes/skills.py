"""Routes of teaching: the three buttons (start, waypoint, stop) and the library of what was understood."""

from __future__ import annotations

from fastapi import APIRouter

from onedemo.jsonfile import JsonObject
from onedemo.pendant import models
from onedemo.pendant.documents import StateDoc
from onedemo.pendant.responses import Learned, Library, Refusal, State
from onedemo.pendant.routes import Current

router = APIRouter(prefix="/api", tags=["skills"], responses={"4XX": {"model": Refusal, "description": "refused"}})


@router.post("/waypoint", response_model=State)
def waypoint(s: Current) -> StateDoc:
    """The waypoint button."""
    return s.waypoint()


@router.post("/segment/start", response_model=State)
def start(s: Current) -> StateDoc:
    """The start button: begins a demonstration."""
    return s.start()


@router.post("/segment/stop", response_model=Learned)
def stop(s: Current) -> JsonObject:
    """The stop button: ends the demonstration, saves its log, learns it; the skills understood.

    A demonstration that changed no relation between objects teaches nothing: 422, and no log is kept.
    """
    return s.stop()


@router.get("/library", response_model=Library)
def library(s: Current) -> JsonObject:
    """Every skill as a card, and the domain."""
    return s.library_doc()


@router.post("/skill/rename", response_model=Library)
def rename(body: models.Rename, s: Current) -> JsonObject:
    """Renames a skill; the library as saved."""
    return s.rename(body.skill, body.name)


@router.post("/skill/delete", response_model=Library)
def delete(body: models.SkillRef, s: Current) -> JsonObject:
    """Deletes a skill; the library as saved."""
    return s.delete(body.skill)


@router.post("/skill/strike", response_model=Library)
def strike(body: models.Strike, s: Current) -> JsonObject:
    """Strikes out a precondition (kept as a user edit); the library as saved."""
    return s.strike(body.skill, body.precondition)
