"""The teacher's edits in the skill record: written only when made, read back checked, kept through learning."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest

from onedemo.app.learn import learn_into_library
from onedemo.demo.log import write_log
from onedemo.demo.synthetic import KinematicTeacher
from onedemo.demo.teacher import teach_paper_skills
from onedemo.library import load_library
from onedemo.scene.cells import paper_cell
from onedemo.skill.edits import apply_edits, rename, strike, struck
from onedemo.skill.model import Literal, Skill, UserEdit
from onedemo.skill.record import RecordError, skill_from_json

TIME = "2026-12-15T03:30:00Z"


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Skill:
    """The paper's stack_cube_on_cube as learned."""
    root = tmp_path_factory.mktemp("edits")
    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    teach_paper_skills(teacher)
    write_log(root / "teach.jsonl", header, teacher.records)
    return learn_into_library([root / "teach.jsonl"], root / "lib").library.skill("stack_cube_on_cube")


@pytest.fixture
def edited(stack: Skill) -> dict[str, Any]:
    """The record of stack_cube_on_cube with its first precondition struck and then renamed ``put``."""
    skill = rename(strike(stack, stack.preconditions[0], "onedemo teach", TIME), "put", "onedemo teach", TIME)
    return copy.deepcopy(skill.to_json())


def _refused(record: dict[str, Any]) -> str:
    with pytest.raises(RecordError) as caught:
        skill_from_json(record)
    return str(caught.value)


def test_a_skill_without_edits_has_no_edits_field(stack: Skill) -> None:
    assert stack.edits == () and "edits" not in stack.to_json()


def test_a_strike_and_a_rename_round_trip_through_the_record(stack: Skill, edited: dict[str, Any]) -> None:
    gone = stack.preconditions[0].pddl()
    assert [lit["pddl"] for lit in edited["preconditions"]] == [lit.pddl() for lit in stack.preconditions[1:]]
    assert edited["edits"] == [
        {"kind": "strike", "time": TIME, "tool": "onedemo teach", "literal": stack.to_json()["preconditions"][0]},
        {"kind": "rename", "time": TIME, "tool": "onedemo teach", "previous_name": "stack_cube_on_cube"},
    ]
    back = skill_from_json(json.loads(json.dumps(edited)))
    assert back.to_json() == edited and back.name == "put"
    assert [e.literal.pddl() for e in struck(back) if e.literal] == [gone]


@pytest.mark.parametrize(
    ("field", "value", "expected"),
    [
        ("kind", "erase", "field 'edits[0].kind': expected one of strike, rename, found 'erase'"),
        ("time", "yesterday", "field 'edits[0].time': expected a UTC time such as '2026-12-15T03:30:00Z'"),
        ("time", "2026-13-45T03:30:00Z", "field 'edits[0].time': expected a UTC time"),
        ("time", "2026-12-15T03:30:00+02:00", "field 'edits[0].time': expected a UTC time"),
        ("tool", "teach\nwait(30)", "field 'edits[0].tool': expected one line of text"),
        ("literal", None, "field 'edits[0].literal': expected an object, found null"),
    ],
)
def test_a_bad_edit_field_is_named(edited: dict[str, Any], field: str, value: object, expected: str) -> None:
    edited["edits"][0][field] = value
    assert expected in _refused(edited)


def test_a_strike_must_name_a_literal_of_the_parameters_no_longer_a_precondition(edited: dict[str, Any]) -> None:
    bad = copy.deepcopy(edited)
    bad["edits"][0]["literal"]["args"] = ["nobody"]
    assert "field 'edits[0].literal.args[0]': expected a parameter of the skill" in _refused(bad)
    edited["preconditions"].append(edited["edits"][0]["literal"])
    message = _refused(edited)
    assert "field 'edits[0].literal': expected a precondition struck out" in message and "still among" in message


def test_a_rename_must_name_a_skill_name_and_edits_must_be_a_list(edited: dict[str, Any]) -> None:
    edited["edits"][1]["previous_name"] = "Stack Cube"
    assert "field 'edits[1].previous_name': expected an identifier" in _refused(edited)
    edited["edits"] = {"kind": "strike"}
    assert "field 'edits': expected a list, found an object" in _refused(edited)


def test_applying_edits_again_changes_nothing_and_a_foreign_strike_is_dropped(stack: Skill) -> None:
    once = strike(stack, stack.preconditions[0], "onedemo teach", TIME)
    assert apply_edits(once, once.edits) == once
    assert apply_edits(stack, ()) is stack
    fresh = apply_edits(stack, once.edits)  # a skill learned afresh from the same segment
    assert fresh == once
    foreign = UserEdit("strike", TIME, "onedemo teach", literal=Literal("is_clear_from_top", ("zz",)))
    assert apply_edits(stack, (foreign,)) is stack


def test_the_library_reads_an_edited_record_back(tmp_path: Path, edited: dict[str, Any]) -> None:
    (tmp_path / "lib" / "skills").mkdir(parents=True)
    (tmp_path / "lib" / "skills" / "put.json").write_text(json.dumps(edited))
    assert load_library(tmp_path / "lib").skill("put").edits[0].kind == "strike"
