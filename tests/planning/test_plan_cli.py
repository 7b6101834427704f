"""``onedemo plan`` end to end: output folder, exit codes, diagnosis, goal facts, awkward names."""

from __future__ import annotations

import argparse
import ast
import json
import sys
from pathlib import Path

import pytest

from onedemo.app.learn import learn_into_library
from onedemo.cli import plan as plan_command
from onedemo.codegen.drl import GRASP_FAILED
from onedemo.demo.log import write_log
from onedemo.demo.synthetic import KinematicTeacher
from onedemo.errors import InputError, error_line
from onedemo.frozen import FrozenMap
from onedemo.geometry import TOOL_DOWN, Pose
from onedemo.names import PDDL_KEYWORDS
from onedemo.scene.files import write_scene
from onedemo.scene.model import Header, Node
from planning.tabletop import ARRANGEMENTS, SPOTS, arrangement_scene, paper_scenes, teach
from planning.val import val_accepts


def main(argv: list[str]) -> int:
    """``onedemo plan`` as :func:`onedemo.cli.main` runs it (without importing the other subcommands)."""
    assert argv[0] == "plan"
    parser = argparse.ArgumentParser()
    plan_command.add_arguments(parser)
    try:
        return plan_command.run(parser.parse_args(argv[1:]))
    except InputError as err:
        print(f"error: {error_line(err)}", file=sys.stderr)
        return 2


def _scenes(folder: Path, init: int, goal: int) -> tuple[Path, Path]:
    _, scenes = paper_scenes()
    write_scene(folder / "now.json", scenes[init])
    write_scene(folder / "want.json", scenes[goal])
    return folder / "now.json", folder / "want.json"


def test_plan_writes_the_output_folder_and_exits_0(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    teach(tmp_path)
    now, want = _scenes(tmp_path, 0, 4)
    out = tmp_path / "run1"
    code = main(
        ["plan", "--library", str(tmp_path / "lib"), "--init", str(now), "--goal", str(want), "--out", str(out)]
    )
    assert code == 0
    names = {p.name for p in out.iterdir()}
    assert {"problem.pddl", "plan.txt", "plan.json", "program.drl", "program.script", "init.json", "goal.json"} <= names
    assert "planner.log" in names and "diagnosis.txt" not in names
    steps = json.loads((out / "plan.json").read_text())["steps"]
    lines = (out / "plan.txt").read_text().splitlines()
    assert len(steps) == len(lines) > 0
    assert lines[0] == "(unstack_cube_from_cube o-gripper green yellow)"
    contract = steps[0].pop("contract")
    assert steps[0] == {"skill": "unstack_cube_from_cube", "args": ["gripper", "green", "yellow"], "pddl": lines[0]}
    assert contract["parameters"] == [["gripper", "gripper"], ["cube1", "cube"], ["cube2", "cube"]]
    assert "(is_stacked_on ?cube1 ?cube2)" in contract["preconditions"]
    assert "(not (is_stacked_on ?cube1 ?cube2))" in contract["effects"]
    assert contract["inequalities"] == [["cube1", "cube2"]]
    ast.parse((out / "program.drl").read_text())
    assert val_accepts(
        tmp_path / "val", (out / "domain.pddl").read_text(), (out / "problem.pddl").read_text(), "\n".join(lines)
    )
    printed = capsys.readouterr().out
    assert "1. unstack_cube_from_cube('gripper', 'green', 'yellow')" in printed


def test_a_library_without_unstack_exits_1_with_the_diagnosis(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    teach(tmp_path, unstack=False)
    now, want = _scenes(tmp_path, 0, 1)  # green must come off yellow
    out = tmp_path / "run"
    out.mkdir()
    (out / "plan.txt").write_text("(stale)\n")
    code = main(
        ["plan", "--library", str(tmp_path / "lib"), "--init", str(now), "--goal", str(want), "--out", str(out)]
    )
    assert code == 1
    err = capsys.readouterr().err
    assert "no taught skill makes a stacked cube clear from the top — demonstrate taking a cube off another one" in err
    assert "PDDL: no action adds (is_clear_from_top yellow)" in err
    assert not (out / "plan.txt").exists(), "a stale plan must not survive a run without a plan"
    assert "clear from the top" in (out / "diagnosis.txt").read_text()


def test_goal_facts_are_checked_against_the_domain(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    teach(tmp_path)
    now, _ = _scenes(tmp_path, 1, 0)
    base = ["plan", "--library", str(tmp_path / "lib"), "--init", str(now), "--out", str(tmp_path / "o")]
    assert main([*base, "--goal-facts", "(is_stacked_on red green)"]) == 0
    assert (tmp_path / "o" / "plan.txt").read_text().splitlines()[-1] == "(stack_cube_on_cube o-gripper red green)"
    assert main([*base, "--goal-facts", "(is_on red green)"]) == 2
    assert "error: --goal-facts: expected a predicate of the domain" in capsys.readouterr().err
    assert main([*base, "--goal-facts", "(is_stacked_on red blue)"]) == 2
    assert "found 'blue'" in capsys.readouterr().err
    assert main([*base, "--goal-facts", "(is_stacked_on red spot_1)"]) == 2
    assert "expected an argument of type item, found 'spot_1' of type spot" in capsys.readouterr().err
    assert main([*base, "--goal-facts", "(and (not (is_occupying_spot red spot_2)) (is_holding gripper red))"]) == 0


@pytest.mark.parametrize(
    "facts", ["(" * 10_000 + ")" * 10_000, "(not " * 10_000 + "(is_stacked_on red green)" + ")" * 10_000]
)
def test_goal_facts_nested_ten_thousand_deep_are_one_line_of_bad_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], facts: str
) -> None:
    teach(tmp_path)
    now, _ = _scenes(tmp_path, 1, 0)
    argv = ["plan", "--library", str(tmp_path / "lib"), "--init", str(now), "--out", str(tmp_path / "o")]
    assert main([*argv, "--goal-facts", facts]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --goal-facts: expected facts nested at most 64 parentheses deep")
    assert err.count("\n") == 1


def test_no_goal_at_all_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    teach(tmp_path)
    now, _ = _scenes(tmp_path, 1, 0)
    assert main(["plan", "--library", str(tmp_path / "lib"), "--init", str(now), "--out", str(tmp_path / "o")]) == 2
    assert "expected a goal scene or goal facts" in capsys.readouterr().err


WEIRD = ("my cube", 'say "hi"', "café ☕", "and", "object", "o-x")


def test_names_with_spaces_quotes_unicode_and_keywords_never_break_pddl_or_code(tmp_path: Path) -> None:
    assert {"and", "object"} <= PDDL_KEYWORDS
    size = (0.05, 0.05, 0.05)
    spots = {WEIRD[3]: (0.40, -0.15), WEIRD[4]: (0.40, 0.0), WEIRD[5]: (0.40, 0.15)}
    nodes = [Node("gripper", "gripper")]
    nodes += [Node(name, "my block", size) for name in WEIRD[:3]]
    nodes += [Node(name, "spot", (0.08, 0.08, 0.0)) for name in spots]
    fixed = {name: Pose((x, y, 0.0)) for name, (x, y) in spots.items()}
    header = Header(0.0, tuple(nodes), FrozenMap(fixed))
    a, b, c = WEIRD[:3]
    poses = {"gripper": Pose((0.3, 0.0, 0.3), TOOL_DOWN), **fixed}
    poses |= {a: Pose((0.40, -0.15, 0.025)), b: Pose((0.40, 0.0, 0.025)), c: Pose((0.40, -0.15, 0.075))}
    teacher = KinematicTeacher(header, poses)
    teacher.pick(c)
    teacher.place(WEIRD[5])
    teacher.pick(b)
    teacher.place(c)
    teacher.pick(b)
    teacher.place(a)
    write_log(tmp_path / "teach.jsonl", header, teacher.records)
    learn_into_library([tmp_path / "teach.jsonl"], tmp_path / "lib")
    spot_poses = {name: fixed[name] for name in spots}
    init = arrangement_scene(header, spot_poses, [(a, c), (b,), ()])
    goal = arrangement_scene(header, spot_poses, [(), (b, a), (c,)])
    write_scene(tmp_path / "i.json", init)
    write_scene(tmp_path / "g.json", goal)
    for planner in ("fast-downward", "pyperplan"):
        out = tmp_path / planner
        argv = ["plan", "--library", str(tmp_path / "lib"), "--init", str(tmp_path / "i.json")]
        assert main([*argv, "--goal", str(tmp_path / "g.json"), "--out", str(out), "--planner", planner]) == 0
        plan = (out / "plan.txt").read_text()
        assert val_accepts(
            tmp_path / f"val-{planner}", (out / "domain.pddl").read_text(), (out / "problem.pddl").read_text(), plan
        )
        args = {arg for step in json.loads((out / "plan.json").read_text())["steps"] for arg in step["args"]}
        assert {a, b, c} <= args
        for name in ("program.drl", "program.script", "plan.txt", "problem.pddl", "domain.pddl"):
            text = (out / name).read_text()
            assert text.isascii(), name
            literals = [f'"{GRASP_FAILED}"', '"onedemo_gripper"', '"onedemo_tcp"']  # the only literals: the cell's
            for literal in literals:  # names and the grasp check's message, none of the user's names
                text = text.replace(literal, "")
            assert '"' not in text.replace("`onedemo plan`", ""), name
        ast.parse((out / "program.drl").read_text())
    assert len(ARRANGEMENTS) == 8 and len(SPOTS) == 3
