"""Between skills the program lifts the gripper above anything the cell can hold, then moves across."""

from pathlib import Path

from onedemo.codegen.program import program_from_plan, transit_height
from onedemo.demo.log import read_log
from onedemo.demo.segment import segments
from onedemo.planning.options import PlanOptions
from onedemo.planning.session import plan_scenes
from onedemo.skill.extract import extract
from onedemo.study.arrangement import arrangement_from, scene_of

SPOTS = ["spot_1", "spot_2", "spot_3"]


def test_every_call_is_preceded_by_a_lift_and_a_move_at_transit_height(paper_log: Path) -> None:
    skills = [extract(s) for s in segments(read_log(paper_log))]
    init = scene_of(arrangement_from({"spot_1": ["green"], "spot_2": ["yellow", "red"]}, SPOTS))
    goal = scene_of(arrangement_from({"spot_3": ["green"], "spot_2": ["yellow", "red"]}, SPOTS))
    report = plan_scenes(skills, init, goal, options=PlanOptions("pyperplan"))
    assert report.is_solved
    z = transit_height([0.05, 0.05, 0.05], 0.0)
    assert z == 0.17
    program = program_from_plan(report.result.steps, report.assembly.skills, report.init.poses, z)
    first, *rest = program.calls
    assert len(first.transit) == 1  # the gripper starts parked above the transit height: only the move across
    for call in rest:
        up, across = call.transit
        assert up.position[2] >= z and across.position[2] >= z
    plain = program_from_plan(report.result.steps, report.assembly.skills, report.init.poses)
    assert all(call.transit == () for call in plain.calls)
