from __future__ import annotations

from pathlib import Path

import pytest

from onedemo.codegen.drl import drl_skill_file
from onedemo.demo.log import read_log
from onedemo.demo.segment import segments
from onedemo.errors import ProgramError
from onedemo.geometry import Pose
from onedemo.robot.interpreter import Interpreter
from onedemo.robot.lowering import parse_program
from onedemo.skill.extract import extract

HEADER = "def gripper_open():\n    set_digital_output(2, 1)\n    wait(0.5)\n\n"


class _Recorder:
    def __init__(self, inputs: dict[int, int] | None = None) -> None:
        self.log: list[tuple[str, object]] = []
        self.inputs = inputs or {}

    def move_linear(self, target: Pose, speed_m_s: float | None, duration_s: float | None) -> None:
        self.log.append(("move", tuple(round(v, 4) for v in target.position)))

    def set_output(self, channel: int, value: int) -> None:
        self.log.append(("out", (channel, value)))

    def wait(self, seconds: float) -> None:
        self.log.append(("wait", seconds))

    def move_joint(self, target_deg: tuple[float, ...], speed_deg_s: float, acc_deg_s2: float) -> None:
        self.log.append(("joint", target_deg))

    def select(self, tool: str | None, tcp: str | None) -> None:
        self.log.append(("select", (tool, tcp)))

    def read_input(self, channel: int) -> int:
        self.log.append(("in", channel))
        return self.inputs.get(channel, 0)


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        ("import os\n", 1, "found an import"),
        ("from DRCF import *\n", 1, "found an import"),
        (HEADER + "os.system('rm -rf /')\n", 5, "attribute access 'os.system'"),
        (HEADER + "x = posx(1, 2, 3, 0, 180, 0)\nmovel(x.real)\n", 6, "attribute access 'x.real'"),
        (HEADER + "launch_missiles()\n", 5, "unknown call 'launch_missiles'"),
        ("exec('print(1)')\n", 1, "unknown call 'exec'"),
        ("eval('1')\n", 1, "unknown call 'eval'"),
        ("__import__('os')\n", 1, "unknown call '__import__'"),
        ("x = 1 + 2\n", 1, "found an operator"),
        ("for i in []:\n    pass\n", 1, "found a loop"),
        ("def f():\n    if 1:\n        pass\n", 2, "found a branch"),
        ("def f(a=1):\n    pass\n", 1, "plain positional parameters"),
        ("wait(1\n", 1, "syntax error"),
        ("movel(posx(0, 0, 0, 0, 0, 0), speed=3)\n", 1, "keyword arguments"),
        ("x = [1, 2]\n", 1, "found a list"),
    ],
)
def test_interpreter_refuses_anything_outside_the_subset(text: str, line: int, message: str) -> None:
    with pytest.raises(ProgramError, match=rf"prog.drl:{line}: .*{message}"):
        parse_program(text, "prog.drl")


def test_runtime_misuse_of_a_builtin_names_the_line() -> None:
    program = parse_program("wait(1)\nmovel(3)\n", "p.drl")
    with pytest.raises(ProgramError, match=r"p.drl:2: expected movel\(posx"):
        Interpreter(program, _Recorder()).run()


def test_recursion_is_bounded() -> None:
    program = parse_program("def f():\n    f()\n\nf()\n", "p.drl")
    with pytest.raises(ProgramError, match="nested at most"):
        Interpreter(program, _Recorder()).run()


def test_user_frame_moves_are_composed_with_the_frame() -> None:
    text = (
        "def go(cube):\n"
        "    user = set_user_cart_coord(cube, ref=DR_WORLD)\n"
        "    movel(posx(0, 0, 100, 0, 180, 0), ref=user)\n"
        "    movel(posx(10, 20, 30, 0, 180, 0), ref=DR_WORLD)\n"
        "    set_digital_output(1, ON)\n"
        "    wait(0.25)\n"
        "\n"
        "go(posx(400, -150, 25, 90, 0, 0))\n"
    )
    robot = _Recorder()
    Interpreter(parse_program(text), robot).run()
    assert robot.log == [
        ("move", (0.4, -0.15, 0.125)),
        ("move", (0.01, 0.02, 0.03)),
        ("out", (1, 1)),
        ("wait", 0.25),
    ]


def test_every_generated_skill_file_is_accepted(paper_log: Path) -> None:
    for segment in segments(read_log(paper_log)):
        skill = extract(segment)
        program = parse_program(drl_skill_file(skill), f"{skill.name}.drl")
        assert skill.name in program.functions
        assert program.calls() == []
