r"""Goals given as PDDL facts (``--goal-facts "(is_stacked_on red green)"``), checked against the domain.

The text is a sequence of literals, optionally wrapped in one ``(and …)``; a literal is ``(label arg…)`` or
``(not (label arg…))``. An argument is a bare token or a double-quoted string (``"my cube"``, with ``\"``
for a quote) and names an object either by its PDDL name or by its original name. Every literal is checked:
the predicate must be one of the domain's, the arity must match, every object must exist and be of a type
the predicate accepts. Every failure is a :class:`onedemo.errors.GoalError` saying what was expected and what
was found. Parentheses nest at most :data:`MAX_DEPTH` deep, so a hostile text is refused in one pass, never
by exhausting the stack.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from onedemo.errors import GoalError
from onedemo.names import original_name, pddl_name
from onedemo.planning.pddl import Domain
from onedemo.planning.problem import Fact

SOURCE = "--goal-facts"
MAX_DEPTH = 64
"""Parentheses nest at most this deep, as at the pendant: ``(and (not (fact)))`` needs three; deeper text is refused."""
_TOKEN = re.compile(r'\s*(?:(\()|(\))|"((?:[^"\\]|\\.)*)"|([^\s()"]+))')

Tree = str | list["Tree"]


def parse_goal_facts(text: str, domain: Domain, objects: Mapping[str, str], source: str = SOURCE) -> tuple[Fact, ...]:
    """Parses and checks goal facts.

    Args:
        text: The facts.
        domain: The domain whose predicates the facts may use.
        objects: PDDL object name → PDDL type, the problem's objects.
        source: Where the text came from, for errors.

    Returns:
        The goal literals, sorted.

    Raises:
        GoalError: The text is malformed or names unknown predicates or objects.
    """
    trees = _parse(text, source)
    if len(trees) == 1 and isinstance(trees[0], list) and trees[0][:1] == ["and"]:
        trees = trees[0][1:]
    if not trees:
        raise GoalError(source, 0, "expected at least one fact like (is_stacked_on red green), found none")
    return tuple(sorted({_literal(tree, domain, objects, source) for tree in trees}))


def _parse(text: str, source: str) -> list[Tree]:
    stack: list[list[Tree]] = [[]]
    position = 0
    while position < len(text.rstrip()):
        match = _TOKEN.match(text, position)
        if match is None:
            raise GoalError(source, 0, f"expected a fact, found {text[position:]!r}")
        position = match.end()
        if match.group(1):
            if len(stack) > MAX_DEPTH:
                raise GoalError(
                    source,
                    0,
                    f"expected facts nested at most {MAX_DEPTH} parentheses deep, like (and (not (fact))), "
                    f"found deeper nesting at character {match.start(1) + 1}",
                )
            stack.append([])
        elif match.group(2):
            if len(stack) == 1:
                raise GoalError(source, 0, "expected balanced parentheses, found an extra ')'")
            done = stack.pop()
            stack[-1].append(done)
        elif match.group(3) is not None:
            stack[-1].append("\0" + re.sub(r"\\(.)", r"\1", match.group(3)))  # \0 marks a quoted name
        else:
            stack[-1].append(match.group(4))
    if len(stack) != 1:
        raise GoalError(source, 0, "expected balanced parentheses, found a '(' never closed")
    return stack[0]


def _literal(tree: Tree, domain: Domain, objects: Mapping[str, str], source: str) -> Fact:
    if not isinstance(tree, list) or not tree:
        raise GoalError(source, 0, f"expected a fact in parentheses, found {_show(tree)}")
    if tree[0] == "not":
        if len(tree) != 2:
            raise GoalError(source, 0, f"expected (not (fact)), found {_show(tree)}")
        inner = _literal(tree[1], domain, objects, source)
        return Fact(inner.label, inner.args, True)
    label, *args = tree
    if not isinstance(label, str) or label not in domain.predicates:
        known = ", ".join(sorted(domain.predicates))
        raise GoalError(source, 0, f"expected a predicate of the domain ({known}), found {_show(label)}")
    signature = domain.predicates[label]
    if len(args) != len(signature):
        raise GoalError(source, 0, f"({label} …): expected {len(signature)} argument(s), found {len(args)}")
    names = tuple(_object(arg, domain, objects, source) for arg in args)
    for name, wanted in zip(names, signature, strict=True):
        if wanted not in domain.ancestors(objects[name]):
            raise GoalError(
                source,
                0,
                f"({label} …): expected an argument of type {wanted}, "
                f"found {original_name(name)!r} of type {objects[name]}",
            )
    return Fact(label, names)


def _object(arg: Tree, domain: Domain, objects: Mapping[str, str], source: str) -> str:
    if not isinstance(arg, str):
        raise GoalError(source, 0, f"expected an object name, found {_show(arg)}")
    quoted = arg.startswith("\0")
    text = arg.removeprefix("\0")
    if not quoted and text in objects:
        return text
    if text:
        sanitised = pddl_name(text, domain.reserved)
        if sanitised in objects:
            return sanitised
    known = ", ".join(sorted(original_name(o) for o in objects))
    raise GoalError(source, 0, f"expected an object of the init scene ({known}), found {text!r}")


def _show(tree: Tree) -> str:
    if isinstance(tree, str):
        return repr(tree.removeprefix("\0"))
    return "(" + " ".join(_show(t).strip("'") if isinstance(t, str) else _show(t) for t in tree) + ")"
