"""Nothing learned from nothing: a segment that changes no relation is refused, and an old such skill is harmless."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from onedemo.app.learn import NOTHING_LEARNED, learn_into_library
from onedemo.app.scenarios import scene_of
from onedemo.cli import main
from onedemo.demo.log import read_log, write_log
from onedemo.demo.log_codec import Event, Record
from onedemo.library import load_library
from onedemo.planning.options import PlanOptions
from onedemo.planning.planners import get_planner
from onedemo.planning.session import build_task, plan_scenes
from onedemo.planning.task import PlanStatus
from onedemo.scene.cells import paper_cell
from onedemo.scene.model import Observation
from pendant.driver import Api

GOAL = "(is_occupying_spot red spot_2) (is_stacked_on green yellow)"


def _with_an_idle_segment(paper_log: Path) -> Path:
    """The paper's log, then a start/stop segment in which nothing moves (its start event's line is returned too)."""
    log = read_log(paper_log)
    last = next(r for r in reversed(log.records) if isinstance(r, Observation))
    t = last.t_s
    idle: list[Record] = [Event(t + 0.5, "start")]
    idle += [dataclasses.replace(last, t_s=t + 0.5 + k / 10) for k in range(1, 6)]
    path = paper_log.parent / "idle.jsonl"
    write_log(path, log.header, [*log.records, *idle, Event(t + 1.5, "stop")])
    return path


def _start_lines(path: Path) -> list[int]:
    lines = path.read_text().splitlines()
    return [i for i, line in enumerate(lines, start=1) if '"start"' in line and '"event"' in line]


def test_learn_refuses_the_idle_segment_in_one_line_and_still_learns_the_others(
    paper_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = _with_an_idle_segment(paper_log)
    library = tmp_path / "lib"
    assert main(["learn", str(log), "--library", str(library)]) == 2
    captured = capsys.readouterr()
    errors = [line for line in captured.err.splitlines() if line.startswith("error:")]
    assert errors == [f"error: {log}:{_start_lines(log)[-1]}: {NOTHING_LEARNED}"]
    assert "Traceback" not in captured.err
    assert sorted(s.name for s in load_library(library).skills) == [
        "pick_cube_from_spot",
        "place_cube_on_spot",
        "stack_cube_on_cube",
        "unstack_cube_from_cube",
    ]
    assert all(s.effects for s in load_library(library).skills)
    assert "(:effect (and)" not in (library / "domain.pddl").read_text()


def test_the_pendant_answers_an_empty_demonstration_with_422_and_keeps_no_log(api: Api, library: Path) -> None:
    for moves in ([], [{"dx": 0.02}]):  # start then stop; a jog that changes no relation
        api.post("/api/segment/start")
        for body in moves:
            api.post("/api/jog", body)
        answer = api.client.post("/api/segment/stop", headers=api.headers)
        assert answer.status_code == 422, answer.text
        assert answer.json()["error"] == NOTHING_LEARNED
        assert api.get("/api/state")["recording"] is False
    assert api.get("/api/library")["skills"] == []
    assert list((library / "logs").glob("*.jsonl")) == []


def _old_library_with_an_effectless_skill(paper_log: Path, tmp_path: Path) -> Path:
    """A library as an older onedemo wrote it: the four skills and one ``skill`` with ``:effect (and)``."""
    library = tmp_path / "old"
    learn_into_library([paper_log], library)
    record = json.loads((library / "skills" / "pick_cube_from_spot.json").read_text())
    record["name"] = "skill"
    record["effects"] = []
    (library / "skills" / "skill.json").write_text(json.dumps(record, indent=2))
    load_library(library)  # still a readable library
    return library


def test_an_old_effectless_skill_no_longer_breaks_planning_and_show_flags_it(
    paper_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    library = _old_library_with_an_effectless_skill(paper_log, tmp_path)
    skills = load_library(library).skills
    assert any(not s.effects for s in skills)
    init = scene_of(*paper_cell(), "<built-in cell>")
    goal = "(is_holding gripper red)"
    report = plan_scenes(skills, init, goal_facts=goal, options=PlanOptions("fast-downward", timeout_s=60))
    assert report.is_solved, report.reason
    assert "(:action skill" not in report.task.domain_pddl
    assert main(["show", str(library)]) == 0
    out = capsys.readouterr().out
    flagged = out.split("skill  (")[1] if "skill  (" in out else out
    assert "changes nothing" in flagged and "teach it again or delete it" in flagged


def _without_effect(domain: str, action: str) -> str:
    """The domain with ``action``'s effect emptied to ``(and)``, as an older onedemo wrote an effect-less skill."""
    start = domain.index(":effect", domain.index(f"(:action {action}")) + len(":effect ")
    depth = 0
    for end, char in enumerate(domain[start:], start=start):
        depth += {"(": 1, ")": -1}.get(char, 0)
        if depth == 0:
            return domain[:start] + "(and)" + domain[end + 1 :]
    raise AssertionError(f"no effect of {action} in the domain")


def test_a_planners_internal_error_names_its_own_message_and_the_skill(paper_log: Path, tmp_path: Path) -> None:
    library = tmp_path / "lib"
    learn_into_library([paper_log], library)
    init = scene_of(*paper_cell(), "<built-in cell>")
    task, _, _ = build_task(load_library(library).skills, init, goal_facts="(is_holding gripper red)")
    broken = dataclasses.replace(task, domain_pddl=_without_effect(task.domain_pddl, "pick_cube_from_spot"))
    result = get_planner("fast-downward").solve(broken, 60)
    assert result.status == PlanStatus.ERROR
    assert "INTERNAL_ERROR" in result.reason and "the planner said:" in result.reason
    assert "'pick_cube_from_spot'" in result.reason and "\n" not in result.reason
