"""Which step of a plan leaves the cell's workspace: the reason a generated program fails its check, in words.

The generated DRL program is dry-run before it is written, and one of its bounds is the cell's workspace (the
box every move's target must lie in). A cell whose workspace is too small for a plan is not a fault of the
generator but of the cell file or the scene, so when the check fails, :func:`check_workspace` runs the program
once more on a robot that records every target, in the same cell with the workspace lifted, while a call hook
counts the plan's steps (the outermost calls of the program body). A program that then passes failed only on
the workspace: the first recorded target outside it names the step — the moves above the cell before a step's
call belong to that step — and the error says which step, where it goes and what the workspace is.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from onedemo.codegen.cell import CellConfig, CellError, Workspace
from onedemo.codegen.program import Program
from onedemo.errors import ProgramError
from onedemo.geometry import Pose
from onedemo.robot.interpreter import Interpreter
from onedemo.robot.lowering import parse_program
from onedemo.robot.program_bounds import Bounds
from onedemo.robot.program_values import Value


class WorkspaceError(CellError):
    """A plan's step moves the tool outside the cell's workspace: the cell file (or the scene) is at fault.

    ``onedemo plan`` reports it as bad input naming ``cell.yaml``; the study counts the plan as not executed.
    """


_EVERYWHERE = Workspace((-float("inf"),) * 3, (float("inf"),) * 3)


@dataclass
class _Recorder:
    """A robot that records every target with the step it belongs to, and the hook that counts the steps."""

    steps: int = 0
    depth: int = 0
    targets: list[tuple[int, Pose]] = field(default_factory=list)

    def move_linear(self, target: Pose, speed_m_s: float | None, duration_s: float | None) -> None:
        """Records the target: a move inside a call is that step's, a move before it the next step's."""
        self.targets.append((self.steps if self.depth else self.steps + 1, target))

    def move_joint(self, target_deg: tuple[float, ...], speed_deg_s: float, acc_deg_s2: float) -> None:
        """Does nothing: a joint move's TCP is the arm's to answer (the reachability check at plan time)."""

    def select(self, tool: str | None, tcp: str | None) -> None:
        """Does nothing."""

    def read_input(self, channel: int) -> int:
        """Reads 1: the program goes on as after a grasp that took."""
        return 1

    def set_output(self, channel: int, value: int) -> None:
        """Does nothing."""

    def wait(self, seconds: float) -> None:
        """Does nothing."""

    def before(self, name: str, args: tuple[Value, ...], line: int) -> tuple[Value, ...]:
        """Counts a step when the program body calls a skill."""
        if self.depth == 0:
            self.steps += 1
        self.depth += 1
        return args

    def after(self, name: str, line: int) -> None:
        """Leaves the call."""
        self.depth -= 1


def check_workspace(drl_text: str, program: Program, cell: CellConfig) -> None:
    """Raises the error naming the step when the workspace alone makes the generated program fail its check.

    Args:
        drl_text: The generated ``program.drl``.
        program: The program it was written from (its calls are the plan's steps).
        cell: The cell it was generated for.

    Raises:
        WorkspaceError: A step moves the tool outside the cell's workspace (the step, the target and the box).
    """
    recorder = _Recorder()
    try:
        parsed = parse_program(drl_text, "program.drl")
        Interpreter(parsed, recorder, recorder, Bounds(replace(cell, workspace=_EVERYWHERE))).run()
    except ProgramError:
        return  # something besides the workspace fails: the check's own error stands
    for step, target in recorder.targets:
        if not cell.workspace.contains(target.position):
            call = program.calls[step - 1]
            args = ", ".join(repr(a) for a in call.step.original_args)
            where = ", ".join(f"{v:.3f}" for v in target.position)
            raise WorkspaceError(
                cell.source,
                0,
                f"field 'workspace': expected room for every move of the plan, found step {step}, "
                f"{call.skill.name}({args}), moving the tool to ({where}) m, outside the workspace "
                f"({cell.workspace.describe()}); widen the workspace or place the objects inside it",
            )
