"""User relations declared in a YAML file, on top of the default predicates: ``onedemo learn --predicates FILE``.

A user relation is true of a pair of nodes while every one of its conditions holds; a condition is one of the
package's measures (:data:`onedemo.scene.predicates.MEASURES`) below a threshold, with hysteresis: the relation
becomes true when the measure falls to ``enter`` and false only when it rises past ``exit``. For example::

    relations:
      - name: is_near
        kinds: [cube, cube]           # node kinds (gripper, object, spot), classes, or any
        words: "{0} is near {1}"      # optional; how the teacher reads it
        conditions:
          - {measure: xy_distance, enter: 0.08, exit: 0.10}
          - {measure: not_held, enter: 0, exit: 0}

:func:`load_predicates` validates every field once, naming file, line and field of a bad one, and returns the
default predicate set with the relations added in file order (a relation named like a default one replaces it).
The library keeps a copy of the file (``LIB/predicates.yaml``), so that planning and simulation ground scenes
with the very predicates the skills were learned with.
"""

from __future__ import annotations

import re
from pathlib import Path

from onedemo.errors import InputError
from onedemo.names import PDDL_KEYWORDS
from onedemo.scene.predicates import MEASURES, PredicateSet, default_predicates, measured_relation
from onedemo.scene.yamlfile import Fields, load_yaml_map

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


class PredicateFileError(InputError):
    """A predicates file is missing or malformed."""


def load_predicates(path: Path | str) -> PredicateSet:
    """The default predicates with the relations of a predicates file.

    Raises:
        PredicateFileError: The file is unreadable or a field is missing or malformed.
    """
    path = Path(path)
    top = Fields(load_yaml_map(path, PredicateFileError), path, PredicateFileError)
    predicates = default_predicates()
    derived = {d.name for d in predicates.derived}
    for item in top.items("relations"):
        name = item.string("name")
        reserved = name in derived or name in PDDL_KEYWORDS or name.startswith("is_a_") or name == "is_an_object"
        if not _NAME.match(name) or reserved:
            raise item.fail("name", f"expected a lower-case predicate name of a relation, found {name!r}")
        kinds = item.raw("kinds", "two node kinds or classes")
        if not (isinstance(kinds, list) and len(kinds) == 2 and all(isinstance(k, str) and k for k in kinds)):
            raise item.fail("kinds", f"expected two node kinds or classes such as [cube, spot], found {kinds!r}")
        measures = []
        for condition in item.items("conditions"):
            measure = condition.string("measure")
            if measure not in MEASURES:
                raise condition.fail("measure", f"expected one of {', '.join(sorted(MEASURES))}, found {measure!r}")
            enter, exit = condition.number("enter"), condition.number("exit")
            if exit < enter:
                raise condition.fail("exit", f"expected at least the enter threshold {enter}, found {exit}")
            measures.append((measure, enter, exit))
        words = item.string("words", f"{{0}} {name.removeprefix('is_').replace('_', ' ')} {{1}}")
        if "{0}" not in words or "{1}" not in words:
            raise item.fail("words", f"expected a sentence with {{0}} and {{1}}, found {words!r}")
        relation = measured_relation(name, (kinds[0], kinds[1]), measures, words)
        predicates = predicates.with_relation(relation)
    return predicates
