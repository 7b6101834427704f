"""A restricted interpreter of the Doosan DRL subset that onedemo generates; nothing is ever ``exec``-ed.

The algorithm has three stages, and only the second one looks at :mod:`ast` node types.

1. **Parse.** :func:`parse_program` parses the text with :func:`ast.parse`; a syntax error is a
   :class:`onedemo.errors.ProgramError` naming the line.
2. **Lower.** The tree is lowered into a small typed program form: the frozen dataclasses :class:`Const`,
   :class:`Name` and :class:`Call` (the :data:`Expr` union), :class:`Pass`, :class:`Docstring`, :class:`Assign` and
   :class:`ExprStmt` (the :data:`Stmt` union) and :class:`FunctionDef`, gathered in a :class:`Program`. Lowering
   checks every node against a whitelist, the headers of all definitions first and then every statement in file
   order, and any node outside it is a ``ProgramError`` naming the line — raised before anything has run. The
   whitelist: ``def name(a, b, …):`` at the top level (plain positional parameters, no decorators, defaults or
   annotations); statements that are ``pass``, a docstring, a call, or an assignment ``name = <value>`` of a
   literal, a name, ``posx(…)`` or ``set_user_cart_coord(…)``; calls whose callee is a plain name that is a DRL
   built-in (``movel``, ``posx``, ``set_user_cart_coord``, ``set_digital_output``, ``wait``) or a function defined
   in the file, with literal, name or ``posx(…)`` arguments and the keyword arguments each built-in accepts. A
   literal is a number (one leading ``-`` or ``+`` is folded into it), a string, a bool or ``None``. Every other
   construct (imports, attribute access, subscripts, operators, loops, branches, returns, lambdas, unknown
   functions, ``exec``/``eval``) is refused. Comments are invisible to ``ast``.
3. **Evaluate.** :class:`Interpreter` walks the typed form only: module statements in order, user functions in a
   fresh scope of their parameters, built-ins mapped onto a :class:`Robot` (straight-line moves, digital outputs,
   waits), with ``posx`` in millimetres and ZYZ degrees (:func:`onedemo.geometry.pose_from_posx`) and ``ref=user``
   moves composed as ``user2world · target_in_user``. A :class:`CallHook` sees every call of a user function before
   and after its body, which is where the executor checks a skill's conditions. The run is bounded: at most
   :data:`MAX_CALLS` calls in all and user calls nested at most :data:`MAX_CALL_DEPTH` deep, so a program without
   loops always ends; a built-in given the wrong kinds of arguments is a ``ProgramError`` naming the line.
"""

from __future__ import annotations

import ast
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol, TypeAlias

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
"""DRL constants a program may name without defining them."""

MAX_CALL_DEPTH = 16
"""How deep calls of user functions may nest."""

MAX_CALLS = 100_000
"""How many calls (built-in or user) one run may make."""

_VALUE_CALLS = ("posx", "set_user_cart_coord")
_FORBIDDEN_NAMES = ("exec", "eval", "compile", "open", "globals", "locals", "getattr")


# --- the typed program form ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Const:
    """A literal.

    Attributes:
        value: A number (with its sign folded in), a string, a bool or ``None``.
    """

    value: int | float | str | bool | None


@dataclass(frozen=True)
class Name:
    """A plain name: a variable, a parameter or a DRL constant such as ``DR_WORLD``.

    Attributes:
        id: The name.
        line: Its 1-based line.
    """

    id: str
    line: int


@dataclass(frozen=True)
class Keyword:
    """A keyword argument of a call.

    Attributes:
        name: The keyword.
        value: Its value.
    """

    name: str
    value: Expr


@dataclass(frozen=True)
class Call:
    """A call of a DRL built-in or of a function defined in the program.

    Attributes:
        func: The callee's name.
        args: The positional arguments, in order.
        keywords: The keyword arguments, in order.
        line: The call's 1-based line.
    """

    func: str
    args: tuple[Expr, ...]
    keywords: tuple[Keyword, ...]
    line: int


Expr: TypeAlias = Const | Name | Call
"""An expression of the typed form."""


@dataclass(frozen=True)
class Pass:
    """A ``pass`` statement.

    Attributes:
        line: Its 1-based line.
    """

    line: int


@dataclass(frozen=True)
class Docstring:
    """A bare string statement (a docstring); it does nothing.

    Attributes:
        text: The string.
        line: Its 1-based line.
    """

    text: str
    line: int


@dataclass(frozen=True)
class Assign:
    """An assignment ``target = value``.

    Attributes:
        target: The assigned name.
        value: A literal, a name, ``posx(…)`` or ``set_user_cart_coord(…)``.
        line: Its 1-based line.
    """

    target: str
    value: Expr
    line: int


@dataclass(frozen=True)
class ExprStmt:
    """A call made for its effect.

    Attributes:
        call: The call.
        line: The statement's 1-based line.
    """

    call: Call
    line: int


Stmt: TypeAlias = Pass | Docstring | Assign | ExprStmt
"""A statement of the typed form (the body of a function or of the module)."""


@dataclass(frozen=True)
class FunctionDef:
    """A top-level ``def``.

    Attributes:
        name: The function's name.
        params: Its positional parameters, in order.
        body: Its statements.
        line: The ``def``'s 1-based line.
    """

    name: str
    params: tuple[str, ...]
    body: tuple[Stmt, ...]
    line: int


@dataclass(frozen=True)
class Program:
    """A checked program in the typed form.

    Attributes:
        source: The source name that errors report.
        functions: The functions defined in the file, by name, in file order.
        body: The top-level statements other than definitions, in order.
    """

    source: str
    functions: Mapping[str, FunctionDef]
    body: tuple[Stmt, ...]

    def calls(self) -> list[tuple[str, int]]:
        """The top-level calls of functions defined in the file.

        Returns:
            ``(name, line)`` of each, in order.
        """
        return [
            (stmt.call.func, stmt.line)
            for stmt in self.body
            if isinstance(stmt, ExprStmt) and stmt.call.func in self.functions
        ]


# --- values and what the built-ins drive -----------------------------------------------------------------------


@dataclass(frozen=True)
class Posx:
    """A DRL ``posx``: millimetres and ZYZ degrees.

    Attributes:
        values: ``x, y, z`` (mm) and ``a, b, c`` (ZYZ degrees).
    """

    values: tuple[float, float, float, float, float, float]

    def pose(self) -> Pose:
        """The pose in metres and a quaternion."""
        return pose_from_posx(self.values)


@dataclass(frozen=True)
class UserFrame:
    """A user coordinate system made by ``set_user_cart_coord``.

    Attributes:
        user2world: The frame's pose in the world.
    """

    user2world: Pose


@dataclass(frozen=True)
class Constant:
    """A DRL constant such as ``DR_WORLD``.

    Attributes:
        name: The constant's name.
    """

    name: str


Value = float | int | str | bool | None | Posx | UserFrame | Constant
"""What an expression evaluates to."""


class Robot(Protocol):
    """What the built-ins drive."""

    def move_linear(self, target: Pose, speed_m_s: float | None, duration_s: float | None) -> None:
        """Moves the TCP along a straight line.

        Args:
            target: Where to (gripper2world).
            speed_m_s: The speed, or ``None`` for the robot's default.
            duration_s: The duration, or ``None`` to follow from the speed.
        """

    def set_output(self, channel: int, value: int) -> None:
        """Sets a digital output.

        Args:
            channel: The output channel.
            value: 0 or 1.
        """

    def wait(self, seconds: float) -> None:
        """Waits.

        Args:
            seconds: How long.
        """


class CallHook(Protocol):
    """Sees every call of a function defined in the program."""

    def before(self, name: str, args: tuple[Value, ...], line: int) -> tuple[Value, ...]:
        """Called before the body runs; it may raise to stop the run.

        Args:
            name: The function called.
            args: The evaluated arguments.
            line: The call's line.

        Returns:
            The arguments to run the body with.
        """

    def after(self, name: str, line: int) -> None:
        """Called after the body ran; it may raise to stop the run.

        Args:
            name: The function called.
            line: The call's line.
        """


# --- parsing and lowering: the only code that looks at ast node types ------------------------------------------


def parse_program(text: str, source: str = "<program>") -> Program:
    """Parses a DRL program and lowers it into the typed form, checking it against the whitelist.

    Args:
        text: The program text.
        source: The name errors report, e.g. the file's path.

    Returns:
        The checked program.

    Raises:
        ProgramError: A syntax error or a construct outside the subset, naming the line.
    """
    try:
        tree = ast.parse(text, filename=source)
    except SyntaxError as err:
        raise ProgramError(
            source, err.lineno or 0, f"expected DRL (Python syntax), found a syntax error: {err.msg}"
        ) from err
    params: dict[str, tuple[str, ...]] = {}
    for stmt in tree.body:
        if isinstance(stmt, ast.FunctionDef):
            names = _lower_params(stmt, source)
            if stmt.name in BUILTINS or stmt.name in CONSTANTS or stmt.name in params:
                raise ProgramError(source, stmt.lineno, f"expected a new function name, found {stmt.name!r} again")
            params[stmt.name] = names
    lowering = _Lowering(source, frozenset(params))
    functions: dict[str, FunctionDef] = {}
    body: list[Stmt] = []
    for stmt in tree.body:
        if isinstance(stmt, ast.FunctionDef):
            inner = tuple(lowering.statement(s) for s in stmt.body)
            functions[stmt.name] = FunctionDef(stmt.name, params[stmt.name], inner, stmt.lineno)
        else:
            body.append(lowering.statement(stmt))
    return Program(source, functions, tuple(body))


def _lower_params(stmt: ast.FunctionDef, source: str) -> tuple[str, ...]:
    a = stmt.args
    if stmt.decorator_list or stmt.returns:
        raise ProgramError(
            source, stmt.lineno, f"expected a plain def, found decorators or annotations on {stmt.name!r}"
        )
    if a.posonlyargs or a.vararg or a.kwonlyargs or a.kwarg or a.defaults or any(p.annotation for p in a.args):
        raise ProgramError(source, stmt.lineno, f"expected plain positional parameters in {stmt.name!r}")
    for p in a.args:
        _check_name(p.arg, p.lineno, source)
    return tuple(p.arg for p in a.args)


@dataclass(frozen=True)
class _Lowering:
    """Lowers statements and expressions of one file whose functions are ``known``."""

    source: str
    known: frozenset[str]

    def statement(self, stmt: ast.stmt) -> Stmt:
        line = stmt.lineno
        match stmt:
            case ast.Pass():
                return Pass(line)
            case ast.Expr(value=ast.Constant(value=str() as text)):
                return Docstring(text, line)
            case ast.Expr(value=ast.Call() as call):
                return ExprStmt(self.call(call), line)
            case ast.Expr(value=value):
                raise ProgramError(self.source, line, f"expected a call, found {_what(value)}")
            case ast.Assign(targets=[ast.Name(id=target)], value=value):
                _check_name(target, line, self.source)
                if isinstance(value, ast.Call) and _callee(value) not in _VALUE_CALLS:
                    raise ProgramError(
                        self.source,
                        line,
                        f"expected a literal, posx(…) or set_user_cart_coord(…), found {_what(value)}",
                    )
                return Assign(target, self.argument(value), line)
            case ast.Assign(targets=targets):
                raise ProgramError(self.source, line, f"expected an assignment to one name, found {_what(targets[0])}")
            case ast.FunctionDef(name=name):
                raise ProgramError(
                    self.source, line, f"expected functions at the top level only, found def {name!r} inside one"
                )
            case _:
                raise ProgramError(
                    self.source, line, f"expected def, an assignment, a call or pass, found {_what(stmt)}"
                )

    def call(self, call: ast.Call) -> Call:
        line = call.lineno
        if isinstance(call.func, ast.Attribute):
            raise ProgramError(
                self.source, line, f"expected a plain function name, found attribute access {ast.unparse(call.func)!r}"
            )
        if not isinstance(call.func, ast.Name):
            raise ProgramError(self.source, line, f"expected a plain function name, found {_what(call.func)}")
        name = call.func.id
        if name not in BUILTINS and name not in self.known:
            raise ProgramError(
                self.source, line, f"expected a DRL built-in or a function of the file, found unknown call {name!r}"
            )
        allowed = BUILTINS.get(name, frozenset())
        keywords: list[Keyword] = []
        for keyword in call.keywords:
            if keyword.arg is None or keyword.arg not in allowed:
                raise ProgramError(
                    self.source,
                    line,
                    f"expected keyword arguments from {sorted(allowed)} for {name}, found {keyword.arg!r}",
                )
            keywords.append(Keyword(keyword.arg, self.argument(keyword.value)))
        args = tuple(self.argument(arg) for arg in call.args)
        return Call(name, args, tuple(keywords), line)

    def argument(self, node: ast.expr) -> Expr:
        number = _number(node)
        if number is not None:
            return Const(number)
        match node:
            case ast.Constant(value=str() | bool() | None as value):
                return Const(value)
            case ast.Name(id=name):
                _check_name(name, node.lineno, self.source)
                return Name(name, node.lineno)
            case ast.Call() if _callee(node) in _VALUE_CALLS:
                return self.call(node)
            case ast.Attribute():
                raise ProgramError(
                    self.source,
                    node.lineno,
                    f"expected a literal or a name, found attribute access {ast.unparse(node)!r}",
                )
            case _:
                raise ProgramError(
                    self.source, node.lineno, f"expected a literal, a name or posx(…), found {_what(node)}"
                )


def _check_name(name: str, line: int, source: str) -> None:
    if name.startswith("__") or name in _FORBIDDEN_NAMES:
        raise ProgramError(source, line, f"expected a plain name, found the forbidden name {name!r}")


def _number(node: ast.expr) -> int | float | None:
    """The value of a number literal with at most one leading ``-`` or ``+``; ``None`` for anything else."""
    negate = False
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        negate = isinstance(node.op, ast.USub)
        node = node.operand
    match node:
        case ast.Constant(value=bool()):
            return None
        case ast.Constant(value=int() | float() as value):
            return -value if negate else value
        case _:
            return None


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


# --- evaluation of the typed form ------------------------------------------------------------------------------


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
        """Runs the module body.

        Raises:
            ProgramError: A runtime type error (wrong argument kinds), an undefined name, or a bound exceeded.
        """
        scope: dict[str, Value] = {}
        for stmt in self.program.body:
            self._statement(stmt, scope, 0)

    def _statement(self, stmt: Stmt, scope: dict[str, Value], depth: int) -> None:
        match stmt:
            case Assign(target=target, value=value):
                scope[target] = self._value(value, scope, depth)
            case ExprStmt(call=call):
                self._call(call, scope, depth)
            case Pass() | Docstring():
                pass

    def _value(self, expr: Expr, scope: Mapping[str, Value], depth: int) -> Value:
        match expr:
            case Const(value=value):
                return value
            case Name(id=name, line=line):
                if name in scope:
                    return scope[name]
                if name in CONSTANTS:
                    return Constant(name)
                raise ProgramError(self.program.source, line, f"expected a defined name, found {name!r} undefined")
            case Call():
                return self._call(expr, scope, depth)

    def _call(self, call: Call, scope: Mapping[str, Value], depth: int) -> Value:
        args = tuple(self._value(a, scope, depth) for a in call.args)
        kwargs = {k.name: self._value(k.value, scope, depth) for k in call.keywords}
        self._calls += 1
        if self._calls > MAX_CALLS:
            raise ProgramError(self.program.source, call.line, f"expected at most {MAX_CALLS} calls, found more")
        if call.func in BUILTINS:
            return self._builtin(call.func, args, kwargs, call.line)
        return self._user(call.func, args, call.line, depth)

    def _user(self, name: str, args: tuple[Value, ...], line: int, depth: int) -> Value:
        function = self.program.functions[name]
        params = function.params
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
            numbers = tuple(n for n in (_real(a) for a in args) if n is not None)
            if len(args) != 6 or len(numbers) != 6:
                raise ProgramError(source, line, f"expected posx of 6 numbers, found {len(args)} arguments")
            x, y, z, a, b, c = numbers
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
            seconds = _real(args[0]) if len(args) == 1 else None
            if seconds is None or seconds < 0:
                raise ProgramError(source, line, "expected wait(seconds) with seconds >= 0")
            self.robot.wait(seconds)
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
        vel_mm_s = None if vel is None else _real(vel)
        duration_s = None if duration is None else _real(duration)
        if (vel is not None and vel_mm_s is None) or (duration is not None and duration_s is None):
            raise ProgramError(source, line, "expected vel (mm/s) and time (s) to be numbers")
        speed = vel_mm_s / 1000.0 if vel_mm_s is not None else None
        self.robot.move_linear(target, speed, duration_s)


def _real(value: Value) -> float | None:
    """``value`` as a float when it is a number (not a bool), else ``None``."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    return None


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
