"""Fast Downward through unified-planning's engines ``fast-downward`` and ``fast-downward-opt``.

The task's own PDDL text is read with unified-planning's PDDL reader and solved by the engine that
unified-planning registers as ``fast-downward`` (alias ``lama-first``), or as ``fast-downward-opt`` (A* with
LM-cut) for an optimal plan. unified-planning runs the planner in a fresh temporary directory and kills it
after the timeout; the engine classes are used directly, with one change: Fast Downward's intermediate
``output.sas`` goes into that temporary directory too instead of the working directory, so concurrent calls
never share it and nothing is left behind. Statuses map onto ours: solved (satisficing or optimal), proven
unsolvable, timeout; anything else — an incomplete search that gave up, a crash, a parse failure — is an
error whose reason says which, with Fast Downward's own message and the skill it was reading
(:func:`onedemo.planning.planners.failure.failure_reason`).
"""

from __future__ import annotations

import os
import time
from typing import TYPE_CHECKING

from onedemo.planning.planners.failure import failure_reason
from onedemo.planning.task import PlanningTask, PlanStatus, SearchResult, Step
from onedemo.planning.up_io import read_up_problem

if TYPE_CHECKING:
    from unified_planning.engines import Engine

ALIAS = "lama-first"


class FastDownward:
    """Fast Downward, ``lama-first`` by default, A* with LM-cut when optimal."""

    name = "fast-downward"

    def solve(self, task: PlanningTask, timeout_s: float, optimal: bool = False) -> SearchResult:
        """Plans with Fast Downward."""
        from unified_planning.engines import PlanGenerationResult
        from unified_planning.engines import PlanGenerationResultStatus as UpStatus
        from unified_planning.exceptions import UPException
        from unified_planning.shortcuts import get_environment

        get_environment().credits_stream = None
        start = time.monotonic()
        try:
            problem = read_up_problem(task.domain_pddl, task.problem_pddl)
        except (UPException, SyntaxError, ValueError) as err:
            return SearchResult(PlanStatus.ERROR, (), self.name, f"unified-planning could not read the task: {err}")
        with _engine(optimal) as planner:
            result: PlanGenerationResult = planner.solve(problem, timeout=timeout_s)
        elapsed = time.monotonic() - start
        log = "".join(m.message for m in result.log_messages or ())
        status = result.status
        if status in (UpStatus.SOLVED_SATISFICING, UpStatus.SOLVED_OPTIMALLY) and result.plan is not None:
            steps = tuple(
                Step(a.action.name, tuple(p.object().name for p in a.actual_parameters)) for a in result.plan.actions
            )
            return SearchResult(PlanStatus.SOLVED, steps, self.name, "", log, elapsed)
        if status == UpStatus.UNSOLVABLE_PROVEN:
            reason = "Fast Downward proved the task unsolvable"
            return SearchResult(PlanStatus.UNSOLVABLE_PROVEN, (), self.name, reason, log, elapsed)
        if status == UpStatus.TIMEOUT:
            return SearchResult(PlanStatus.TIMEOUT, (), self.name, f"no plan within {timeout_s:g} s", log, elapsed)
        reason = failure_reason(f"Fast Downward ended with status {status.name}", log)
        return SearchResult(PlanStatus.ERROR, (), self.name, reason, log, elapsed)


def _engine(optimal: bool) -> Engine:
    """unified-planning's Fast Downward engine, keeping ``output.sas`` in the call's temporary directory."""
    from up_fast_downward import FastDownwardOptimalPDDLPlanner, FastDownwardPDDLPlanner

    base: type[Engine] = FastDownwardOptimalPDDLPlanner if optimal else FastDownwardPDDLPlanner

    class InTempDir(base):  # type: ignore[misc]
        def _get_cmd(self, domain_filename: str, problem_filename: str, plan_filename: str) -> list[str]:
            cmd: list[str] = super()._get_cmd(domain_filename, problem_filename, plan_filename)
            sas = os.path.join(os.path.dirname(domain_filename), "output.sas")
            return [*cmd[:2], "--sas-file", sas, *cmd[2:]]

    return InTempDir() if optimal else InTempDir(fast_downward_alias=ALIAS)
