"""The ``onedemo`` command: one entry point, one thin module per subcommand (docs/formats.md, "Command line").

Each subcommand module has ``add_arguments(parser)`` and ``run(args) -> int``; :data:`COMMANDS` lists them
and feeds ``argparse``. Bad input surfaces as :class:`onedemo.errors.InputError` and is printed as one line
``error: <file>:<line>: <message>`` (``error: --argument: <message>`` for a command-line argument) with exit
code 2, never a traceback. Every ``--help`` shows each option's default. Only the module of the subcommand a
command line names is imported (``onedemo show`` loads no physics, planner or web server), so a command starts in
a fraction of a second.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from onedemo import __version__
from onedemo.errors import InputError, OnedemoError, error_line

COMMANDS: dict[str, str] = {
    "learn": "learns every segment of demonstration logs into a skill library",
    "show": "lists the skills of a library with their conditions in plain words",
    "graph": "draws the semantic network of a log at a time (PNG or SVG)",
    "plan": "plans with taught skills from an init scene to a goal scene and writes robot programs",
    "record": "records a demonstration log from ArUco-tagged objects seen by a camera",
    "calibrate": "calibrates a camera from ChArUco board images (intrinsics) and a board on the table (extrinsics)",
    "simulate": "executes a planned program in the physics cell and checks the goal",
    "demo": "teaches, learns, plans and executes a tower reversal in the simulated cell",
    "import-bag": "converts a ROS 2 bag (tf, PoseStamped, gripper Bool) into a demonstration log",
    "study": "runs the paper's validation campaign with simulated volunteers, executed and ablated",
    "learn-traces": "learns one-shot action models from symbolic trajectories (AMLGym format)",
    "teach": "starts the web teach pendant: guide the simulated gripper, see what was understood, plan and run",
}
"""Subcommand name → one-line help; the module is ``onedemo.cli.<name with _ for ->``."""


class _DefaultsHelp(argparse.HelpFormatter):
    """Help that shows every option's default, unless it has none (``None``) or is a plain switch."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        if "%(default)" in text or action.default in (None, False, argparse.SUPPRESS) or not action.option_strings:
            return text
        return f"{text} (default: %(default)s)"


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The argument parser with every registered subcommand.

    Args:
        only: A subcommand whose options alone are read: the other subcommands are listed (with their help line)
            but their modules, and what those import, are not loaded.
    """
    parser = argparse.ArgumentParser(prog="onedemo", description="Teach a robot a skill with one demonstration.")
    parser.add_argument("--version", action="version", version=f"onedemo {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, help_text in COMMANDS.items():
        command = sub.add_parser(name, help=help_text, description=help_text, formatter_class=_DefaultsHelp)
        if only is None or name == only:
            module = importlib.import_module(f"onedemo.cli.{name.replace('-', '_')}")
            module.add_arguments(command)
            command.set_defaults(run=module.run)
    return parser


def _command(argv: Sequence[str]) -> str:
    """The subcommand ``argv`` names (its first word that is one), or ``""`` when it names none."""
    return next((word for word in argv if word in COMMANDS), "")


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line and returns the exit code."""
    words = sys.argv[1:] if argv is None else list(argv)
    args = build_parser(_command(words)).parse_args(words)
    try:
        code: int = args.run(args)
    except InputError as err:
        print(f"error: {error_line(err)}", file=sys.stderr)
        return 2
    except OnedemoError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return code
