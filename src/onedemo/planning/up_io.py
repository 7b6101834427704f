"""Reading a task's PDDL text into unified-planning, once per text.

unified-planning's PDDL reader (pyparsing) costs more than Fast Downward's search on our small tasks, and
both the Fast Downward engine and the plan validator need the same parsed problem. :func:`read_up_problem`
parses a (domain, problem) text pair once and returns the same unified-planning ``Problem`` for the next
calls with that text; neither the planner nor the validator modifies it.
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from unified_planning.model import Problem


@lru_cache(maxsize=8)
def read_up_problem(domain_pddl: str, problem_pddl: str) -> Problem:
    """The unified-planning problem of the text (raises unified-planning's errors on bad text)."""
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import get_environment

    get_environment().credits_stream = None
    problem: Problem = PDDLReader().parse_problem_string(domain_pddl, problem_pddl)
    return problem
