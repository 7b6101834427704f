"""cell.yaml: the built-in cell is a file like any other; every field is checked with file:line:field."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from onedemo.codegen.cell import CellError, GripperIO, default_cell, load_cell
from onedemo.codegen.drl import drl_helpers
from onedemo.codegen.urscript import urscript_helpers

BUILTIN = Path(__file__).parents[2] / "src" / "onedemo" / "data" / "cell.yaml"


def test_the_built_in_cell_is_the_packaged_file_and_keeps_todays_wiring() -> None:
    cell = default_cell()
    assert cell == dataclasses.replace(load_cell(BUILTIN), source=cell.source)
    assert (cell.gripper.close_channel, cell.gripper.open_channel, cell.gripper.settle_s) == (1, 2, 0.5)
    assert cell.robot_model == "m0609" and cell.limits.linear_speed_m_s == 0.4
    assert cell.workspace.contains((0.4, 0.0, 0.1)) and not cell.workspace.contains((5.0, 0.0, 0.1))


def _write(tmp_path: Path, old: str, new: str) -> Path:
    text = BUILTIN.read_text()
    assert old in text
    path = tmp_path / "cell.yaml"
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("format: onedemo-cell", "format: other", r"cell.yaml:3: field 'format': expected 'onedemo-cell'"),
        ("  model: m0609", "  model: 'm0609\\nwait(30)'", r"cell.yaml:6: field 'robot.model': expected letters"),
        ("  name: onedemo_tcp", "  name: 'x\")'", r"cell.yaml:8: field 'tcp.name': expected letters, digits and _"),
        (
            "{output: 1, active: high}",
            "{output: 9, active: high}",
            r"cell.yaml:11: field 'gripper.close.output': expected an output from 1 to 7",
        ),
        (
            "{output: 2, active: high}",
            "{output: 2, active: sideways}",
            r"cell.yaml:12: field 'gripper.open.active': expected 'high' or 'low'",
        ),
        (
            "{output: 2, active: high}",
            "{output: 1, active: high}",
            r"cell.yaml:12: field 'gripper.open': expected an output other",
        ),
        ("  settle_s: 0.5", "  settle_s: -1", r"cell.yaml:13: field 'gripper.settle_s': expected a positive number"),
        (
            "  linear_speed_m_s: 0.4",
            "  linear_speed_m_s: .nan",
            r"cell.yaml:15: field 'limits.linear_speed_m_s': expected a positive number",
        ),
        (
            "  linear_speed_m_s: 0.4",
            "  linear_speed_m_s: 99",
            r"cell.yaml:15: field 'limits.linear_speed_m_s': expected at most 5.0",
        ),
        (
            "  max: [1.0, 1.0, 1.5]",
            "  max: [1.0, -2.0, 1.5]",
            r"cell.yaml:\d+: field 'workspace.max': expected max above min",
        ),
        ("  offset: [0.0, 0.0, 0.15, 0.0, 0.0, 0.0, 1.0]", "  offset: [0, 0, 0]", r"cell.yaml:9: field 'tcp.offset'"),
        ("limits:", "limits: 3\nignored:", r"cell.yaml:14: field 'limits': expected a mapping"),
    ],
)
def test_a_bad_field_is_one_line_naming_file_line_and_field(tmp_path: Path, old: str, new: str, message: str) -> None:
    with pytest.raises(CellError, match=message) as caught:
        load_cell(_write(tmp_path, old, new))
    assert "\n" not in str(caught.value)


def test_polarity_gives_the_levels_of_both_programs(tmp_path: Path) -> None:
    cell = load_cell(_write(tmp_path, "{output: 1, active: high}", "{output: 3, active: low}"))
    assert cell.gripper == GripperIO(3, 2, 0.5, close_active_high=False)
    drl = drl_helpers(cell.gripper)
    assert "def gripper_close():\n    set_digital_output(2, 0)\n    set_digital_output(3, 0)\n" in drl
    assert "def gripper_open():\n    set_digital_output(3, 1)\n    set_digital_output(2, 1)\n" in drl
    assert "  set_standard_digital_out(3, False)" in urscript_helpers(cell.gripper)
