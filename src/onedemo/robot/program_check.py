"""The check of a DRL program before it is written or run: parse it, then dry-run it in the cell.

:func:`dry_run` runs a program on a robot that does nothing, so every bound of
:mod:`onedemo.robot.program_bounds` (user-frame ids, speeds, accelerations, workspace, simulated time) is checked
before anything moves, and returns the simulated time the program would take. :func:`check_drl_program` parses a
text (:func:`onedemo.robot.lowering.parse_program`) and dry-runs it in a cell: what ``simulate`` and the check before
writing share. :func:`check_programs` checks both generated programs of a plan before they are written — the DRL
program that way, the URScript one by the grammar of :func:`onedemo.codegen.check_urscript.check_urscript` — and
reports a failure as a :class:`onedemo.codegen.check_urscript.GeneratedProgramError`, since a program that fails
its own check is a bug of the generator.
"""

from __future__ import annotations

from onedemo.codegen.cell import CellConfig, default_cell
from onedemo.codegen.check_urscript import GeneratedProgramError, check_urscript
from onedemo.errors import ProgramError
from onedemo.geometry import Pose
from onedemo.robot.interpreter import Interpreter
from onedemo.robot.lowering import parse_program
from onedemo.robot.program_bounds import Bounds
from onedemo.robot.program_form import Program


class _NoRobot:
    """A robot that does nothing: for a dry run that only checks the program's bounds.

    Its grasp-confirming input reads as a grasp that took, every other input as 0, so a dry run goes on past
    the check after a grasp.
    """

    def __init__(self, cell: CellConfig) -> None:
        self.cell = cell

    def move_joint(self, target_deg: tuple[float, ...], speed_deg_s: float, acc_deg_s2: float) -> None:
        """Does nothing."""

    def select(self, tool: str | None, tcp: str | None) -> None:
        """Does nothing."""

    def read_input(self, channel: int) -> int:
        """The grasp-confirming input's active level; 0 for any other input."""
        return self.cell.jaws.reads(channel, holding=True)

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
    bounds = bounds or Bounds(default_cell())
    interpreter = Interpreter(program, _NoRobot(bounds.cell), None, bounds, start)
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
