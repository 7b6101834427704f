"""Learning into a library: re-learning replaces, further demonstrations refine, user relations from YAML."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from onedemo.app.learn import learn_into_library, save_skills
from onedemo.cli import main
from onedemo.demo.log import write_log
from onedemo.demo.synthetic import KinematicTeacher
from onedemo.demo.teacher import teach_paper_skills
from onedemo.geometry import Pose
from onedemo.library import load_library
from onedemo.scene.cells import paper_cell
from onedemo.skill.edits import strike

CENTRED = """relations:
  - name: is_centred_on
    kinds: [cube, spot]
    words: "{0} stands in the middle of {1}"
    conditions:
      - {measure: xy_distance, enter: 0.01, exit: 0.015}
"""


def _pick_red(path: Path, offset_m: float = 0.0) -> Path:
    header, poses = paper_cell()
    poses["red"] = Pose((0.40, offset_m, 0.025))
    teacher = KinematicTeacher(header, poses)
    teacher.pick("red")
    write_log(path, header, teacher.records)
    return path


def test_learning_the_same_log_twice_keeps_four_skills_and_says_so(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    teach_paper_skills(teacher)
    write_log(tmp_path / "teach.jsonl", header, teacher.records)
    assert main(["learn", str(tmp_path / "teach.jsonl"), "--library", str(tmp_path / "lib")]) == 0
    assert main(["learn", str(tmp_path / "teach.jsonl"), "--library", str(tmp_path / "lib")]) == 0
    out = capsys.readouterr().out
    assert "4 skill(s) in" in out and "(4 learned again)" in out
    assert len(load_library(tmp_path / "lib").skills) == 4
    assert len(list((tmp_path / "lib" / "skills").glob("*.json"))) == 4


def test_a_second_demonstration_drops_a_condition_that_only_happened_to_hold(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "centred.yaml").write_text(CENTRED)
    lib = str(tmp_path / "lib")
    first = _pick_red(tmp_path / "first.jsonl")
    assert main(["learn", str(first), "--library", lib, "--predicates", str(tmp_path / "centred.yaml")]) == 0
    (pick,) = load_library(lib).skills
    assert "(is_centred_on ?cube ?spot)" in {lit.pddl() for lit in pick.preconditions}
    assert "is_centred_on" in (tmp_path / "lib" / "domain.pddl").read_text()
    capsys.readouterr()
    second = _pick_red(tmp_path / "second.jsonl", offset_m=0.03)  # still on spot_2, but off its middle
    assert main(["learn", str(second), "--library", lib]) == 0
    out = capsys.readouterr().out
    assert "a further demonstration of pick_cube_from_spot: refined, now from 2 demonstrations" in out
    assert "it no longer needs ?cube stands in the middle of ?spot" in out
    (refined,) = load_library(lib).skills
    assert "(is_centred_on ?cube ?spot)" not in {lit.pddl() for lit in refined.preconditions}
    assert [p.log for p in refined.provenance] == ["first.jsonl", "second.jsonl"]
    assert main(["show", lib]) == 0
    assert "2 demonstrations" in capsys.readouterr().out


def test_a_demonstration_with_other_effects_is_never_merged_silently(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    lib = str(tmp_path / "lib")
    assert main(["learn", str(_pick_red(tmp_path / "pick.jsonl")), "--library", lib]) == 0
    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    teacher.pick("green")
    teacher.place("spot_3")
    write_log(tmp_path / "two.jsonl", header, teacher.records)
    capsys.readouterr()
    assert main(["learn", str(tmp_path / "two.jsonl"), "--library", lib, "--refine", "pick_cube_from_spot"]) == 0
    out = capsys.readouterr().out
    assert out.count("learned as a skill of its own") == 2
    assert len(load_library(lib).skills) == 3
    assert main(["learn", str(tmp_path / "two.jsonl"), "--library", lib, "--refine", "fly"]) == 2
    assert "error: --refine: expected a skill of the library, found 'fly'" in capsys.readouterr().err


def test_a_bad_predicates_file_is_one_line_naming_file_line_and_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "bad.yaml").write_text(CENTRED.replace("xy_distance", "closeness"))
    log = _pick_red(tmp_path / "pick.jsonl")
    assert (
        main(["learn", str(log), "--library", str(tmp_path / "lib"), "--predicates", str(tmp_path / "bad.yaml")]) == 2
    )
    err = capsys.readouterr().err.strip()
    assert err.startswith(
        f"error: {tmp_path / 'bad.yaml'}:6: field 'relations[0].conditions[0].measure': expected one of"
    )
    assert "found 'closeness'" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "lib").exists()


def test_a_demo_without_the_camera_removes_the_files_of_a_camera_run(tmp_path: Path) -> None:
    from onedemo.app.demo import CAMERA_FILES, teach

    for name in CAMERA_FILES:
        (tmp_path / name).write_text("from an earlier --camera run")
    (tmp_path / "notes.txt").write_text("mine")
    taught = teach(tmp_path, seed=0, camera=False)
    assert len(taught.skills) == 4
    assert not any((tmp_path / name).exists() for name in CAMERA_FILES)
    assert (tmp_path / "notes.txt").exists()


def test_a_struck_precondition_stays_struck_when_learned_again_or_refined(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    lib = tmp_path / "lib"
    first = _pick_red(tmp_path / "first.jsonl")
    (pick,) = learn_into_library([first], lib).library.skills
    gone = pick.preconditions[0]
    save_skills(lib, [strike(pick, gone, "onedemo teach", "2026-12-15T03:30:00Z")])
    again = learn_into_library([first], lib)
    assert [item.outcome for item in again.learned] == ["replaced"]
    (relearned,) = again.library.skills
    assert gone not in relearned.preconditions and relearned.preconditions == pick.preconditions[1:]
    assert [e.literal for e in relearned.edits] == [gone]
    refined = learn_into_library([_pick_red(tmp_path / "second.jsonl", offset_m=0.03)], lib, refine_target=pick.name)
    assert [item.outcome for item in refined.learned] == ["refined"]
    (skill,) = refined.library.skills
    assert len(skill.provenance) == 2 and gone not in skill.preconditions and skill.edits == relearned.edits
    assert json.loads((lib / "skills" / f"{pick.name}.json").read_text())["edits"][0]["literal"]["pddl"] == gone.pddl()
    capsys.readouterr()
    assert main(["show", str(lib)]) == 0
    out = " ".join(capsys.readouterr().out.split())
    struck = (
        "struck by the teacher on 2026-12-15: nothing is on top of ?cube, (is_clear_from_top ?cube); no longer needed"
    )
    assert struck in out and "needs ?gripper holds nothing; ?cube stands on ?spot" in out
