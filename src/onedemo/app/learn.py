"""Learning demonstrations into a skill library: the use case behind ``onedemo learn``.

Every log is read and validated first, so one bad file leaves the library untouched. Then each start/stop
segment (cut at the gripper events too with ``split``) becomes a skill through :func:`onedemo.skill.extract.extract`,
in log order, named by the user's next ``--name`` or by what it does, never clashing with a skill already in the
library. :func:`learn_segments` is the one learning loop of onedemo: the command line, the demo, the study and
the tests all call it. :func:`save_skills` renders the library's files (the domain with
:func:`onedemo.planning.pddl.format_domain`, one DRL function per skill with :func:`onedemo.codegen.drl.drl_skill_file`)
and writes them with :func:`onedemo.library.save_library`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from onedemo.codegen.drl import drl_skill_file
from onedemo.demo.log import read_log
from onedemo.demo.segment import Segment, segments
from onedemo.library import DOMAIN_FILE, SKILLS_DIR, Library, load_library, save_library
from onedemo.names import code_identifier
from onedemo.planning.pddl import format_domain
from onedemo.scene.predicates import PredicateSet, default_predicates
from onedemo.skill.conditions import DEFAULT, Method
from onedemo.skill.extract import extract
from onedemo.skill.model import Skill


@dataclass(frozen=True)
class LearnResult:
    """What a learn call did.

    Attributes:
        library: The library as written.
        learned: The new skills, in demonstration order.
    """

    library: Library
    learned: tuple[Skill, ...]


def learn_segments(
    demonstrated: Iterable[Segment],
    taken: Iterable[str] = (),
    names: Sequence[str | None] = (),
    method: Method = DEFAULT,
) -> list[Skill]:
    """One skill per segment, in order.

    Args:
        demonstrated: The segments.
        taken: Skill names already in use; each new skill's name avoids them and the names learned before it.
        names: Names for the first skills (``None``: derive one); the rest are derived.
        method: The extraction rules.

    Returns:
        The skills, in segment order.
    """
    used = list(taken)
    learned: list[Skill] = []
    for i, segment in enumerate(demonstrated):
        name = names[i] if i < len(names) else None
        skill = extract(segment, taken=used, name=name, method=method)
        used.append(skill.name)
        learned.append(skill)
    return learned


def learn_into_library(
    logs: Sequence[Path | str], library: Path | str, names: Sequence[str] = (), split: bool = False
) -> LearnResult:
    """Learns every segment of the logs into the library folder (created when missing).

    Raises:
        InputError: A log or the library is malformed or the library cannot be written; nothing is written then.
    """
    current = load_library(library, must_exist=False)
    parsed = [read_log(path) for path in logs]
    demonstrated = [segment for log in parsed for segment in segments(log, split=split)]
    learned = learn_segments(demonstrated, current.names, [code_identifier(n) for n in names])
    written = save_skills(library, [*current.skills, *learned])
    return LearnResult(written, tuple(learned))


def library_files(skills: Sequence[Skill], predicates: PredicateSet | None = None) -> dict[str, str]:
    """The rendered files of a library besides the records: the domain and one DRL file per skill."""
    files = {DOMAIN_FILE: format_domain(skills, predicates or default_predicates())}
    for skill in skills:
        files[f"{SKILLS_DIR}/{skill.name}.drl"] = drl_skill_file(skill)
    return files


def save_skills(library: Path | str, skills: Sequence[Skill], predicates: PredicateSet | None = None) -> Library:
    """Writes a whole library: records, domain and programs.

    Raises:
        LibraryError: The folder cannot be written.
    """
    ordered = sorted(skills, key=lambda s: s.name)
    return save_library(library, ordered, library_files(ordered, predicates))
