"""``onedemo learn-traces`` end to end: errors as one line with exit 2, and domains that plan safely."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from onedemo.cli import main

DATA = Path(__file__).parents[1] / "data" / "traces"
MICONIC = DATA / "miconic"
TPP = DATA / "tpp"


def miconic_args(out: Path, *extra: str) -> list[str]:
    return [
        "learn-traces",
        str(MICONIC / "0_miconic_traj"),
        str(MICONIC / "3_miconic_traj"),
        "--problems",
        str(MICONIC / "0_miconic_prob.pddl"),
        str(MICONIC / "3_miconic_prob.pddl"),
        "--signature",
        str(MICONIC / "domain.pddl"),
        "--out",
        str(out),
        *extra,
    ]


def test_miconic_learns_every_operator_in_label_order(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "domain.pddl"
    assert main(miconic_args(out, "--json")) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [a["name"] for a in doc["actions"]] == ["board", "depart", "up", "down"]  # the signature's order
    board = next(a for a in doc["actions"] if a["name"] == "board")
    assert board["parameters"] == [["f", "floor"], ["p", "passenger"]]
    assert "labelled-objects" in board["rules"]
    text = out.read_text(encoding="utf-8")
    assert "(:action board\n    :parameters (?f - floor ?p - passenger)" in text
    assert "(lift_at ?f)" in text and "(origin ?p ?f)" in text


def test_the_output_is_byte_stable(tmp_path: Path) -> None:
    a, b = tmp_path / "a.pddl", tmp_path / "b.pddl"
    assert main(miconic_args(a, "-q")) == 0
    assert main(miconic_args(b, "-q")) == 0
    assert a.read_bytes() == b.read_bytes()


def test_no_inequalities_leaves_them_out(tmp_path: Path) -> None:
    with_them, without = tmp_path / "a.pddl", tmp_path / "b.pddl"
    assert main(miconic_args(with_them, "-q")) == 0
    assert main(miconic_args(without, "-q", "--no-inequalities")) == 0
    assert "(not (= ?f1 ?f2))" in with_them.read_text(encoding="utf-8")
    assert "(= " not in without.read_text(encoding="utf-8")


def test_tpp_keeps_a_repeated_object_only_where_equal(tmp_path: Path) -> None:
    out = tmp_path / "tpp.pddl"
    args = ["learn-traces", str(TPP / "0_tpp_traj"), "--problems", str(TPP / "0_tpp_prob.pddl"), "--out", str(out)]
    assert main([*args, "--signature", str(TPP / "domain.pddl"), "-q"]) == 0
    text = out.read_text(encoding="utf-8")
    assert "(= ?l1 ?l3) (= ?l2 ?l4)" in text
    assert ":equality" in text
    assert main([*args, "--method", "paper", "-q"]) == 0  # without a signature: types from the problem
    paper = out.read_text(encoding="utf-8")
    assert "method paper" in paper
    assert paper.count("(= ?") == paper.count("(not (= ?")  # inequalities only, never a kept equality


def test_the_learned_miconic_domain_plans_validly_under_the_true_domain(tmp_path: Path) -> None:
    from unified_planning.engines import PlanGenerationResultStatus, ValidationResultStatus
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import OneshotPlanner, PlanValidator, get_environment

    get_environment().credits_stream = None
    out = tmp_path / "domain.pddl"
    assert main(miconic_args(out, "-q")) == 0
    problem_path = str(MICONIC / "solving_3_miconic_prob.pddl")
    learned = PDDLReader().parse_problem(str(out), problem_path)
    with OneshotPlanner(name="fast-downward") as planner:
        result = planner.solve(learned)
    assert result.status in (PlanGenerationResultStatus.SOLVED_SATISFICING, PlanGenerationResultStatus.SOLVED_OPTIMALLY)
    plan_file = tmp_path / "plan.txt"
    plan_file.write_text(
        "".join(f"({a.action.name} {' '.join(str(p) for p in a.actual_parameters)})\n" for a in result.plan.actions)
    )
    truth = PDDLReader().parse_problem(str(MICONIC / "domain.pddl"), problem_path)
    plan = PDDLReader().parse_plan(truth, str(plan_file))
    with PlanValidator(problem_kind=truth.kind) as validator:
        assert validator.validate(truth, plan).status == ValidationResultStatus.VALID


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "onedemo", "learn-traces", *args],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
    )


def test_a_bad_trajectory_is_one_line_and_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad_traj"
    bad.write_text("(:trajectory\n(:state (lift_at f0))\n(:action (up f0 f1)\n", encoding="utf-8")
    done = run_cli(str(bad), "--problems", str(MICONIC / "0_miconic_prob.pddl"), "--out", str(tmp_path / "d.pddl"))
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1
    assert done.stderr.startswith(f"error: {bad}:3: expected a ')'")
    assert not (tmp_path / "d.pddl").exists()


def test_a_missing_problem_is_one_line_and_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / "nope.pddl"
    code = main(
        ["learn-traces", str(MICONIC / "0_miconic_traj"), "--problems", str(missing), "--out", str(tmp_path / "d")]
    )
    assert code == 2
    err = capsys.readouterr().err
    assert err.splitlines() == [f"error: {missing}:0: expected a readable file, found No such file or directory"]


def test_a_wrong_number_of_problems_is_one_line_and_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    problems = [str(MICONIC / "0_miconic_prob.pddl"), str(MICONIC / "3_miconic_prob.pddl")]
    code = main(
        ["learn-traces", str(MICONIC / "0_miconic_traj"), "--problems", *problems, "--out", str(tmp_path / "d")]
    )
    assert code == 2
    assert capsys.readouterr().err == "error: --problems: expected one problem per trajectory (1) or one, found 2\n"


def test_a_signature_without_the_label_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = ["learn-traces", str(MICONIC / "0_miconic_traj"), "--problems", str(MICONIC / "0_miconic_prob.pddl")]
    code = main([*args, "--signature", str(TPP / "domain.pddl"), "--out", str(tmp_path / "d")])
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {MICONIC / '0_miconic_traj'}:5: expected an action of {TPP / 'domain.pddl'}")
    assert err.count("\n") == 1
