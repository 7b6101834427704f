import json
from pathlib import Path

import pytest

from onedemo.cli import main
from onedemo.study.markdown import format_markdown


@pytest.mark.slow
def test_a_quick_study_writes_a_consistent_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "study"
    code = main(
        [
            "study",
            "--out",
            str(out),
            "--volunteers",
            "3",
            "--variants",
            "default,paper,split",
            "--jobs",
            "1",
            "--planner",
            "pyperplan",
            "--json",
        ]
    )
    assert code == 0
    report = json.loads((out / "report.json").read_text())
    printed = capsys.readouterr()
    assert json.loads(printed.out) == report  # --json: report.json on stdout, and nothing else there
    assert "planner: pyperplan (optimal, A* with LM-cut)" in printed.err
    overall = report["overall"]
    assert overall["problems"] == 3 * (3 * 3 - 3)
    for key in ("planning_success", "plan_valid", "execution_success"):
        assert 0.0 <= overall[key] <= 1.0
    assert overall["execution_success"] <= overall["plan_valid"] <= overall["planning_success"]
    assert [d["volunteer"] for d in report["domains"]] == [1, 2, 3]
    assert set(report["ablations"]) == {"default", "paper", "split"}
    assert overall["method"] == "default"  # the headline is the default method; the paper's rules an ablation
    # the default method's targets: every plan it finds is valid and executes, and it plans up to the ceiling
    assert overall["planning_success"] == pytest.approx(overall["ceiling"])
    assert overall["plan_valid"] == overall["planning_success"]
    assert overall["execution_success_closed_loop"] == overall["planning_success"]
    assert len(report["failures"]) == round(overall["problems"] * (1 - overall["execution_success"]))
    for failure in report["failures"]:
        assert failure["reason"], failure  # every counted failure is explained
        if failure["planned"] and not failure["executed_closed_loop"]:
            assert failure["closed_loop_reason"], failure
        if not failure["planned"]:  # the learned domain misses only what the reference model misses too
            assert failure["reference"].startswith("the reference model agrees: without unstack"), failure
    # closed loop (frames re-measured before each skill) is measured for both variants
    assert 0.0 <= overall["execution_success_closed_loop"] <= overall["planning_success"]
    # no domain plans more than the reference model allows with the kinds of skill it was taught
    for domain in report["domains"]:
        assert domain["planning_success"] <= domain["ceiling"] <= domain["best_case"]
        assert set(domain["reference_actions"]) <= {"pick", "place", "stack", "unstack"}
    assert overall["planning_success"] <= overall["ceiling"] <= 1.0
    assert overall["planner"] == "pyperplan (optimal)"
    # the non-atomic volunteer's world-frame skills, and the split that gives each part its frame
    assert report["non_atomic"]["split"]["plans_with_non_atomic_steps"] == 0
    assert (out / "report.md").read_text().startswith("# onedemo study")
    # report.md is a function of report.json alone: rendering the reloaded JSON gives the same bytes
    assert format_markdown(report) == (out / "report.md").read_text()
    assert (out / "volunteers.png").read_bytes().startswith(b"\x89PNG")
    assert (out / "ablations.png").read_bytes().startswith(b"\x89PNG")


def test_a_study_with_an_unknown_variant_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["study", "--out", str(tmp_path), "--variants", "paper,magic"]) == 2
    assert "expected variants among" in capsys.readouterr().err
