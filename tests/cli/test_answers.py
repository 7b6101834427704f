"""The command line answers truthfully and in the user's names: timeouts, impossible goals, errors, help, one run per
folder, JSON on stdout."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from onedemo.cli import build_parser, main
from planning.tabletop import teach

FACTS = "(is_stacked_on yellow red)"


@pytest.fixture
def cell(tmp_path: Path) -> Path:
    teach(tmp_path)
    return tmp_path


def _plan(cell: Path, goal: str, *more: str) -> int:
    args = ["plan", "--library", str(cell / "lib"), "--init", str(cell / "teach.jsonl"), "--goal-facts", goal]
    return main([*args, "--out", str(cell / "out"), *more])


def test_a_timeout_is_reported_as_a_timeout_not_as_an_impossible_task(
    cell: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _plan(cell, FACTS, "--timeout-s", "0.001") == 1
    err = capsys.readouterr().err
    assert "no plan found within the time limit of 0.001 s; the task was not proven impossible" in err
    assert "cannot reach them all together" not in err


@pytest.mark.parametrize("limit", ["0", "-1", "inf", "soon"])
def test_a_time_limit_must_be_a_positive_number_of_seconds(
    cell: Path, limit: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as stop:
        _plan(cell, FACTS, "--timeout-s", limit)
    assert stop.value.code == 2
    assert "--timeout-s" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("goal", "reason"),
    [
        ("(is_stacked_on red red)", "'red' sits on 'red' can never hold: is_stacked_on relates two different things"),
        (
            "(is_occupying_spot red spot_1) (is_occupying_spot green spot_1)",
            "'green' stands on 'spot_1' and 'red' stands on 'spot_1' can never hold together",
        ),
        (
            "(is_occupying_spot red spot_1) (is_stacked_on red green)",
            "'red' stands on 'spot_1' and 'red' sits on 'green' can never hold together",
        ),
        ("(is_stacked_on red yellow) (is_stacked_on red green)", "can never hold together"),
    ],
)
def test_goals_that_can_never_hold_are_caught_before_planning(
    cell: Path, goal: str, reason: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _plan(cell, goal, "--json") == 1
    answer = json.loads(capsys.readouterr().out)
    assert answer["status"] == "invalid_goal" and reason in answer["reason"]
    assert "demonstrate" not in answer["reason"]
    assert "fast-downward" not in (cell / "out" / "planner.log").read_text()


def test_errors_name_objects_as_the_user_types_them_and_arguments_have_no_line(
    cell: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _plan(cell, "(is_stacked_on gripper red)") == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: --goal-facts: (is_stacked_on …): expected an argument of type")
    assert "'gripper'" in err and "o-gripper" not in err
    assert _plan(cell, "(is_stacked_on blue red)") == 2
    err = capsys.readouterr().err
    assert "(green, gripper, red, spot_1, spot_2, spot_3, yellow)" in err


def test_every_help_shows_the_defaults(capsys: pytest.CaptureFixture[str]) -> None:
    helps = {}
    for command in ("plan", "learn"):
        with pytest.raises(SystemExit):
            build_parser().parse_args([command, "--help"])
        helps[command] = " ".join(capsys.readouterr().out.split())
    assert "(default: 60.0)" in helps["plan"] and "(default: fast-downward)" in helps["plan"]
    assert "fast-downward-driver: the same Fast Downward" in helps["plan"]
    assert "(default: default)" in helps["learn"]


def test_a_failed_plan_into_a_used_folder_leaves_nothing_of_the_earlier_run(cell: Path) -> None:
    assert _plan(cell, FACTS) == 0
    out = cell / "out"
    (out / "final.json").write_text("{}")
    (out / "end.png").write_bytes(b"old")
    (out / "notes.txt").write_text("mine")
    assert _plan(cell, "(is_stacked_on red red)") == 1
    names = {p.name for p in out.iterdir()}
    assert not names & {"plan.json", "program.drl", "program.script", "final.json", "end.png", "goal.json"}
    assert "diagnosis.txt" in names and "notes.txt" in names


def test_graph_outside_the_log_says_so(cell: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["graph", str(cell / "teach.jsonl"), "--at", "1000", "--out", str(cell / "g.png")]) == 2
    assert "error: --at: expected a time within the log's frames (0.00.." in capsys.readouterr().err
    assert not (cell / "g.png").exists()


def test_a_name_that_sanitises_to_nothing_is_refused(cell: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["learn", str(cell / "teach.jsonl"), "--library", str(cell / "lib2"), "--name", "!!!"]) == 2
    assert "error: --name: expected a skill name with at least one letter or digit, found '!!!'" in (
        capsys.readouterr().err
    )


def test_more_names_than_segments_warns(cell: Path, capsys: pytest.CaptureFixture[str]) -> None:
    names = [a for i in range(6) for a in ("--name", f"s{i}")]
    assert main(["learn", str(cell / "teach.jsonl"), "--library", str(cell / "lib2"), *names]) == 0
    assert "6 --name given for 4 segment(s); unused: s4, s5" in capsys.readouterr().err


def test_json_output_is_one_document_with_the_fields_of_the_files(
    cell: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _plan(cell, FACTS, "--json", "--quiet") == 0
    captured = capsys.readouterr()
    answer = json.loads(captured.out)
    on_disk = json.loads((cell / "out" / "plan.json").read_text())
    assert answer["status"] == "solved" and answer["steps"] == on_disk["steps"] and captured.err == ""
    assert main(["show", "--library", str(cell / "lib"), "--json"]) == 0
    shown = json.loads(capsys.readouterr().out)
    assert sorted(s["name"] for s in shown["skills"]) == sorted(
        p.stem for p in (cell / "lib" / "skills").glob("*.json")
    )
    learn = ["learn", str(cell / "teach.jsonl"), "--library", str(cell / "lib"), "--json"]
    assert main(learn) == 0
    learned = json.loads(capsys.readouterr().out)
    assert {item["outcome"] for item in learned["learned"]} == {"replaced"}


def test_results_go_to_stdout_and_notes_to_stderr(cell: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert _plan(cell, FACTS) == 0
    captured = capsys.readouterr()
    assert "validated:" in captured.out and "wrote" not in captured.out
    assert "wrote" in captured.err
    assert _plan(cell, FACTS, "-q") == 0
    assert capsys.readouterr().err == ""


def test_a_command_loads_only_its_own_module_so_show_starts_without_physics_or_a_web_server() -> None:
    probe = (
        "import sys\n"
        "from onedemo.cli import main\n"
        "try:\n"
        "    main(['show', '--help'])\n"
        "except SystemExit:\n"
        "    pass\n"
        "print(sorted(m for m in ('mujoco', 'fastapi', 'uvicorn', 'distributed', 'cv2') if m in sys.modules))\n"
    )
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, check=True)
    assert done.stdout.splitlines()[-1] == "[]"
