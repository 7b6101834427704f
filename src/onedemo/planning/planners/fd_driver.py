"""Fast Downward run by its own driver on onedemo's PDDL text, for batches of small tasks.

The build of Fast Downward is the one the ``up-fast-downward`` wheel ships; only the way to it differs
from :mod:`onedemo.planning.planners.fast_downward`: the task's PDDL text is written to a temporary
directory and Fast Downward's driver is run on it directly (``lama-first``, or A* with LM-cut when
optimal), without unified-planning reading the text and writing it back. On the campaign's three-cube
tasks that round trip costs more than the search itself. The driver's exit code gives the status —
0 solved, 10/11 proven unsolvable, 21/23 out of time, 12 incomplete search — and its output is the log.
"""

from __future__ import annotations

import importlib.resources
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from onedemo.planning.task import PlanningTask, PlanResult, PlanStatus, Step

UNSOLVABLE = (10, 11)
OUT_OF_TIME = (21, 23)


class FastDownwardDriver:
    """Fast Downward from the ``up-fast-downward`` wheel, driven directly."""

    name = "fast-downward-driver"

    def solve(self, task: PlanningTask, timeout_s: float, optimal: bool = False) -> PlanResult:
        """Plans with Fast Downward's driver."""
        driver = importlib.resources.files("up_fast_downward").joinpath("downward/fast-downward.py")
        start = time.monotonic()
        with tempfile.TemporaryDirectory(prefix="onedemo-fd-") as tmp, importlib.resources.as_file(driver) as path:
            folder = Path(tmp)
            (folder / "domain.pddl").write_text(task.domain_pddl, encoding="utf-8")
            (folder / "problem.pddl").write_text(task.problem_pddl, encoding="utf-8")
            search = ["--search", "astar(lmcut())"] if optimal else []
            alias = [] if optimal else ["--alias", "lama-first"]
            cmd = [
                sys.executable,
                str(path),
                "--plan-file",
                "sas_plan",
                "--sas-file",
                "output.sas",
                *alias,
                "domain.pddl",
                "problem.pddl",
                *search,
            ]
            try:
                done = subprocess.run(cmd, cwd=folder, capture_output=True, text=True, timeout=timeout_s, check=False)
            except subprocess.TimeoutExpired as err:
                log = err.stdout if isinstance(err.stdout, str) else ""
                return PlanResult(
                    PlanStatus.TIMEOUT, (), self.name, f"no plan within {timeout_s:g} s", log, time.monotonic() - start
                )
            log = done.stdout + done.stderr
            elapsed = time.monotonic() - start
            plan = folder / "sas_plan"
            if done.returncode == 0 and plan.exists():
                steps = tuple(_step(line) for line in plan.read_text().splitlines() if line.startswith("("))
                return PlanResult(PlanStatus.SOLVED, steps, self.name, "", log, elapsed)
        if done.returncode in UNSOLVABLE:
            return PlanResult(
                PlanStatus.UNSOLVABLE_PROVEN, (), self.name, "Fast Downward proved the task unsolvable", log, elapsed
            )
        if done.returncode in OUT_OF_TIME:
            return PlanResult(PlanStatus.TIMEOUT, (), self.name, f"no plan within {timeout_s:g} s", log, elapsed)
        return PlanResult(
            PlanStatus.ERROR, (), self.name, f"Fast Downward's driver ended with code {done.returncode}", log, elapsed
        )


def _step(line: str) -> Step:
    name, *args = line.strip().strip("()").split()
    return Step(name, tuple(args))
