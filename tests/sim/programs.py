"""Helpers for the sim tests: skills taught in the physics cell, and programs built without the planner."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from types import MappingProxyType

import numpy as np

from onedemo.codegen.drl import drl_function, drl_helpers, format_number
from onedemo.demo.log import read_log
from onedemo.demo.segment import segments
from onedemo.demo.synthetic import TOOL_DOWN, Noise, paper_cell
from onedemo.geometry import Pose, posx_from_pose
from onedemo.scene.model import Header
from onedemo.sim.cell import Cell
from onedemo.sim.demonstrator import CAMERA_NOISE, VirtualTeacher, demonstrate_paper_skills
from onedemo.sim.executor import StepBinding
from onedemo.skill.extract import extract
from onedemo.skill.model import Skill

SKILL_NAMES = ("unstack", "place", "pick", "stack")


def teach(tmp_path: Path, seed: int, noise: Noise | None = CAMERA_NOISE) -> dict[str, Skill]:
    """Unstack, place, pick and stack taught in the physics cell and learned from the recorded log."""
    header, poses = paper_cell()
    teacher = VirtualTeacher(Cell(header, poses), np.random.default_rng(seed), noise=noise)
    demonstrate_paper_skills(teacher)
    log = read_log(teacher.write(tmp_path / f"teach_{seed}.jsonl"))
    skills = [extract(s, name=n) for s, n in zip(segments(log), SKILL_NAMES, strict=True)]
    return {s.name: s for s in skills}


def tower_cell(order: Sequence[str], spot: str = "spot_1") -> tuple[Header, dict[str, Pose]]:
    """The paper's cell with the cubes stacked bottom-up in ``order`` on ``spot``."""
    header, poses = paper_cell()
    x, y, _ = poses[spot].position
    for level, name in enumerate(order):
        poses[name] = Pose((x, y, 0.025 + 0.05 * level))
    poses["gripper"] = Pose((0.30, 0.0, 0.35), TOOL_DOWN)
    return header, poses


def predicted_program(steps: Sequence[StepBinding], poses: Mapping[str, Pose]) -> str:
    """A DRL program for the steps, each call given the poses predicted from the skills' moved objects."""
    current = dict(poses)
    functions = {s.skill.name: drl_function(s.skill) for s in steps}
    lines = [drl_helpers(), *functions.values()]
    for step in steps:
        args = ", ".join(_posx(current[o]) for o in step.objects)
        lines.append(f"{step.skill.name}({args})")
        var_to_object = {p.var: o for p, o in zip(step.skill.parameters, step.objects, strict=True)}
        frame = step.skill.frame
        frame2world = current[var_to_object[frame.var]] if frame.var else Pose.identity()
        for moved in step.skill.moved:
            current[var_to_object[moved.var]] = frame2world @ moved.object2frame
    return "\n".join(lines) + "\n"


def _posx(pose: Pose) -> str:
    return "posx(" + ", ".join(format_number(v) for v in posx_from_pose(pose)) + ")"


def frozen(poses: Mapping[str, Pose]) -> Mapping[str, Pose]:
    return MappingProxyType(dict(poses))
