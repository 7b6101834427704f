"""The study's size variant: skills taught on 5 cm cubes execute every planned task with 3 and 7 cm parts."""

from __future__ import annotations

from pathlib import Path

from onedemo.app.sizes import run_sizes, sizes_markdown


def test_parts_of_3_and_7_cm_execute_every_planned_task_pressed_into_nothing_and_moving_nothing_else(
    tmp_path: Path,
) -> None:
    rows = run_sizes(tmp_path, n=2, seed=1, sizes=(0.03, 0.07))
    for row in rows:
        assert row.planned == row.tasks > 0
        assert row.executed == row.planned, row.failures
        assert row.penetration_mm <= 1.0
        assert row.collateral_mm <= 5.0
    text = sizes_markdown(rows)
    assert "| 3 cm | 2 | 2 | 2 |" in text and "| 7 cm | 2 | 2 | 2 |" in text


def test_a_part_held_between_two_steps_is_gripped_not_pressed_into_another(tmp_path: Path) -> None:
    # among these tasks a pick and a place are two steps: between them the jaws squeeze the part (about 1.4 mm
    # deep in MuJoCo's soft contacts), which is the grip; no part is pressed into another or into the table
    (row,) = run_sizes(tmp_path, n=3, seed=0, sizes=(0.05,))
    assert row.executed == row.planned == row.tasks > 0, row.failures
    assert row.penetration_mm <= 1.0
