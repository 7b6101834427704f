"""The planners behind ``onedemo plan --planner``: one small interface, a plain dict registry.

A planner has a ``name`` and ``solve(task, timeout_s, optimal) -> SearchResult``; it runs in a temporary
directory, stops after ``timeout_s`` and reports its outcome as a :class:`onedemo.planning.task.PlanStatus`.
``fast-downward`` (the default) runs Fast Downward through unified-planning; ``fast-downward-driver`` runs the
same Fast Downward build with its own driver, for batches of small tasks (the campaign); ``pyperplan`` is the
pure Python fallback.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

from onedemo.planning.planners.fast_downward import FastDownward
from onedemo.planning.planners.fd_driver import FastDownwardDriver
from onedemo.planning.planners.pyperplan_planner import Pyperplan
from onedemo.planning.task import PlanningTask, SearchResult


class Planner(Protocol):
    """What every planner offers."""

    name: str

    def solve(self, task: PlanningTask, timeout_s: float, optimal: bool = False) -> SearchResult:
        """Plans for ``task`` within ``timeout_s`` seconds (an optimal search when ``optimal``)."""
        ...


PLANNERS: dict[str, Callable[[], Planner]] = {
    FastDownward.name: FastDownward,
    FastDownwardDriver.name: FastDownwardDriver,
    Pyperplan.name: Pyperplan,
}
DEFAULT_PLANNER = FastDownward.name


def get_planner(name: str) -> Planner:
    """The planner registered as ``name`` (``KeyError`` when there is none)."""
    return PLANNERS[name]()
