"""The skill library argument, the same for every command: ``--library LIB``.

``onedemo show`` also takes the library as a plain ``LIB`` (its original form); either form works there.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from onedemo.errors import InputError


def add_library_arguments(parser: argparse.ArgumentParser, positional: bool = False) -> None:
    """Declares the library as ``--library LIB`` (and, with ``positional``, as a plain ``LIB`` too)."""
    if positional:
        parser.add_argument("library_path", nargs="?", type=Path, metavar="LIB", help="skill library folder")
    parser.add_argument("--library", type=Path, metavar="LIB", help="skill library folder", required=not positional)


def library_of(args: argparse.Namespace) -> Path:
    """The library given in either form.

    Raises:
        InputError: Neither form, or two different libraries, are given.
    """
    given = [p for p in (getattr(args, "library_path", None), args.library) if p is not None]
    if not given or (len(given) == 2 and given[0] != given[1]):
        found = " and ".join(str(p) for p in given) or "none"
        raise InputError("--library", 0, f"expected one skill library, as LIB or --library LIB, found {found}")
    return Path(given[0])
