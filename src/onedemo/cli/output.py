"""Where the command line's words go: results on stdout, notes and progress on stderr, or one JSON document.

Every command that prints a result takes ``--json`` (one machine-readable document on stdout, with the fields of
the files the command writes, and nothing else on stdout) and ``-q/--quiet`` (no notes on stderr; errors still
go there). User text is always escaped before it reaches the terminal's markup, so a name like ``[/bold]``
prints as it is.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field

from rich.console import Console
from rich.markup import escape


def add_output_arguments(parser: argparse.ArgumentParser) -> None:
    """Declares ``--json`` and ``-q/--quiet``."""
    parser.add_argument("--json", action="store_true", help="print one JSON document on stdout instead of words")
    parser.add_argument("-q", "--quiet", action="store_true", help="print no notes on stderr, only results")


@dataclass
class Output:
    """The two streams of one command run.

    Attributes:
        json: Whether the result is one JSON document.
        quiet: Whether notes are dropped.
    """

    json: bool = False
    quiet: bool = False
    out: Console = field(default_factory=lambda: Console(highlight=False, soft_wrap=True, file=sys.stdout))
    err: Console = field(default_factory=lambda: Console(highlight=False, soft_wrap=True, file=sys.stderr))

    @classmethod
    def of(cls, args: argparse.Namespace) -> Output:
        """The output asked for on the command line."""
        return cls(bool(getattr(args, "json", False)), bool(getattr(args, "quiet", False)))

    def result(self, markup: str) -> None:
        """A line of the result (stdout), unless the result is JSON."""
        if not self.json:
            self.out.print(markup)

    def note(self, markup: str) -> None:
        """A note for the person at the terminal (stderr), unless quiet."""
        if not self.quiet:
            self.err.print(markup)

    def document(self, value: Mapping[str, object]) -> None:
        """The JSON result (stdout), when asked for."""
        if self.json:
            sys.stdout.write(json.dumps(value, sort_keys=True, ensure_ascii=False) + "\n")


def said(text: object) -> str:
    """User text made safe for the terminal's markup."""
    return escape(str(text))
