"""The default search: the shortest plan when it is cheap, the first plan found with a note when it is not."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from onedemo.cli import main
from onedemo.planning import session
from onedemo.planning.options import PlanOptions
from onedemo.planning.session import plan_scenes
from onedemo.scene.files import write_scene
from planning.tabletop import paper_scenes, teach

TOWER_FROM, TOWER_TO = 0, 3
"""The paper's cell (green on yellow on spot_1, red on spot_2) to the tower yellow/red/green on spot_2: lama-first
plans 18 steps, 10 suffice."""


@pytest.fixture
def cell(tmp_path: Path) -> Path:
    teach(tmp_path)
    _, scenes = paper_scenes()
    write_scene(tmp_path / "now.json", scenes[TOWER_FROM])
    write_scene(tmp_path / "want.json", scenes[TOWER_TO])
    return tmp_path


def _plan(cell: Path, *more: str) -> int:
    args = ["plan", "--library", str(cell / "lib"), "--init", str(cell / "now.json"), "--goal", str(cell / "want.json")]
    return main([*args, "--out", str(cell / "out"), *more])


def _plan_json(cell: Path) -> dict[str, object]:
    document: dict[str, object] = json.loads((cell / "out" / "plan.json").read_text())
    return document


def test_by_default_the_plan_is_the_shortest_and_the_folder_says_so(
    cell: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _plan(cell) == 0
    out = capsys.readouterr().out
    assert "plan of 10 steps by fast-downward (optimal, A* with LM-cut), validated:" in out
    document = _plan_json(cell)
    assert document["search"] == "optimal" and "search_note" not in document
    assert len(document["steps"]) == 10  # type: ignore[arg-type]


def test_satisficing_forces_the_first_plan_found(cell: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert _plan(cell, "--satisficing") == 0
    assert "plan of 18 steps by fast-downward (satisficing, lama-first), validated:" in capsys.readouterr().out
    assert _plan_json(cell)["search"] == "satisficing"


def test_optimal_and_satisficing_exclude_each_other(cell: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        _plan(cell, "--optimal", "--satisficing")
    assert exit_.value.code == 2
    assert "not allowed with argument --optimal" in capsys.readouterr().err


def test_when_the_optimal_budget_runs_out_the_first_plan_found_comes_with_a_note(
    cell: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(session, "OPTIMAL_BUDGET_S", 0.001)  # no search ends that soon
    assert _plan(cell) == 0
    captured = capsys.readouterr()
    assert "plan of 18 steps by fast-downward (satisficing, lama-first), validated:" in captured.out
    note = (
        "the search for a shortest plan ran out of its 0.001 s budget, so this is the first plan a "
        "satisficing search found: it may have more steps than needed"
    )
    assert f"note: {note} (--optimal waits for the shortest one)" in captured.err
    document = _plan_json(cell)
    assert document["search"] == "satisficing" and document["search_note"] == note


def test_a_task_the_optimal_search_proves_unsolvable_is_not_searched_again(tmp_path: Path) -> None:
    skills = teach(tmp_path, unstack=False)  # green can never leave yellow
    _, scenes = paper_scenes()
    report = plan_scenes(skills, scenes[0], scenes[1], options=PlanOptions("fast-downward-driver"))
    assert report.status == "unsolvable"
    assert report.result.optimal and report.result.note == ""
