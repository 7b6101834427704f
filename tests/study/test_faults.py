"""The study's fault table: per kind, from the faulted runs; a report without faults is exactly as before."""

from __future__ import annotations

import json
from pathlib import Path

from onedemo.frozen import FrozenMap
from onedemo.geometry import Pose
from onedemo.scene.files import Scene
from onedemo.scene.model import Observation
from onedemo.study.arrangement import arrangement_from, arrangement_of, scene_of
from onedemo.study.markdown import format_markdown
from onedemo.study.report_data import fault_report
from onedemo.study.results import FaultOutcome

SEED0 = Path(__file__).parents[2] / "docs" / "study-seed0"


def _runs() -> list[FaultOutcome]:
    return [
        FaultOutcome(
            "slip",
            1,
            4,
            injected=True,
            reached=True,
            executed_steps=5,
            replanned_steps=3,
            over_optimal=0,
            recoveries=1,
            detected="slip",
            recovery_sim_s=12.0,
            injected_step=2,
        ),
        FaultOutcome(
            "slip",
            2,
            2,
            injected=True,
            reached=True,
            executed_steps=2,
            replanned_steps=1,
            over_optimal=1,
            recoveries=1,
            detected="slip",
            recovery_sim_s=6.0,
            injected_step=1,
        ),
        FaultOutcome(
            "topple",
            3,
            4,
            injected=True,
            no_plan=True,
            executed_steps=1,
            recoveries=1,
            detected="topple",
            reason="no plan from the observed scene: 'red' stands on no spot",
            injected_step=2,
        ),
        FaultOutcome("topple", 4, 2, injected=False),
    ]


def test_the_fault_report_counts_each_kind_over_the_runs_where_the_fault_fired() -> None:
    report = fault_report(_runs())
    slip, topple = report["kinds"]["slip"], report["kinds"]["topple"]
    assert (slip["runs"], slip["injected"], slip["reached"], slip["goal_rate"]) == (2, 2, 2, 1.0)
    assert (slip["extra_steps_mean"], slip["extra_steps_max"]) == (0.5, 1)
    assert slip["recovery_sim_s_mean"] == 9.0 and slip["false_successes"] == 0
    assert (slip["over_optimal_mean"], slip["over_optimal_max"], slip["over_optimal_runs"]) == (0.5, 1, 1)
    assert (topple["runs"], topple["injected"], topple["reached"], topple["no_plan"]) == (2, 1, 0, 1)
    assert topple["goal_rate"] == 0.0 and topple["extra_steps_mean"] is None
    assert report["failures"] == [
        {
            "kind": "topple",
            "seed": 3,
            "planned_steps": 4,
            "step": 2,
            "detected": "topple",
            "reason": "no plan from the observed scene: 'red' stands on no spot",
        }
    ]


def test_the_markdown_gains_the_fault_table_only_when_the_report_has_faults() -> None:
    report = json.loads((SEED0 / "report.json").read_text(encoding="utf-8"))
    assert "faults" not in report
    plain = format_markdown(report)
    assert plain == (SEED0 / "report.md").read_text(encoding="utf-8")  # byte-identical without --faults
    report["faults"] = fault_report(_runs())
    text = format_markdown(report)
    assert "## Recovering from faults (default method, 2 valid programs" in text
    assert "| slip | 2 | 2 | 2 (100.0%) | 0 | 0 | 0 | 0.50 / 1 | 1, 1 | 9.0 / 12.0 s | slip 2 |" in text
    assert "| topple | 2 | 1 | 0 (0.0%) | 0 | 1 | 0 | n/a | n/a | n/a | topple 1 |" in text
    before_images = plain.index("\n![per volunteer]")
    assert text.startswith(plain[:before_images])  # appended after the failures, before the plots
    assert text.endswith(plain[before_images:])


def test_an_arrangement_is_read_back_from_its_scene_and_a_cube_on_nothing_is_none() -> None:
    arrangement = arrangement_from({"spot_1": ["yellow", "green"], "spot_3": ["red"]}, ["spot_1", "spot_2", "spot_3"])
    scene = scene_of(arrangement)
    assert arrangement_of(scene) == arrangement
    poses = dict(scene.observation.poses)
    poses["red"] = Pose((0.55, 0.3, 0.025))  # on the table, off every spot
    moved = Scene(scene.source, scene.header, Observation(0.0, FrozenMap(poses), False))
    assert arrangement_of(moved) is None
