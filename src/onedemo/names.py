"""Reversible sanitising of user names for PDDL and generated code.

Object and class names come from users and cameras and may hold anything: spaces, quotes, unicode, PDDL
keywords, a name equal to a class. :func:`pddl_name` maps a name injectively to a legal, lower-case PDDL
name that can never become code: the characters ``a-z``, ``0-9`` and ``_`` stay; every other character,
upper case included, becomes ``-<hex code point>-``. A result that does not start with a letter, that is
reserved (a PDDL keyword, a type name) or that already starts with ``o-`` gets the prefix ``o-``.
:func:`original_name` inverts it without any context: strip one leading ``o-``, then decode the escapes.

Identifiers for generated Python-syntax code (DRL parameters) are built from the same alphabet with
:func:`code_identifier`; they need only be unique within one function.
"""

from __future__ import annotations

import keyword
import re

PDDL_KEYWORDS = frozenset(
    {
        "and",
        "or",
        "not",
        "imply",
        "exists",
        "forall",
        "when",
        "either",
        "define",
        "domain",
        "problem",
        "object",
        "objects",
        "types",
        "constants",
        "predicates",
        "action",
        "parameters",
        "precondition",
        "effect",
        "init",
        "goal",
        "requirements",
        "increase",
        "decrease",
        "number",
        "at",
        "over",
        "start",
        "end",
        "all",
        "minimize",
        "maximize",
        "total-cost",
        "item",
    }
)
PREFIX = "o-"
_KEEP = re.compile(r"[a-z0-9_]")
_ESCAPE = re.compile(r"-([0-9a-f]+)-")


def pddl_name(name: str, reserved: frozenset[str] = frozenset()) -> str:
    """The legal PDDL name of a user name (injective; :func:`original_name` inverts it).

    Args:
        name: A non-empty string.
        reserved: Names the result must not equal (type names of the domain, for objects).

    Returns:
        A name matching ``[a-z][a-z0-9_-]*``.
    """
    if not name:
        raise ValueError("expected a non-empty name")
    base = "".join(c if _KEEP.fullmatch(c) else f"-{ord(c):x}-" for c in name)
    if not base[0].isalpha() or not base[0].isascii() or base in PDDL_KEYWORDS or base in reserved:
        return PREFIX + base
    if base.startswith(PREFIX):
        return PREFIX + base
    return base


def original_name(pddl: str) -> str:
    """Inverts :func:`pddl_name`."""
    base = pddl.removeprefix(PREFIX)
    return _ESCAPE.sub(lambda m: chr(int(m.group(1), 16)), base)


def type_name(cls: str) -> str:
    """The PDDL type of a node class (the same encoding, never colliding with PDDL keywords)."""
    return pddl_name(cls)


CODE_RESERVED = frozenset(
    {
        "gripper_close",
        "gripper_open",
        "movel",
        "movej",
        "posx",
        "posj",
        "set_user_cart_coord",
        "overwrite_user_cart_coord",
        "set_velx",
        "set_accx",
        "set_tcp",
        "set_standard_digital_out",
        "set_digital_output",
        "set_digital_out",
        "wait",
        "sleep",
        "onedemo_program",
        "pose_trans",
        "movep",
        "def",
        "end",
        "DR_WORLD",
        "DR_BASE",
    }
)
"""Names of DRL and URScript built-ins and of onedemo's own helpers: a skill function must not take them."""


CODE_AVOIDED = frozenset({"posx", "movel", "wait", "user", "ref"})
"""The names :func:`code_identifier` never returns (besides Python keywords): it appends ``_`` to them."""


def code_identifier(text: str) -> str:
    """A Python identifier made of ``[a-z0-9_]`` from any text (not reversible, never a keyword)."""
    ident = re.sub(r"[^a-z0-9_]", "_", text.lower()).strip("_") or "x"
    if ident[0].isdigit():
        ident = "n" + ident
    if keyword.iskeyword(ident) or ident in CODE_AVOIDED:
        ident += "_"
    return ident


def user_skill_name(text: str) -> str:
    """A skill name chosen by a user (``learn --name``) as a code identifier.

    Raises:
        ValueError: The name has no letter or digit, so nothing of it would survive.
    """
    if not re.search(r"[a-z0-9]", text.lower()):
        raise ValueError(f"expected a skill name with at least one letter or digit, found {text!r}")
    return code_identifier(text)
