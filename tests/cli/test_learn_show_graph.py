import json
import subprocess
import sys
from pathlib import Path

import pytest

from onedemo.cli import main


def test_learn_prints_each_skill_in_words_and_pddl_and_writes_the_library(
    paper_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    library = tmp_path / "cell1"
    assert main(["learn", str(paper_log), "--library", str(library)]) == 0
    out = capsys.readouterr().out
    for name in ("unstack_cube_from_cube", "place_cube_on_spot", "pick_cube_from_spot", "stack_cube_on_cube"):
        assert name in out
        assert (library / "skills" / f"{name}.json").is_file()
        assert (library / "skills" / f"{name}.drl").is_file()
    assert "?gripper holds ?cube1; ?cube1 and ?cube2 are different" in out
    assert "afterwards ?gripper holds nothing; ?cube1 sits on ?cube2" in out
    assert "frame: released — the gripper released 'red'" in out
    assert ":precondition (and (is_clear_from_top ?cube1)" in out
    domain = (library / "domain.pddl").read_text()
    assert domain.count("(:action ") == 4


def test_the_skill_record_keeps_provenance_of_every_literal(paper_log: Path, tmp_path: Path) -> None:
    library = tmp_path / "lib"
    assert main(["learn", str(paper_log), "--library", str(library)]) == 0
    record = json.loads((library / "skills" / "stack_cube_on_cube.json").read_text())
    assert {lit["from"] for lit in record["preconditions"]} == {"pi_minus", "pi_same"}
    assert {(lit["pddl"], lit["from"]) for lit in record["effects"]} >= {
        ("(is_stacked_on ?cube1 ?cube2)", "pi_plus"),
        ("(not (is_holding ?gripper ?cube1))", "pi_minus"),
    }
    (source,) = record["provenance"]
    assert source["log"] == "teach.jsonl" and source["segment"] == 3
    assert source["t_k"] <= source["t_start"] and source["t_k_lambda"] <= source["t_stop"]
    assert record["frame"]["branch"] == "released" and record["frame"]["node"] == "green"


def test_learning_again_replaces_the_skills_and_a_name_renames_one(paper_log: Path, tmp_path: Path) -> None:
    library = tmp_path / "lib"
    assert main(["learn", str(paper_log), "--library", str(library)]) == 0
    assert main(["learn", str(paper_log), "--library", str(library), "--name", "Take Off"]) == 0
    names = sorted(p.stem for p in (library / "skills").glob("*.json"))
    assert names == ["pick_cube_from_spot", "place_cube_on_spot", "stack_cube_on_cube", "take_off"]
    assert sorted(p.stem for p in (library / "skills").glob("*.drl")) == names


def test_show_lists_skills_in_plain_words(paper_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    library = tmp_path / "lib"
    main(["learn", str(paper_log), "--library", str(library)])
    capsys.readouterr()
    assert main(["show", str(library)]) == 0
    out = capsys.readouterr().out
    assert "4 skill(s)" in out
    assert "pick_cube_from_spot  (default method, 1 demonstration) from teach.jsonl segment 2" in out
    assert "needs nothing is on top of ?cube; ?gripper holds nothing; ?cube stands on ?spot" in out


def test_show_on_a_missing_library_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["show", str(tmp_path / "none")]) == 2
    assert capsys.readouterr().err.startswith(f"error: {tmp_path / 'none'}:0: expected a skill library")


def test_a_corrupt_skill_record_is_bad_input(
    paper_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    library = tmp_path / "lib"
    main(["learn", str(paper_log), "--library", str(library)])
    (library / "skills" / "pick_cube_from_spot.json").write_text('{"name": "pick_cube_from_spot"}')
    assert main(["show", str(library)]) == 2
    assert "pick_cube_from_spot.json:0: expected a skill record" in capsys.readouterr().err


@pytest.mark.parametrize("suffix", [".png", ".svg"])
def test_graph_draws_the_network(paper_log: Path, tmp_path: Path, suffix: str) -> None:
    out = tmp_path / f"g{suffix}"
    assert main(["graph", str(paper_log), "--at", "3.2", "--out", str(out)]) == 0
    data = out.read_bytes()
    assert data.startswith(b"\x89PNG") if suffix == ".png" else b"<svg" in data[:500]


def test_graph_refuses_an_unknown_image_format(
    paper_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["graph", str(paper_log), "--at", "1", "--out", str(tmp_path / "g.bmp")]) == 2
    assert "expected a .png or .svg output file, found .bmp" in capsys.readouterr().err


def test_python_dash_m_runs_the_command_line(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, "-m", "onedemo", "--version"], capture_output=True, text=True, check=False)
    assert done.returncode == 0 and done.stdout.startswith("onedemo ")


def test_a_chosen_name_never_shadows_a_robot_built_in(paper_log: Path, tmp_path: Path) -> None:
    library = tmp_path / "lib"
    assert main(["learn", str(paper_log), "--library", str(library), "--name", "gripper_close", "--name", "movel"]) == 0
    names = sorted(p.stem for p in (library / "skills").glob("*.json"))
    assert "gripper_close" not in names and "movel" not in names
    assert "gripper_close_2" in names and any(n.startswith("movel") for n in names)


def test_learn_split_turns_a_whole_pick_and_place_into_a_pick_and_a_place(tmp_path: Path) -> None:
    from onedemo.demo.log import write_log
    from onedemo.demo.synthetic import KinematicTeacher
    from onedemo.scene.cells import paper_cell

    header, poses = paper_cell()
    teacher = KinematicTeacher(header, poses)
    teacher.pick_and_place("red", "spot_3")
    write_log(tmp_path / "pp.jsonl", header, teacher.records)
    assert main(["learn", str(tmp_path / "pp.jsonl"), "--library", str(tmp_path / "whole")]) == 0
    assert main(["learn", str(tmp_path / "pp.jsonl"), "--library", str(tmp_path / "cut"), "--split"]) == 0
    assert sorted(p.stem for p in (tmp_path / "whole" / "skills").glob("*.json")) == ["move_cube_from_spot_to_spot"]
    assert sorted(p.stem for p in (tmp_path / "cut" / "skills").glob("*.json")) == [
        "pick_cube_from_spot",
        "place_cube_on_spot",
    ]
