"""A restricted interpreter of the Doosan DRL subset that onedemo generates; nothing is ever ``exec``-ed.

:func:`parse_program` parses the text with :mod:`ast` and walks every node against a whitelist before anything
runs. Allowed: ``def name(a, b, …):`` at the top level (plain positional parameters, no decorators, defaults
or annotations); statements that are ``pass``, a docstring, a call, or an assignment ``name = <value>`` of a
literal, a name, ``posx(…)`` or ``set_user_cart_coord(…)``; calls whose callee is a plain name that is a DRL
built-in (``movel``, ``posx``, ``set_user_cart_coord``, ``set_digital_output``, ``wait``) or a function defined
in the file, with literal, name or ``posx(…)`` arguments and the keyword arguments each built-in accepts. Every
other construct (imports, attribute access, subscripts, operators, loops, branches, lambdas, unknown functions,
``exec``/``eval``) is a :class:`onedemo.errors.ProgramError` naming the line. Comments are invisible to ``ast``.

:class:`Interpreter` then evaluates the checked tree: module statements in order, user functions in a fresh
scope of their parameters, built-ins mapped onto a :class:`Robot` (straight-line moves, digital outputs,
waits), with ``posx`` in millimetres and ZYZ degrees (:func:`onedemo.geometry.pose_from_posx`) and
``ref=user`` moves composed as ``user2world · target_in_user``. A :class:`CallHook` sees every call of a user
function before and after its body, which is where the executor checks a skill's conditions.
"""

from __future__ import annotations

import ast
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

from onedemo.errors import ProgramError
from onedemo.geometry import Pose, pose_from_posx

BUILTINS: Mapping[str, frozenset[str]] = {
    "movel": frozenset({"ref", "vel", "acc", "time"}),
    "posx": frozenset(),
    "set_user_cart_coord": frozenset({"ref"}),
    "set_digital_output": frozenset(),
    "wait": frozenset(),
}
"""DRL built-ins the interpreter runs, with the keyword arguments each accepts."""

CONSTANTS = ("DR_WORLD", "DR_BASE", "ON", "OFF")
MAX_CALL_DEPTH = 16
MAX_CALLS = 100_000


@dataclass(frozen=True)
class Posx:
    """A DRL ``posx``: millimetres and ZYZ degrees."""

    values: tuple[float, float, float, float, float, float]

    def pose(self) -> Pose:
        """The pose in metres and a quaternion."""
        return pose_from_posx(self.values)


@dataclass(frozen=True)
class UserFrame:
    """A user coordinate system made by ``set_user_cart_coord``: ``user2world``."""

    user2world: Pose


@dataclass(frozen=True)
class Constant:
    """A DRL constant such as ``DR_WORLD``."""

    name: str


Value = float | int | str | bool | None | Posx | UserFrame | Constant


class Robot(Protocol):
    """What the built-ins drive."""

    def move_linear(self, target: Pose, speed_m_s: float | None, duration_s: float | None) -> None:
        """Moves the TCP along a straight line to ``target`` (gripper2world)."""

    def set_output(self, channel: int, value: int) -> None:
        """Sets a digital output."""

    def wait(self, seconds: float) -> None:
        """Waits."""


class CallHook(Protocol):
    """Sees every call of a function defined in the program."""

    def before(self, name: str, args: tuple[Value, ...], line: int) -> tuple[Value, ...]:
        """Called before the body runs; returns the arguments to use (it may raise to stop the run)."""

    def after(self, name: str, line: int) -> None:
        """Called after the body ran (it may raise to stop the run)."""


@dataclass(frozen=True)
class Program:
    """A checked program: its source name, its functions and its top-level statements."""

    source: str
    functions: Mapping[str, ast.FunctionDef]
    body: tuple[ast.stmt, ...]

    def calls(self) -> list[tuple[str, int]]:
        """The top-level calls of functions defined in the file, ``(name, line)`` in order."""
        out: list[tuple[str, int]] = []
        for stmt in self.body:
            if isinstance(stmt, ast.Expr) and isinstance(stmt.value, ast.Call):
                name = _callee(stmt.value)
                if name is not None and name in self.functions:
                    out.append((name, stmt.lineno))
        return out


def parse_program(text: str, source: str = "<program>") -> Program:
    """Parses and checks a DRL program against the whitelist.

    Raises:
        ProgramError: A syntax error or a construct outside the subset, naming the line.
    """
    try:
        tree = ast.parse(text, filename=source)
    except SyntaxError as err:
        raise ProgramError(
            source, err.lineno or 0, f"expected DRL (Python syntax), found a syntax error: {err.msg}"
        ) from err
    functions: dict[str, ast.FunctionDef] = {}
    body: list[ast.stmt] = []
    for stmt in tree.body:
        if isinstance(stmt, ast.FunctionDef):
            _check_def(stmt, source)
            if stmt.name in BUILTINS or stmt.name in CONSTANTS or stmt.name in functions:
                raise ProgramError(source, stmt.lineno, f"expected a new function name, found {stmt.name!r} again")
            functions[stmt.name] = stmt
        else:
            body.append(stmt)
    known = frozenset(functions)
    for stmt in tree.body:
        for inner in stmt.body if isinstance(stmt, ast.FunctionDef) else [stmt]:
            _check_statement(inner, known, source)
    return Program(source, functions, tuple(body))


def _check_def(stmt: ast.FunctionDef, source: str) -> None:
    a = stmt.args
    if stmt.decorator_list or stmt.returns:
        raise ProgramError(
            source, stmt.lineno, f"expected a plain def, found decorators or annotations on {stmt.name!r}"
        )
    if a.posonlyargs or a.vararg or a.kwonlyargs or a.kwarg or a.defaults or any(p.annotation for p in a.args):
        raise ProgramError(source, stmt.lineno, f"expected plain positional parameters in {stmt.name!r}")
    for p in a.args:
        _check_name(p.arg, p.lineno, source)


def _check_statement(stmt: ast.stmt, known: frozenset[str], source: str) -> None:
    line = stmt.lineno
    if isinstance(stmt, ast.Pass):
        return
    if isinstance(stmt, ast.Expr):
        if isinstance(stmt.value, ast.Constant) and isinstance(stmt.value.value, str):
            return  # a docstring
        if isinstance(stmt.value, ast.Call):
            _check_call(stmt.value, known, source)
            return
        raise ProgramError(source, line, f"expected a call, found {_what(stmt.value)}")
    if isinstance(stmt, ast.Assign):
        if len(stmt.targets) != 1 or not isinstance(stmt.targets[0], ast.Name):
            raise ProgramError(source, line, f"expected an assignment to one name, found {_what(stmt.targets[0])}")
        _check_name(stmt.targets[0].id, line, source)
        value = stmt.value
        if isinstance(value, ast.Call) and _callee(value) not in ("posx", "set_user_cart_coord"):
            raise ProgramError(
                source, line, f"expected a literal, posx(…) or set_user_cart_coord(…), found {_what(value)}"
            )
        _check_argument(value, known, source)
        return
    if isinstance(stmt, ast.FunctionDef):
        raise ProgramError(
            source, line, f"expected functions at the top level only, found def {stmt.name!r} inside one"
        )
    raise ProgramError(source, line, f"expected def, an assignment, a call or pass, found {_what(stmt)}")


def _check_call(call: ast.Call, known: frozenset[str], source: str) -> None:
    line = call.lineno
    if isinstance(call.func, ast.Attribute):
        raise ProgramError(
            source, line, f"expected a plain function name, found attribute access {ast.unparse(call.func)!r}"
        )
    if not isinstance(call.func, ast.Name):
        raise ProgramError(source, line, f"expected a plain function name, found {_what(call.func)}")
    name = call.func.id
    if name not in BUILTINS and name not in known:
        raise ProgramError(
            source, line, f"expected a DRL built-in or a function of the file, found unknown call {name!r}"
        )
    allowed = BUILTINS.get(name, frozenset())
    for keyword in call.keywords:
        if keyword.arg is None or keyword.arg not in allowed:
            raise ProgramError(
                source, line, f"expected keyword arguments from {sorted(allowed)} for {name}, found {keyword.arg!r}"
            )
        _check_argument(keyword.value, known, source)
    for arg in call.args:
        _check_argument(arg, known, source)


def _check_argument(node: ast.expr, known: frozenset[str], source: str) -> None:
    if _is_number(node) or (isinstance(node, ast.Constant) and isinstance(node.value, str | bool | type(None))):
        return
    if isinstance(node, ast.Name):
        _check_name(node.id, node.lineno, source)
        return
    if isinstance(node, ast.Call) and _callee(node) in ("posx", "set_user_cart_coord"):
        _check_call(node, known, source)
        return
    if isinstance(node, ast.Attribute):
        raise ProgramError(
            source, node.lineno, f"expected a literal or a name, found attribute access {ast.unparse(node)!r}"
        )
    raise ProgramError(source, node.lineno, f"expected a literal, a name or posx(…), found {_what(node)}")


def _check_name(name: str, line: int, source: str) -> None:
    if name.startswith("__") or name in ("exec", "eval", "compile", "open", "globals", "locals", "getattr"):
        raise ProgramError(source, line, f"expected a plain name, found the forbidden name {name!r}")


def _is_number(node: ast.expr) -> bool:
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        node = node.operand
    return isinstance(node, ast.Constant) and isinstance(node.value, int | float) and not isinstance(node.value, bool)


def _callee(call: ast.Call) -> str | None:
    return call.func.id if isinstance(call.func, ast.Name) else None


def _what(node: ast.AST) -> str:
    kinds = {
        "Import": "an import",
        "ImportFrom": "an import",
        "Attribute": "attribute access",
        "Subscript": "a subscript",
        "BinOp": "an operator",
        "Lambda": "a lambda",
        "For": "a loop",
        "While": "a loop",
        "If": "a branch",
        "Return": "a return",
        "List": "a list",
        "Tuple": "a tuple",
        "Dict": "a dict",
    }
    kind = type(node).__name__
    text = ast.unparse(node).split("\n", 1)[0]
    return f"{kinds.get(kind, kind)} ({text[:40]})"


class Interpreter:
    """Runs a checked :class:`Program` on a robot.

    Args:
        program: The checked program.
        robot: What ``movel``, ``set_digital_output`` and ``wait`` drive.
        hook: Sees every user function call (optional).
    """

    def __init__(self, program: Program, robot: Robot, hook: CallHook | None = None) -> None:
        self.program = program
        self.robot = robot
        self.hook = hook
        self._calls = 0

    def run(self) -> None:
        """Runs the module body; raises :class:`ProgramError` on a runtime type error (wrong argument kinds)."""
        scope: dict[str, Value] = {}
        for stmt in self.program.body:
            self._statement(stmt, scope, 0)

    def _statement(self, stmt: ast.stmt, scope: dict[str, Value], depth: int) -> None:
        if isinstance(stmt, ast.Assign):
            target = stmt.targets[0]
            assert isinstance(target, ast.Name)  # parse_program guarantees it
            scope[target.id] = self._value(stmt.value, scope, depth)
        elif isinstance(stmt, ast.Expr) and isinstance(stmt.value, ast.Call):
            self._call(stmt.value, scope, depth)

    def _value(self, node: ast.expr, scope: Mapping[str, Value], depth: int) -> Value:
        if isinstance(node, ast.UnaryOp):
            operand = self._value(node.operand, scope, depth)
            assert isinstance(operand, int | float)
            return -operand if isinstance(node.op, ast.USub) else operand
        if isinstance(node, ast.Constant):
            assert isinstance(node.value, int | float | str | bool | type(None))  # parse_program guarantees it
            return node.value
        if isinstance(node, ast.Name):
            if node.id in scope:
                return scope[node.id]
            if node.id in CONSTANTS:
                return Constant(node.id)
            raise ProgramError(
                self.program.source, node.lineno, f"expected a defined name, found {node.id!r} undefined"
            )
        assert isinstance(node, ast.Call)
        return self._call(node, scope, depth)

    def _call(self, call: ast.Call, scope: Mapping[str, Value], depth: int) -> Value:
        name = _callee(call)
        assert name is not None
        args = tuple(self._value(a, scope, depth) for a in call.args)
        kwargs = {k.arg: self._value(k.value, scope, depth) for k in call.keywords if k.arg is not None}
        self._calls += 1
        if self._calls > MAX_CALLS:
            raise ProgramError(self.program.source, call.lineno, f"expected at most {MAX_CALLS} calls, found more")
        if name in BUILTINS:
            return self._builtin(name, args, kwargs, call.lineno)
        return self._user(name, args, call.lineno, depth)

    def _user(self, name: str, args: tuple[Value, ...], line: int, depth: int) -> Value:
        function = self.program.functions[name]
        params = [p.arg for p in function.args.args]
        if len(args) != len(params):
            raise ProgramError(
                self.program.source, line, f"expected {len(params)} arguments for {name}, found {len(args)}"
            )
        if depth >= MAX_CALL_DEPTH:
            raise ProgramError(self.program.source, line, f"expected calls nested at most {MAX_CALL_DEPTH} deep")
        if self.hook is not None:
            args = self.hook.before(name, args, line)
        local: dict[str, Value] = dict(zip(params, args, strict=True))
        for stmt in function.body:
            self._statement(stmt, local, depth + 1)
        if self.hook is not None:
            self.hook.after(name, line)
        return None

    def _builtin(self, name: str, args: tuple[Value, ...], kwargs: Mapping[str, Value], line: int) -> Value:
        source = self.program.source
        if name == "posx":
            if len(args) != 6 or not all(_real(a) for a in args):
                raise ProgramError(source, line, f"expected posx of 6 numbers, found {len(args)} arguments")
            x, y, z, a, b, c = (float(v) for v in args)  # type: ignore[arg-type]
            return Posx((x, y, z, a, b, c))
        if name == "set_user_cart_coord":
            ref = kwargs.get("ref", Constant("DR_BASE"))
            if len(args) != 1 or not isinstance(args[0], Posx) or not _is_world(ref):
                raise ProgramError(source, line, "expected set_user_cart_coord(posx, ref=DR_WORLD)")
            return UserFrame(args[0].pose())
        if name == "movel":
            self._movel(args, kwargs, line)
        elif name == "set_digital_output":
            if len(args) != 2 or not isinstance(args[0], int) or not _bit(args[1]):
                raise ProgramError(source, line, "expected set_digital_output(channel, 0 or 1)")
            self.robot.set_output(args[0], _bit_value(args[1]))
        elif name == "wait":
            if len(args) != 1 or not _real(args[0]) or float(args[0]) < 0:  # type: ignore[arg-type]
                raise ProgramError(source, line, "expected wait(seconds) with seconds >= 0")
            self.robot.wait(float(args[0]))  # type: ignore[arg-type]
        return None

    def _movel(self, args: tuple[Value, ...], kwargs: Mapping[str, Value], line: int) -> None:
        source = self.program.source
        if len(args) != 1 or not isinstance(args[0], Posx):
            raise ProgramError(source, line, "expected movel(posx(...), ref=...)")
        ref = kwargs.get("ref", Constant("DR_BASE"))
        target = args[0].pose()
        if isinstance(ref, UserFrame):
            target = ref.user2world @ target
        elif not _is_world(ref):
            raise ProgramError(source, line, f"expected ref to be a user frame or DR_WORLD, found {ref!r}")
        vel, duration = kwargs.get("vel"), kwargs.get("time")
        if (vel is not None and not _real(vel)) or (duration is not None and not _real(duration)):
            raise ProgramError(source, line, "expected vel (mm/s) and time (s) to be numbers")
        speed = float(vel) / 1000.0 if vel is not None else None  # type: ignore[arg-type]
        self.robot.move_linear(target, speed, float(duration) if duration is not None else None)  # type: ignore[arg-type]


def _real(value: Value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _bit(value: Value) -> bool:
    return (value in (0, 1) and not isinstance(value, bool)) or (
        isinstance(value, Constant) and value.name in ("ON", "OFF")
    )


def _bit_value(value: Value) -> int:
    if isinstance(value, Constant):
        return 1 if value.name == "ON" else 0
    return 1 if value == 1 else 0


def _is_world(ref: Value) -> bool:
    return isinstance(ref, Constant) and ref.name in ("DR_WORLD", "DR_BASE")
