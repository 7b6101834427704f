"""Shared fixtures: demonstrations of the paper's cell made by the kinematic teacher."""

from __future__ import annotations

from pathlib import Path

import pytest

from onedemo.demo.log import write_log
from onedemo.demo.synthetic import KinematicTeacher
from onedemo.demo.teacher import teach_paper_skills
from onedemo.scene.cells import paper_cell


@pytest.fixture
def paper_log(tmp_path: Path) -> Path:
    """A log of unstack, place, pick and stack in the paper's cell."""
    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    teach_paper_skills(teacher)
    path = tmp_path / "teach.jsonl"
    write_log(path, header, teacher.records)
    return path
