"""The interpreter lowers the whitelisted ``ast`` into a typed program form before anything runs."""

from __future__ import annotations

import ast
import dataclasses
import inspect
from collections.abc import Iterator
from pathlib import Path

import pytest

from onedemo.codegen.drl import drl_skill_file
from onedemo.demo.log import read_log
from onedemo.demo.segment import segments
from onedemo.errors import ProgramError
from onedemo.geometry import Pose
from onedemo.robot import interpreter
from onedemo.robot.interpreter import Interpreter
from onedemo.robot.lowering import parse_program
from onedemo.robot.program_form import (
    Assign,
    Call,
    Const,
    Docstring,
    ExprStmt,
    FunctionDef,
    InputCheck,
    Keyword,
    Name,
    Pass,
    Program,
)
from onedemo.robot.program_values import Value
from onedemo.skill.extract import extract

TYPED_FORM = (Const, Name, Keyword, Call, Pass, Docstring, Assign, ExprStmt, FunctionDef, InputCheck)


class _Recorder:
    """A robot and a call hook that only record what they are asked to do."""

    def __init__(self) -> None:
        self.log: list[str] = []

    def move_linear(self, target: Pose, speed_m_s: float | None, duration_s: float | None) -> None:
        self.log.append("move")

    def set_output(self, channel: int, value: int) -> None:
        self.log.append(f"out {channel} {value}")

    def wait(self, seconds: float) -> None:
        self.log.append(f"wait {seconds}")

    def move_joint(self, target_deg: tuple[float, ...], speed_deg_s: float, acc_deg_s2: float) -> None:
        self.log.append(f"joint {target_deg}")

    def select(self, tool: str | None, tcp: str | None) -> None:
        self.log.append(f"select {tool} {tcp}")

    def read_input(self, channel: int) -> int:
        self.log.append(f"in {channel}")
        return 1

    def before(self, name: str, args: tuple[Value, ...], line: int) -> tuple[Value, ...]:
        self.log.append(f"before {name}")
        return args

    def after(self, name: str, line: int) -> None:
        self.log.append(f"after {name}")


def _run(text: str, recorder: _Recorder) -> None:
    Interpreter(parse_program(text, "p.drl"), recorder, recorder).run()


def _nodes(node: object) -> Iterator[object]:
    """Every value reachable from ``node`` through dataclass fields, tuples and mappings."""
    yield node
    if dataclasses.is_dataclass(node) and not isinstance(node, type):
        for field in dataclasses.fields(node):
            yield from _nodes(getattr(node, field.name))
    elif isinstance(node, tuple):
        for item in node:
            yield from _nodes(item)
    elif isinstance(node, dict):
        for item in node.values():
            yield from _nodes(item)


def test_lowering_gives_the_typed_tree_of_a_small_program() -> None:
    text = (
        "def go(cube, speed):\n"
        '    """Moves above the cube."""\n'
        "    user = set_user_cart_coord(cube, ref=DR_WORLD)\n"
        "    movel(posx(0, 0, -100, 0, 180, 0), ref=user, vel=speed)\n"
        "    pass\n"
        "\n"
        "go(posx(400, -150, 25, 90, 0, 0), 250.5)\n"
        "flag = True\n"
        "set_digital_output(1, ON)\n"
    )
    cube = Call("posx", (Const(400), Const(-150), Const(25), Const(90), Const(0), Const(0)), (), 7)
    above = Call("posx", (Const(0), Const(0), Const(-100), Const(0), Const(180), Const(0)), (), 4)
    go = FunctionDef(
        "go",
        ("cube", "speed"),
        (
            Docstring("Moves above the cube.", 2),
            Assign(
                "user", Call("set_user_cart_coord", (Name("cube", 3),), (Keyword("ref", Name("DR_WORLD", 3)),), 3), 3
            ),
            ExprStmt(
                Call("movel", (above,), (Keyword("ref", Name("user", 4)), Keyword("vel", Name("speed", 4))), 4), 4
            ),
            Pass(5),
        ),
        1,
    )
    assert parse_program(text, "p.drl") == Program(
        "p.drl",
        {"go": go},
        (
            ExprStmt(Call("go", (cube, Const(250.5)), (), 7), 7),
            Assign("flag", Const(True), 8),
            ExprStmt(Call("set_digital_output", (Const(1), Name("ON", 9)), (), 9), 9),
        ),
    )


@pytest.mark.parametrize(("literal", "value"), [("-2", -2), ("+2", 2), ("-0.5", -0.5), ("'s'", "s"), ("None", None)])
def test_a_literal_is_lowered_to_its_value_with_the_sign_folded_in(
    literal: str, value: int | float | str | bool | None
) -> None:
    assert parse_program(f"x = {literal}\n").body == (Assign("x", Const(value), 1),)


def test_the_typed_form_of_every_generated_skill_file_holds_no_ast_nodes(paper_log: Path) -> None:
    for segment in segments(read_log(paper_log)):
        program = parse_program(drl_skill_file(extract(segment)))
        kinds = {type(n) for n in _nodes(program) if dataclasses.is_dataclass(n)}
        assert kinds <= {Program, *TYPED_FORM}
        assert not any(isinstance(n, ast.AST) for n in _nodes(program))


FORBIDDEN = [
    ("import os", "found an import"),
    ("from DRCF import *", "found an import"),
    ("os.system('rm -rf /')", "attribute access 'os.system'"),
    ("wait(x.real)", "attribute access 'x.real'"),
    ("movel(posx(1, 2, 3, 4, 5, 6), ref=x.frame)", "attribute access 'x.frame'"),
    ("wait(x[0])", "found a subscript"),
    ("x = 1 + 2", "found an operator"),
    ("wait(1 < 2)", "found Compare"),
    ("wait(1 and 2)", "found BoolOp"),
    ("wait(not 1)", "found UnaryOp"),
    ("wait(--1)", "found UnaryOp"),
    ("x = lambda: 1", "found a lambda"),
    ("for i in []:\n    pass", "found a loop"),
    ("while 1:\n    pass", "found a loop"),
    ("if 1:\n    pass", "found a branch"),
    ("with x:\n    pass", "found With"),
    ("try:\n    pass\nexcept Exception:\n    pass", "found Try"),
    ("class C:\n    pass", "found ClassDef"),
    ("async def f():\n    pass", "found AsyncFunctionDef"),
    ("x = [1, 2]", "found a list"),
    ("x = (1, 2)", "found a tuple"),
    ("x = {1: 2}", "found a dict"),
    ("x = {1}", "found Set"),
    ("x = f'{y}'", "found JoinedStr"),
    ("x = [i for i in y]", "found ListComp"),
    ("x = 1 if y else 2", "found IfExp"),
    ("x = b'bytes'", "found Constant"),
    ("x += 1", "found AugAssign"),
    ("x: int = 1", "found AnnAssign"),
    ("a = b = 1", "an assignment to one name"),
    ("a, b = 1", "an assignment to one name"),
    ("wait(*x)", "found Starred"),
    ("movel(**x)", "keyword arguments"),
    ("movel(posx(1, 2, 3, 4, 5, 6), speed=3)", "keyword arguments"),
    ("x = movel(posx(1, 2, 3, 4, 5, 6))", "expected a literal, posx"),
    ("wait(wait(1))", "expected a literal, a name or posx"),
    ("wait", "expected a call, found Name"),
    ("launch_missiles()", "unknown call 'launch_missiles'"),
    ("exec('print(1)')", "unknown call 'exec'"),
    ("eval('1')", "unknown call 'eval'"),
    ("__import__('os')", "unknown call '__import__'"),
    ("(wait)(1)(2)", "expected a plain function name"),
    ("x = __builtins__", "forbidden name '__builtins__'"),
    ("getattr = 1", "forbidden name 'getattr'"),
    ("global x", "found Global"),
    ("del x", "found Delete"),
    ("raise SystemExit", "found Raise"),
    ("assert 0", "found Assert"),
    ("return", "found a return"),
]


@pytest.mark.parametrize(("line", "message"), FORBIDDEN)
def test_a_forbidden_construct_is_refused_before_anything_runs(line: str, message: str) -> None:
    recorder = _Recorder()
    text = f"def skill():\n    wait(1)\n\nskill()\nset_digital_output(1, ON)\n{line}\n"
    with pytest.raises(ProgramError, match=rf"p.drl:6: .*{message}"):
        _run(text, recorder)
    assert recorder.log == []


@pytest.mark.parametrize(("line", "message"), FORBIDDEN)
def test_a_forbidden_construct_in_a_function_never_called_is_refused_too(line: str, message: str) -> None:
    recorder = _Recorder()
    body = "\n".join(f"    {part}" for part in line.split("\n"))
    text = f"wait(1)\n\ndef unused():\n{body}\n"
    with pytest.raises(ProgramError, match=rf"p.drl:4: .*{message}"):
        _run(text, recorder)
    assert recorder.log == []


@pytest.mark.parametrize(
    ("definition", "message"),
    [
        ("def f(a=1):", "plain positional parameters"),
        ("def f(*a):", "plain positional parameters"),
        ("def f(**a):", "plain positional parameters"),
        ("def f(a, /):", "plain positional parameters"),
        ("def f(*, a):", "plain positional parameters"),
        ("def f(a: int):", "plain positional parameters"),
        ("def f() -> None:", "decorators or annotations"),
        ("def f(__a):", "forbidden name '__a'"),
        ("def movel():", "a new function name, found 'movel' again"),
        ("def DR_WORLD():", "a new function name, found 'DR_WORLD' again"),
    ],
)
def test_a_definition_outside_the_subset_is_refused_before_anything_runs(definition: str, message: str) -> None:
    recorder = _Recorder()
    with pytest.raises(ProgramError, match=rf"p.drl:2: .*{message}"):
        _run(f"wait(1)\n{definition}\n    pass\n", recorder)
    assert recorder.log == []


def test_a_nested_definition_is_refused() -> None:
    with pytest.raises(ProgramError, match=r"p.drl:2: expected functions at the top level only, found def 'g'"):
        parse_program("def f():\n    def g():\n        pass\n", "p.drl")


def test_docstrings_and_pass_do_nothing_and_functions_may_be_called_before_their_definition() -> None:
    recorder = _Recorder()
    _run(
        '"""A module docstring."""\npass\nskill()\n\ndef skill():\n    """Waits."""\n    pass\n    wait(2)\n', recorder
    )
    assert recorder.log == ["before skill", "wait 2.0", "after skill"]


def test_the_evaluator_never_looks_at_ast_nodes_and_needs_no_narrowing_escape_hatches() -> None:
    source = inspect.getsource(interpreter)
    tree = ast.parse(source)
    assert not any(isinstance(node, ast.Assert) for node in ast.walk(tree))
    assert "type: ignore" not in source
    assert "cast(" not in source
    evaluator = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Interpreter")
    assert not any(isinstance(n, ast.Name) and n.id == "ast" for n in ast.walk(evaluator))
