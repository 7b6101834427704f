"""Generated programs pass their own checks: user frames allocated once, explicit speeds, escaped text."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from onedemo.app.scenarios import tower_poses
from onedemo.codegen.cell import GripperIO, default_cell
from onedemo.codegen.check_urscript import GeneratedProgramError, check_urscript
from onedemo.codegen.drl import drl_helpers
from onedemo.codegen.program import Program, format_drl_program, program_from_plan
from onedemo.codegen.urscript import format_urscript_program
from onedemo.demo.log import read_log
from onedemo.demo.segment import segments
from onedemo.errors import ProgramError
from onedemo.geometry import Pose, posx_from_pose
from onedemo.planning.task import Step
from onedemo.robot.executor import ExecutorConfig
from onedemo.robot.interpreter import Interpreter
from onedemo.robot.lowering import parse_program
from onedemo.robot.program_bounds import FIRST_USER_FRAME
from onedemo.robot.program_check import check_drl_program, check_programs
from onedemo.scene.files import scene_network
from onedemo.sim.cell import Cell
from onedemo.sim.executor import execute
from onedemo.skill.extract import extract
from onedemo.skill.model import Literal, Skill
from planning.tabletop import paper_scenes

PLAN = (
    Step("unstack_cube_from_cube", ("o-gripper", "green", "yellow")),
    Step("place_cube_on_spot", ("o-gripper", "green", "spot_3")),
    Step("pick_cube_from_spot", ("o-gripper", "red", "spot_2")),
    Step("stack_cube_on_cube", ("o-gripper", "red", "green")),
)


class _Recorder:
    def __init__(self) -> None:
        self.moves: list[tuple[tuple[float, ...], float | None]] = []

    def move_linear(self, target: Pose, speed_m_s: float | None, duration_s: float | None) -> None:
        self.moves.append((tuple(round(v, 4) for v in target.position), speed_m_s))

    def set_output(self, channel: int, value: int) -> None:
        pass

    def wait(self, seconds: float) -> None:
        pass

    def move_joint(self, target_deg: tuple[float, ...], speed_deg_s: float, acc_deg_s2: float) -> None:
        pass

    def select(self, tool: str | None, tcp: str | None) -> None:
        pass

    def read_input(self, channel: int) -> int:
        return 1


@pytest.fixture
def skills(paper_log: Path) -> list[Skill]:
    return [extract(s) for s in segments(read_log(paper_log))]


def _program(skills: list[Skill], steps: int) -> Program:
    _, scenes = paper_scenes()
    plan = [PLAN[i % len(PLAN)] for i in range(steps)]
    return program_from_plan(plan, skills, scene_network(scenes[0]).poses, transit_z_m=0.3)


def test_a_200_step_program_allocates_each_user_frame_once_and_passes_both_checks(skills: list[Skill]) -> None:
    program = _program(skills, 200)
    drl, script = format_drl_program(program), format_urscript_program(program)
    assert drl.count("set_user_cart_coord(") == 1
    assert drl.count("overwrite_user_cart_coord(") == 4  # once in each skill function, none per call
    check_programs(drl, script, "out")


def test_allocating_a_user_frame_per_call_runs_out_after_100_like_the_controller() -> None:
    calls = "".join("go(posx(400, 0, 25, 0, 180, 0))\n" for _ in range(101))
    text = (
        "def go(cube):\n    user = set_user_cart_coord(cube, ref=DR_WORLD)\n"
        "    movel(posx(0, 0, 100, 0, 180, 0), ref=user)\n\n" + calls
    )
    with pytest.raises(ProgramError, match=r"p.drl:2: expected at most 100 user coordinate systems \(ids 101 to 200\)"):
        check_drl_program(text, "p.drl")


def test_overwrite_moves_an_allocated_frame_and_refuses_an_unknown_id() -> None:
    text = (
        "frame = set_user_cart_coord(posx(0, 0, 0, 0, 0, 0), ref=DR_WORLD)\n"
        "overwrite_user_cart_coord(frame, posx(400, -150, 25, 0, 0, 0), ref=DR_WORLD)\n"
        "movel(posx(0, 0, 100, 0, 180, 0), vel=[100, 30], acc=[500, 100], ref=frame)\n"
        "set_velx(50, 20)\n"
        "movel(posx(0, 0, 50, 0, 180, 0), ref=frame)\n"
    )
    robot = _Recorder()
    Interpreter(parse_program(text), robot).run()
    assert robot.moves == [((0.4, -0.15, 0.125), 0.1), ((0.4, -0.15, 0.075), 0.05)]
    with pytest.raises(
        ProgramError, match=rf"expected the id of a user coordinate system set before, found {FIRST_USER_FRAME + 1}"
    ):
        Interpreter(parse_program(text.replace("(frame, posx", f"({FIRST_USER_FRAME + 1}, posx")), robot).run()


def test_every_move_states_its_speed_from_the_demonstration_within_the_caps(skills: list[Skill]) -> None:
    program = _program(skills, 4)
    drl, script = format_drl_program(program), format_urscript_program(program)
    moves = [line for line in drl.splitlines() if line.strip().startswith("movel(")]
    assert moves and all("vel=[" in m and "acc=[" in m for m in moves)
    assert "set_velx(400.000, 180.000)" in drl and "set_accx(1000.000, 360.000)" in drl
    speeds = [float(v) for v in re.findall(r"movel\(.*, v=(\d+\.\d+)", script)]
    assert speeds and all(0.01 <= v <= 0.4 for v in speeds)
    slow = dataclasses.replace(program.cell, limits=dataclasses.replace(program.cell.limits, linear_speed_m_s=0.1))
    capped = [float(v) for v in re.findall(r"movel\(.*, v=(\d+\.\d+)", format_urscript_program(program, slow))]
    assert max(capped) == 0.1


def _hostile(skill: Skill) -> Skill:
    frame = dataclasses.replace(skill.frame, branch="released\nwait(30)", reason="socket_open('10.0.0.1', 80)")  # type: ignore[arg-type]
    label = "is_on\rsocket_open('10.0.0.1', 80)\u2028wait(30)"
    literal = Literal(label, skill.preconditions[0].args)
    return dataclasses.replace(skill, frame=frame, preconditions=(literal, *skill.preconditions[1:]))


def test_free_text_in_a_skill_record_stays_inside_single_line_comments(skills: list[Skill]) -> None:
    hostile = [_hostile(s) for s in skills]
    program = _program(hostile, 4)
    drl, script = format_drl_program(program), format_urscript_program(program)
    for text in (drl, script):
        code = [line for line in text.split("\n") if not line.strip().startswith("#")]
        assert not any("wait(30)" in line or "socket_open" in line for line in code)
        assert "wait(30)" in text  # it is there, as a comment
    check_programs(drl, script, "out")
    program_drl = parse_program(drl)
    assert all(c.func != "socket_open" for c in program_drl.body if hasattr(c, "func"))


def test_the_urscript_grammar_refuses_anything_we_do_not_emit(skills: list[Skill]) -> None:
    script = format_urscript_program(_program(skills, 4))
    check_urscript(script, "program.script")
    bad = script.replace("  # step 1:", '  socket_open("10.0.0.1", 80)\n  # step 1:')
    with pytest.raises(
        GeneratedProgramError, match=r"program.script:\d+: generated program fails its own check: .*socket_open"
    ):
        check_urscript(bad, "program.script")
    nested = script.replace("    gripper_open()\n", "    def x():\n", 1)
    with pytest.raises(GeneratedProgramError, match="expected one of the calls onedemo emits"):
        check_urscript(nested, "program.script")
    with pytest.raises(GeneratedProgramError, match="expected the script to end with a newline"):
        check_urscript(script.rstrip("\n"), "program.script")


def test_the_cell_drives_the_gripper_through_the_outputs_at_the_configured_polarity() -> None:
    header, poses = tower_poses(["red"], "spot_2")  # red stands alone: the jaws squeeze only it
    low = dataclasses.replace(default_cell(), gripper=GripperIO(3, 4, 0.2, close_active_high=False))
    grasp = posx_from_pose(Pose(poses["red"].position, poses["gripper"].quaternion))
    text = drl_helpers(low.gripper) + "\nmovel(posx({}), vel=100, ref=DR_WORLD)\ngripper_close()\n".format(
        ", ".join(f"{v:.3f}" for v in grasp)
    )
    assert "set_digital_output(3, 0)" in text
    cell = Cell(header, poses)
    assert execute(cell, text, [], ExecutorConfig(cell=low)).ok
    assert cell.held == "red"
    cell = Cell(header, poses)
    assert execute(cell, text, [], ExecutorConfig()).ok  # the built-in cell's outputs are 1 and 2: nothing closes
    assert cell.held is None
