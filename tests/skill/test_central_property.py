"""The central property: each learned skill, grounded on the demonstrated objects and applied to the observed
start state, is applicable there and gives the observed end state — over seeded random demonstrations."""

from pathlib import Path

import numpy as np

from onedemo.demo.log import read_log, write_log
from onedemo.demo.segment import segments
from onedemo.demo.synthetic import KinematicTeacher, random_actions, random_cell
from onedemo.planning.grounding import apply, facts_of, ground_step
from onedemo.planning.pddl import action_from_skill
from onedemo.scene.noise import Noise
from onedemo.skill.extract import extract, observed_facts


def test_every_learned_skill_maps_its_observed_start_state_to_its_observed_end_state(tmp_path: Path) -> None:
    rng = np.random.default_rng(2023)
    checked = 0
    for trial in range(12):
        cubes = int(rng.integers(2, 5))
        header, poses = random_cell(rng, cubes, cubes + int(rng.integers(1, 3)))
        noise = Noise() if trial % 2 else None
        teacher = KinematicTeacher(header, poses, noise=noise, rng=rng if noise else None)
        random_actions(teacher, rng, int(rng.integers(2, 7)))
        path = tmp_path / f"demo_{trial}.jsonl"
        write_log(path, header, teacher.records)
        for segment in segments(read_log(path)):
            skill = extract(segment)
            args = [p.node for p in skill.parameters]
            before, after = observed_facts(segment)  # a node not yet seen at k is not changed by the skill
            step = ground_step(action_from_skill(skill), args)
            assert step.missing(facts_of(before)) == [], (trial, skill.name)
            assert apply(facts_of(before), step) == facts_of(after), (trial, skill.name)
            checked += 1
    assert checked >= 30
