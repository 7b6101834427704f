"""pyperplan, the pure-Python fallback planner, run as a child process in a temporary directory.

pyperplan reads typed STRIPS only, so the task is first compiled (:mod:`onedemo.planning.planners.strips`):
negative preconditions and inequalities become positive atoms, and the plan found for the compiled task is
the plan of the original one. The domain and problem are written to a fresh temporary directory and
``python -m pyperplan`` runs there — greedy best-first search with the FF heuristic, or A* with LM-cut when
an optimal plan is asked for — and is killed after the timeout. Both searches are complete and prune only
relaxed dead ends, so "No solution could be found" proves the task unsolvable.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

from onedemo.planning.pddl import format_domain_model
from onedemo.planning.planners.strips import compile_strips
from onedemo.planning.problem import format_problem
from onedemo.planning.task import PlanningTask, PlanStatus, SearchResult, Step

NO_SOLUTION = "No solution could be found"


class Pyperplan:
    """pyperplan: ``gbf`` with ``hff``, or ``astar`` with ``lmcut`` when optimal."""

    name = "pyperplan"

    def solve(self, task: PlanningTask, timeout_s: float, optimal: bool = False) -> SearchResult:
        """Plans with pyperplan."""
        domain, problem = compile_strips(task.domain, task.problem)
        search, heuristic = ("astar", "lmcut") if optimal else ("gbf", "hff")
        start = time.monotonic()
        with tempfile.TemporaryDirectory(prefix="onedemo-pyperplan-") as folder:
            work = Path(folder)
            (work / "domain.pddl").write_text(format_domain_model(domain), encoding="utf-8")
            (work / "problem.pddl").write_text(format_problem(problem), encoding="utf-8")
            command = [sys.executable, "-m", "pyperplan", "-s", search, "-H", heuristic, "domain.pddl", "problem.pddl"]
            try:
                done = subprocess.run(command, cwd=work, capture_output=True, text=True, timeout=timeout_s, check=False)
            except subprocess.TimeoutExpired as err:
                log = _text(err.stdout) + _text(err.stderr)
                return SearchResult(
                    PlanStatus.TIMEOUT, (), self.name, f"no plan within {timeout_s:g} s", log, timeout_s
                )
            elapsed = time.monotonic() - start
            log = done.stdout + done.stderr
            solution = work / "problem.pddl.soln"
            if done.returncode == 0 and solution.exists():
                steps = tuple(_step(line) for line in solution.read_text(encoding="utf-8").splitlines() if line.strip())
                return SearchResult(PlanStatus.SOLVED, steps, self.name, "", log, elapsed)
        if done.returncode == 0 and NO_SOLUTION in log:
            return SearchResult(
                PlanStatus.UNSOLVABLE_PROVEN, (), self.name, "pyperplan exhausted the search space", log, elapsed
            )
        return SearchResult(
            PlanStatus.ERROR, (), self.name, f"pyperplan exited with code {done.returncode}", log, elapsed
        )


def _step(line: str) -> Step:
    skill, *args = line.strip().strip("()").split()
    return Step(skill, tuple(args))


def _text(value: str | bytes | None) -> str:
    if value is None:
        return ""
    return value.decode(errors="replace") if isinstance(value, bytes) else value
