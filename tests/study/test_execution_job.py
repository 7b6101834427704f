"""A study's execution job counts a plan whose program leaves the cell's workspace as not executed, with the reason.

``onedemo plan`` refuses such a plan as bad input naming ``cell.yaml`` (exit 2); inside the study the same error
must not end the campaign (it did: a variant's plan moved the tool below the table and ``onedemo study`` stopped
with exit 2 after several minutes).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from onedemo.app.campaign.faults import FaultJob, execute_faulted
from onedemo.app.campaign.jobs import ExecutionJob, execute
from onedemo.demo.log import read_scene
from onedemo.frozen import FrozenMap
from onedemo.planning.session import plan_scenes
from onedemo.scene.files import Scene
from planning.tabletop import teach


def _sunk(scene: Scene, dz: float) -> Scene:
    """The same scene with every pose (the gripper's too) moved down by ``dz``: the same relations, lower."""
    poses = {name: pose.translated(0.0, 0.0, -dz) for name, pose in scene.observation.poses.items()}
    return replace(scene, observation=replace(scene.observation, poses=FrozenMap(poses)))


def test_a_program_below_the_workspace_is_a_failed_run_not_a_failed_study(tmp_path: Path) -> None:
    skills = tuple(teach(tmp_path))
    init = _sunk(read_scene(tmp_path / "teach.jsonl"), 0.3)
    report = plan_scenes(skills, init, None, "(is_holding gripper red)")
    assert report.is_solved

    runs = execute(ExecutionJob(report, init, init, skills, closed_loop=True))

    assert not runs.open_loop.reached
    assert "outside the workspace" in runs.open_loop.reason
    assert runs.closed_loop == runs.open_loop


def test_a_faulted_run_of_such_a_program_says_there_is_no_program(tmp_path: Path) -> None:
    skills = tuple(teach(tmp_path))
    init = _sunk(read_scene(tmp_path / "teach.jsonl"), 0.3)
    report = plan_scenes(skills, init, None, "(is_holding gripper red)")

    outcome = execute_faulted(FaultJob(report, init, init, skills, "slip", 0, "fast-downward-driver"))

    assert not outcome.reached
    assert outcome.reason.startswith("no program: ") and "outside the workspace" in outcome.reason
