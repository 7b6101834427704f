"""The pendant's learner: a stopped demonstration written as a log and learned into the library.

:func:`learn_demonstration` writes the segment's records as a demonstration log (docs/formats.md) under
``LIB/logs/teach-NNN.jsonl`` and learns it with :func:`onedemo.app.learn.learn_into_library`, exactly as
``onedemo learn LOG --library LIB`` would; when the learner refuses the segment (a malformed one, or one that
changed no relation between objects: nothing learned from nothing), the log is removed again and no skill was
written. It runs outside the physics thread, so the live view goes on meanwhile. :class:`Learner` keeps what the
session needs of the library between requests: its predicates and how many skills it holds.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from onedemo.app.learn import LearnResult, learn_into_library
from onedemo.codegen.cell import CellConfig
from onedemo.demo.log import write_log
from onedemo.demo.log_codec import Record
from onedemo.errors import InputError, error_line
from onedemo.jsonfile import JsonObject
from onedemo.library import load_library
from onedemo.pendant.editing import LibraryEditor
from onedemo.pendant.recording import LOGS_DIR
from onedemo.pendant.refused import PendantError
from onedemo.scene.model import Header
from onedemo.scene.predicates import PredicateSet


def learn_demonstration(
    log: Path, header: Header, records: list[Record], library: Path, cell: CellConfig | None
) -> LearnResult:
    """Writes the demonstration's log and learns it into the library.

    Raises:
        PendantError: The learner refused the segment, or it changed no relation (422); the log is removed again.
    """
    write_log(log, header, records)
    try:
        result = learn_into_library([log], library, cell=cell)
    except InputError as err:
        log.unlink(missing_ok=True)
        raise PendantError(f"nothing learned from this demonstration: {error_line(err)}", 422) from err
    if result.refused:
        log.unlink(missing_ok=True)
        raise PendantError(result.refused[0].reason, 422)
    return result


class Learner:
    """The library as the session sees it: predicates, the number of skills, and learning into it.

    Args:
        editor: The library's editor (cards and edits).
    """

    def __init__(self, editor: LibraryEditor) -> None:
        self.editor = editor
        self.library = editor.library
        lib = load_library(self.library, must_exist=False)
        self.predicates: PredicateSet = lib.predicates
        self.skills = len(lib.skills)

    def learn(self, log: Path, header: Header, records: list[Record]) -> JsonObject:
        """Learns a stopped segment; the cards of what it taught, with each one's outcome, and the log."""
        result = learn_demonstration(log, header, records, self.library, self.editor.cell)
        self.predicates = result.library.predicates
        self.skills = len(result.library.skills)
        cards = self.editor.cards([item.skill for item in result.learned])
        cards = [{**card, "outcome": item.outcome} for card, item in zip(cards, result.learned, strict=True)]
        return {"skills": cards, "log": str(log), "download": f"{LOGS_DIR}/{log.name}"}

    def edited(self, doc: dict[str, Any]) -> JsonObject:
        """Notes the library after an edit (its skill count); the document as it was."""
        self.skills = len(doc["skills"])
        return doc
