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
   literal, a name, ``posx(…)``, ``set_user_cart_coord(…)`` or ``overwrite_user_cart_coord(…)``; calls whose
   callee is a plain name that is a DRL built-in (``movel``, ``posx``, ``set_user_cart_coord``,
   ``overwrite_user_cart_coord``, ``set_digital_output``, ``set_velx``, ``set_accx``, ``wait``) or a function
   defined in the file, with literal, name or ``posx(…)`` arguments and the keyword arguments each built-in
   accepts (``movel``'s ``vel`` and ``acc`` may be a list of two numbers, linear and angular). A literal is a
   finite number of magnitude at most :data:`MAX_MAGNITUDE` (one leading ``-`` or ``+`` is folded into it), a
   string, a bool or ``None``. Every other construct (imports, attribute access, subscripts, operators, loops,
   branches, returns, lambdas, unknown functions, ``exec``/``eval``) is refused, and so is a text longer than
   :data:`MAX_PROGRAM_CHARS` or nested too deep to parse. Comments are invisible to ``ast``.
3. **Evaluate.** :class:`Interpreter` walks the typed form only: module statements in order, user functions in a
   fresh scope of their parameters that reads the module's names too, built-ins mapped onto a :class:`Robot`
   (straight-line moves, digital outputs, waits), with ``posx`` in millimetres and ZYZ degrees
   (:func:`onedemo.geometry.pose_from_posx`). User coordinate systems are ids on the controller, as in DRL:
   ``set_user_cart_coord`` allocates the next id from 101 to 200 and refuses a 101st, and
   ``overwrite_user_cart_coord(id, pos, ref)`` moves an allocated one (Doosan DRL API; doosan-robot2
   ``dsr_msgs2/srv/force/SetUserCartCoord1.srv`` and ``OverwriteUserCartCoord.srv``); ``ref=id`` moves are
   composed as ``user2world · target_in_user``. ``set_velx(vel1, vel2)`` and ``set_accx(acc1, acc2)`` set the
   linear (mm/s, mm/s²) and angular (°/s, °/s²) defaults of later moves. A :class:`CallHook` sees every call
   of a user function before and after its body, which is where the executor checks a skill's conditions.
   The run is bounded, so a hand-edited program ends at once with a ``ProgramError`` naming the line: at
   most :data:`MAX_CALLS` calls, user calls nested at most :data:`MAX_CALL_DEPTH` deep, speeds from
   :data:`MIN_SPEED_MM_S` to the cell's caps, accelerations within them, targets inside the cell's workspace,
   one wait at most :data:`MAX_WAIT_S`, one move at most :data:`MAX_MOVE_S`, and at most
   :data:`MAX_PROGRAM_S` of simulated time in all; :func:`dry_run` checks all of it without a robot, before
   anything moves. A built-in given the wrong kinds of arguments is a ``ProgramError`` naming the line.
"""

from __future__ import annotations

import ast
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol, TypeAlias

from onedemo.codegen.cell import CellConfig, default_cell
from onedemo.codegen.check_urscript import GeneratedProgramError, check_urscript
from onedemo.errors import ProgramError
from onedemo.geometry import Pose, pose_from_posx

BUILTINS: Mapping[str, frozenset[str]] = {
    "movel": frozenset({"ref", "vel", "acc", "time"}),
    "posx": frozenset(),
    "set_user_cart_coord": frozenset({"ref"}),
    "overwrite_user_cart_coord": frozenset({"ref"}),
    "set_digital_output": frozenset(),
    "set_velx": frozenset(),
    "set_accx": frozenset(),
    "wait": frozenset(),
}
"""DRL built-ins the interpreter runs, with the keyword arguments each accepts."""

CONSTANTS = ("DR_WORLD", "DR_BASE", "ON", "OFF")
"""DRL constants a program may name without defining them."""

MAX_CALL_DEPTH = 16
"""How deep calls of user functions may nest."""

MAX_CALLS = 100_000
"""How many calls (built-in or user) one run may make."""

MAX_PROGRAM_CHARS = 2_000_000
"""The longest program text accepted (a 200-step plan is about 100,000 characters)."""

MAX_MAGNITUDE = 1e9
"""The largest magnitude of a number literal."""

_VALUE_CALLS = ("posx", "set_user_cart_coord", "overwrite_user_cart_coord")
_LIST_KEYWORDS = ("vel", "acc")
_FORBIDDEN_NAMES = ("exec", "eval", "compile", "open", "globals", "locals", "getattr")


# --- the typed program form ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Const:
    """A literal.

    Attributes:
        value: A number (with its sign folded in), a string, a bool, ``None``, or a list of numbers (the
            ``vel``/``acc`` pair of a ``movel``).
    """

    value: int | float | str | bool | tuple[float, ...] | None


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
class Constant:
    """A DRL constant such as ``DR_WORLD``.

    Attributes:
        name: The constant's name.
    """

    name: str


Value = float | int | str | bool | None | tuple[float, ...] | Posx | Constant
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
    if len(text) > MAX_PROGRAM_CHARS:
        raise ProgramError(source, 0, f"expected at most {MAX_PROGRAM_CHARS} characters, found {len(text)}")
    try:
        tree = ast.parse(text, filename=source)
    except SyntaxError as err:
        raise ProgramError(
            source, err.lineno or 0, f"expected DRL (Python syntax), found a syntax error: {err.msg}"
        ) from err
    except (RecursionError, MemoryError, ValueError) as err:
        raise ProgramError(source, 0, "expected DRL (Python syntax), found nesting too deep to parse") from err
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
            if name == "movel" and keyword.arg in _LIST_KEYWORDS and isinstance(keyword.value, ast.List):
                keywords.append(Keyword(keyword.arg, self.number_list(keyword.value)))
                continue
            keywords.append(Keyword(keyword.arg, self.argument(keyword.value)))
        args = tuple(self.argument(arg) for arg in call.args)
        return Call(name, args, tuple(keywords), line)

    def number_list(self, node: ast.List) -> Const:
        """``[linear, angular]``: the pair ``movel`` takes for ``vel`` and ``acc``."""
        numbers = [_number(e, self.source) for e in node.elts]
        values = tuple(float(n) for n in numbers if n is not None)
        if len(values) != 2 or len(numbers) != 2:
            raise ProgramError(self.source, node.lineno, "expected a list of two numbers [linear, angular]")
        return Const(values)

    def argument(self, node: ast.expr) -> Expr:
        number = _number(node, self.source)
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


def _number(node: ast.expr, source: str) -> int | float | None:
    """The value of a number literal with at most one leading ``-`` or ``+``; ``None`` for anything else.

    Raises:
        ProgramError: The literal is not finite (``1e400``) or larger than :data:`MAX_MAGNITUDE`.
    """
    negate = False
    line = node.lineno
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        negate = isinstance(node.op, ast.USub)
        node = node.operand
    match node:
        case ast.Constant(value=bool()):
            return None
        case ast.Constant(value=int() | float() as value):
            if isinstance(value, float) and not math.isfinite(value):
                raise ProgramError(source, line, f"expected a finite number, found {value!r}")
            if abs(value) > MAX_MAGNITUDE:
                text = f"{value:.3g}" if isinstance(value, float) else f"an integer of {len(str(abs(value)))} digits"
                raise ProgramError(source, line, f"expected a magnitude of at most {MAX_MAGNITUDE:g}, found {text}")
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

FIRST_USER_FRAME = 101
"""The first id ``set_user_cart_coord`` returns."""

LAST_USER_FRAME = 200
"""The last: the controller holds ids 101 to 200 (doosan-robot2 ``SetUserCartCoord1.srv``)."""

MAX_WAIT_S = 60.0
"""The longest single ``wait``."""

MAX_MOVE_S = 60.0
"""The longest single ``movel`` (its length over its speed, or its ``time``)."""

MAX_PROGRAM_S = 600.0
"""The most simulated time one program may take, waits and moves together."""

MIN_SPEED_MM_S = 1.0
"""The slowest ``movel`` or ``set_velx`` speed accepted."""


@dataclass(frozen=True)
class Bounds:
    """What a run may do: the cell's caps and workspace, and the bounds on time.

    Attributes:
        cell: The cell (speed and acceleration caps, workspace).
        default_speed_m_s: The speed of a ``movel`` without ``vel`` before any ``set_velx``.
    """

    cell: CellConfig
    default_speed_m_s: float = 0.25


class Interpreter:
    """Runs a checked :class:`Program` on a robot.

    Module-level names are global: a function reads them when its own scope lacks a name (as in Python), and
    assigns only in its own scope. ``set_user_cart_coord`` allocates the next user coordinate id (101 to 200)
    and ``overwrite_user_cart_coord(id, pos, ref)`` moves an allocated one; ``movel(…, ref=id)`` composes the
    target with that frame. ``set_velx``/``set_accx`` set the defaults of later moves. Every run is bounded:
    numbers are finite, speeds between :data:`MIN_SPEED_MM_S` and the cell's caps, accelerations positive and
    within the caps, targets inside the cell's workspace, one wait at most :data:`MAX_WAIT_S`, one move at most
    :data:`MAX_MOVE_S`, the whole program at most :data:`MAX_PROGRAM_S` of simulated time. Anything else is a
    :class:`onedemo.errors.ProgramError` naming the line, raised before the robot is asked to do it.

    Args:
        program: The checked program.
        robot: What ``movel``, ``set_digital_output`` and ``wait`` drive.
        hook: Sees every user function call (optional).
        bounds: The cell and default speed; the built-in cell when omitted.
        start: The TCP pose when the program starts (to bound the first move), if known.
    """

    def __init__(
        self,
        program: Program,
        robot: Robot,
        hook: CallHook | None = None,
        bounds: Bounds | None = None,
        start: Pose | None = None,
    ) -> None:
        self.program = program
        self.robot = robot
        self.hook = hook
        self.bounds = bounds or Bounds(default_cell())
        self.elapsed_s = 0.0
        self._calls = 0
        self._globals: dict[str, Value] = {}
        self._frames: dict[int, Pose] = {}
        self._at = start
        self._velx: tuple[float, float | None] | None = None

    def run(self) -> None:
        """Runs the module body.

        Raises:
            ProgramError: A runtime type error (wrong argument kinds), an undefined name, or a bound exceeded.
        """
        for stmt in self.program.body:
            self._statement(stmt, self._globals, 0)

    def _fail(self, line: int, message: str) -> ProgramError:
        return ProgramError(self.program.source, line, message)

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
                if name in self._globals:
                    return self._globals[name]
                if name in CONSTANTS:
                    return Constant(name)
                raise self._fail(line, f"expected a defined name, found {name!r} undefined")
            case Call():
                return self._call(expr, scope, depth)

    def _call(self, call: Call, scope: Mapping[str, Value], depth: int) -> Value:
        args = tuple(self._value(a, scope, depth) for a in call.args)
        kwargs = {k.name: self._value(k.value, scope, depth) for k in call.keywords}
        self._calls += 1
        if self._calls > MAX_CALLS:
            raise self._fail(call.line, f"expected at most {MAX_CALLS} calls, found more")
        if call.func in BUILTINS:
            return self._builtin(call.func, args, kwargs, call.line)
        return self._user(call.func, args, call.line, depth)

    def _user(self, name: str, args: tuple[Value, ...], line: int, depth: int) -> Value:
        function = self.program.functions[name]
        params = function.params
        if len(args) != len(params):
            raise self._fail(line, f"expected {len(params)} arguments for {name}, found {len(args)}")
        if depth >= MAX_CALL_DEPTH:
            raise self._fail(line, f"expected calls nested at most {MAX_CALL_DEPTH} deep")
        if self.hook is not None:
            args = self.hook.before(name, args, line)
        local: dict[str, Value] = dict(zip(params, args, strict=True))
        for stmt in function.body:
            self._statement(stmt, local, depth + 1)
        if self.hook is not None:
            self.hook.after(name, line)
        return None

    def _builtin(self, name: str, args: tuple[Value, ...], kwargs: Mapping[str, Value], line: int) -> Value:
        if name == "posx":
            numbers = tuple(n for n in (_real(a) for a in args) if n is not None)
            if len(args) != 6 or len(numbers) != 6:
                raise self._fail(line, f"expected posx of 6 numbers, found {len(args)} arguments")
            x, y, z, a, b, c = numbers
            return Posx((x, y, z, a, b, c))
        if name in ("set_user_cart_coord", "overwrite_user_cart_coord"):
            return self._user_frame(name, args, kwargs, line)
        if name == "movel":
            self._movel(args, kwargs, line)
        elif name == "set_digital_output":
            if len(args) != 2 or not isinstance(args[0], int) or isinstance(args[0], bool) or not _bit(args[1]):
                raise self._fail(line, "expected set_digital_output(channel, 0 or 1)")
            if not 1 <= args[0] <= 16:
                raise self._fail(line, f"expected an output index from 1 to 16, found {args[0]}")
            self.robot.set_output(args[0], _bit_value(args[1]))
        elif name in ("set_velx", "set_accx"):
            self._defaults(name, args, line)
        elif name == "wait":
            self._wait(args, line)
        return None

    def _wait(self, args: tuple[Value, ...], line: int) -> None:
        seconds = _real(args[0]) if len(args) == 1 else None
        if seconds is None or not 0 <= seconds <= MAX_WAIT_S:
            raise self._fail(line, f"expected wait(seconds) with 0 <= seconds <= {MAX_WAIT_S:g}, found {_brief(args)}")
        self._spend(seconds, line)
        self.robot.wait(seconds)

    def _spend(self, seconds: float, line: int) -> None:
        if self.elapsed_s + seconds > MAX_PROGRAM_S:
            raise self._fail(
                line, f"expected a program of at most {MAX_PROGRAM_S:g} s of simulated time, found more at this line"
            )
        self.elapsed_s += seconds

    def _user_frame(self, name: str, args: tuple[Value, ...], kwargs: Mapping[str, Value], line: int) -> int:
        ref = kwargs.get("ref", Constant("DR_BASE"))
        if name == "set_user_cart_coord":
            if len(args) != 1 or not isinstance(args[0], Posx) or not _is_world(ref):
                raise self._fail(line, "expected set_user_cart_coord(posx, ref=DR_WORLD)")
            frame_id = FIRST_USER_FRAME + len(self._frames)
            if frame_id > LAST_USER_FRAME:
                raise self._fail(
                    line,
                    f"expected at most {LAST_USER_FRAME - FIRST_USER_FRAME + 1} user coordinate systems (ids "
                    f"{FIRST_USER_FRAME} to {LAST_USER_FRAME}), found more: allocate once, then overwrite",
                )
            self._frames[frame_id] = args[0].pose()
            return frame_id
        if len(args) != 2 or not isinstance(args[1], Posx) or not _is_world(ref):
            raise self._fail(line, "expected overwrite_user_cart_coord(id, posx, ref=DR_WORLD)")
        frame_id = self._frame_id(args[0], line)
        self._frames[frame_id] = args[1].pose()
        return frame_id

    def _frame_id(self, value: Value, line: int) -> int:
        if not isinstance(value, int) or isinstance(value, bool) or value not in self._frames:
            raise self._fail(line, f"expected the id of a user coordinate system set before, found {_brief(value)}")
        return value

    def _defaults(self, name: str, args: tuple[Value, ...], line: int) -> None:
        numbers = [_real(a) for a in args]
        if not 1 <= len(args) <= 2 or any(n is None or n <= 0 for n in numbers):
            raise self._fail(line, f"expected {name}(linear, angular) with positive numbers, found {_brief(args)}")
        linear = numbers[0] or 0.0
        angular = numbers[1] if len(numbers) == 2 else None
        if name == "set_velx":
            self._check_speed(linear, angular, line)
            self._velx = (linear, angular)
        else:
            self._check_acc(linear, angular, line)

    def _check_speed(self, linear_mm_s: float, angular_deg_s: float | None, line: int) -> None:
        caps = self.bounds.cell.limits
        cap = caps.linear_speed_m_s * 1000
        if not MIN_SPEED_MM_S <= linear_mm_s <= cap + 1e-9:
            raise self._fail(line, f"expected a speed from {MIN_SPEED_MM_S:g} to {cap:g} mm/s, found {linear_mm_s:g}")
        if angular_deg_s is not None and not 0 < angular_deg_s <= caps.angular_speed_deg_s + 1e-9:
            raise self._fail(
                line, f"expected an angular speed up to {caps.angular_speed_deg_s:g} deg/s, found {angular_deg_s:g}"
            )

    def _check_acc(self, linear_mm_s2: float, angular_deg_s2: float | None, line: int) -> None:
        caps = self.bounds.cell.limits
        cap = caps.linear_acceleration_m_s2 * 1000
        if not 0 < linear_mm_s2 <= cap + 1e-9:
            raise self._fail(line, f"expected an acceleration above 0 and up to {cap:g} mm/s2, found {linear_mm_s2:g}")
        if angular_deg_s2 is not None and not 0 < angular_deg_s2 <= caps.angular_acceleration_deg_s2 + 1e-9:
            raise self._fail(
                line,
                f"expected an angular acceleration up to {caps.angular_acceleration_deg_s2:g} deg/s2, "
                f"found {angular_deg_s2:g}",
            )

    def _pair(self, value: Value, what: str, line: int) -> tuple[float, float | None]:
        if isinstance(value, tuple):
            return value[0], value[1]
        number = _real(value)
        if number is None:
            raise self._fail(line, f"expected {what} to be a number or a list of two numbers, found {_brief(value)}")
        return number, None

    def _movel(self, args: tuple[Value, ...], kwargs: Mapping[str, Value], line: int) -> None:
        if len(args) != 1 or not isinstance(args[0], Posx):
            raise self._fail(line, "expected movel(posx(...), ref=...)")
        ref = kwargs.get("ref", Constant("DR_BASE"))
        target = args[0].pose()
        if not _is_world(ref):
            if not isinstance(ref, int) or isinstance(ref, bool):
                raise self._fail(line, f"expected ref to be a user frame or DR_WORLD, found {_brief(ref)}")
            target = self._frames[self._frame_id(ref, line)] @ target
        workspace = self.bounds.cell.workspace
        if not workspace.contains(target.position):
            where = ", ".join(f"{v:.3f}" for v in target.position)
            raise self._fail(line, f"expected a target inside the workspace ({workspace.describe()}), found ({where})")
        speed = self._speed(kwargs, line)
        duration = kwargs.get("time")
        duration_s = None if duration is None else _real(duration)
        if duration is not None and (duration_s is None or not 0 < duration_s <= MAX_MOVE_S):
            raise self._fail(line, f"expected time (s) above 0 and at most {MAX_MOVE_S:g}, found {_brief(duration)}")
        length = 0.0 if self._at is None else self._at.distance_to(target)
        estimate = duration_s or length / (speed or self.bounds.default_speed_m_s)
        if estimate > MAX_MOVE_S:
            raise self._fail(line, f"expected a move of at most {MAX_MOVE_S:g} s, found {estimate:.3g} s")
        self._spend(estimate, line)
        self._at = target
        self.robot.move_linear(target, speed, duration_s)

    def _speed(self, kwargs: Mapping[str, Value], line: int) -> float | None:
        """The move's speed in m/s (from ``vel``, else ``set_velx``, else ``None``), checked against the caps."""
        vel, acc = kwargs.get("vel"), kwargs.get("acc")
        if acc is not None:
            self._check_acc(*self._pair(acc, "acc (mm/s2)", line), line)
        if vel is None:
            return self._velx[0] / 1000.0 if self._velx is not None else None
        linear, angular = self._pair(vel, "vel (mm/s)", line)
        self._check_speed(linear, angular, line)
        return linear / 1000.0


class _NoRobot:
    """A robot that does nothing: for a dry run that only checks the program's bounds."""

    def move_linear(self, target: Pose, speed_m_s: float | None, duration_s: float | None) -> None:
        """Does nothing."""

    def set_output(self, channel: int, value: int) -> None:
        """Does nothing."""

    def wait(self, seconds: float) -> None:
        """Does nothing."""


def dry_run(program: Program, bounds: Bounds | None = None, start: Pose | None = None) -> float:
    """Runs a program without a robot, checking every bound before anything moves.

    Args:
        program: The checked program.
        bounds: The cell; the built-in cell when omitted.
        start: The TCP pose at the start, if known.

    Returns:
        The simulated time the program would take (moves and waits).

    Raises:
        ProgramError: A bound exceeded or a built-in misused, naming the line.
    """
    interpreter = Interpreter(program, _NoRobot(), None, bounds, start)
    interpreter.run()
    return interpreter.elapsed_s


def check_drl_program(text: str, source: str, cell: CellConfig | None = None) -> Program:
    """Parses a DRL program and dry-runs it in ``cell``: what ``simulate`` and the check before writing share.

    Raises:
        ProgramError: The program is outside the subset or exceeds a bound, naming the line.
    """
    program = parse_program(text, source)
    dry_run(program, Bounds(cell or default_cell()))
    return program


def check_programs(drl_text: str, script_text: str, folder: str, cell: CellConfig | None = None) -> None:
    """Checks both generated programs before they are written: a program that fails its own check is a bug.

    The DRL program is parsed by the restricted interpreter and dry-run in the cell (user-frame ids, speeds,
    workspace, time); the URScript program is checked by the grammar of
    :func:`onedemo.codegen.check_urscript.check_urscript`.

    Args:
        drl_text: ``program.drl``.
        script_text: ``program.script``.
        folder: The plan folder, for messages.
        cell: The cell the programs were generated for.

    Raises:
        GeneratedProgramError: Either program fails its check (one line naming the file and the line).
    """
    try:
        check_drl_program(drl_text, f"{folder}/program.drl", cell)
    except ProgramError as err:
        message = f"generated program fails its own check: {err.message}"
        raise GeneratedProgramError(err.file, err.line, message) from err
    check_urscript(script_text, f"{folder}/program.script", cell)


def _brief(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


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
