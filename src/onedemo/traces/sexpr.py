"""S-expressions with line numbers: the syntax of PDDL files and of AMLGym trajectories.

The text is cut into tokens — ``(``, ``)`` and atoms separated by white space — with ``;`` starting a comment
that runs to the end of the line. Atoms are lower-cased (PDDL names are case-insensitive). :func:`parse`
builds nested :class:`SList` values, each remembering the line of its opening parenthesis, so every later
check can name the file and the line. An unbalanced parenthesis, text after the last expression or a file
nested deeper than :data:`MAX_DEPTH` is an :class:`~onedemo.errors.InputError` with the line where it is.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from onedemo.errors import InputError
from onedemo.jsonfile import FILE_MAX_BYTES, read_text

MAX_DEPTH = 64
"""The deepest nesting of parentheses accepted."""

_TOKEN = re.compile(r";[^\n]*|\(|\)|[^\s();]+|\n|[^\S\n]+")


@dataclass(frozen=True)
class Atom:
    """A name or keyword, lower-cased, with its line."""

    text: str
    line: int


@dataclass(frozen=True)
class SList:
    """A parenthesised list, with the line of its ``(``."""

    items: tuple[Atom | SList, ...]
    line: int

    def head(self) -> str | None:
        """The first item when it is an atom (``:action``, ``define``, a predicate name), else ``None``."""
        if self.items and isinstance(self.items[0], Atom):
            return self.items[0].text
        return None


Expr = Atom | SList


def read_expression(path: Path) -> SList:
    """Reads a file holding exactly one parenthesised expression.

    Raises:
        InputError: The file is unreadable, not text, unbalanced, too deep, or holds anything else.
    """
    return parse(read_text(path, InputError, FILE_MAX_BYTES), str(path))


def parse(text: str, file: str) -> SList:
    """Parses the text of one file into its one top-level list (``file`` names it in errors)."""
    stack: list[tuple[list[Expr], int]] = []
    done: SList | None = None
    line = 1
    for match in _TOKEN.finditer(text):
        token = match.group()
        if token == "\n":
            line += 1
            continue
        if token.isspace() or token.startswith(";"):
            continue
        if done is not None:
            raise InputError(file, line, f"expected the end of the file after the expression, found {token!r}")
        if token == "(":
            if len(stack) >= MAX_DEPTH:
                raise InputError(file, line, f"expected at most {MAX_DEPTH} nested parentheses, found more")
            stack.append(([], line))
        elif token == ")":
            if not stack:
                raise InputError(file, line, "expected an expression, found a ')' that closes nothing")
            items, start = stack.pop()
            value = SList(tuple(items), start)
            if stack:
                stack[-1][0].append(value)
            else:
                done = value
        else:
            if not stack:
                raise InputError(file, line, f"expected '(', found {token!r}")
            stack[-1][0].append(Atom(token.lower(), line))
    if stack:
        raise InputError(file, stack[-1][1], "expected a ')' closing the '(' on this line, found the end of the file")
    if done is None:
        raise InputError(file, 1 if not text.strip() else line, "expected a parenthesised expression, found none")
    return done


def describe(expr: Expr) -> str:
    """A short text of an expression for an error message."""
    if isinstance(expr, Atom):
        return repr(expr.text)
    head = expr.head()
    return f"a list starting with {head!r}" if head else "a list"
