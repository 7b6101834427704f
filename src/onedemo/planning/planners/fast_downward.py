"""Fast Downward through unified-planning's ``OneshotPlanner``.

The task's own PDDL text is read with unified-planning's PDDL reader and solved by the engine
``fast-downward`` with the ``lama-first`` alias, or by ``fast-downward-opt`` (A* with LM-cut) for an optimal
plan. unified-planning runs the planner in a temporary directory and kills it after the timeout. Its
statuses map onto ours: solved (satisficing or optimal), proven unsolvable, timeout; anything else — an
incomplete search that gave up, a crash, a parse failure — is an error whose reason says which.
"""

from __future__ import annotations

import time
from typing import Any

from onedemo.planning.task import PlanningTask, PlanResult, PlanStatus, Step

ALIAS = "lama-first"


class FastDownward:
    """Fast Downward, ``lama-first`` by default, A* with LM-cut when optimal."""

    name = "fast-downward"

    def solve(self, task: PlanningTask, timeout_s: float, optimal: bool = False) -> PlanResult:
        """Plans with Fast Downward."""
        from unified_planning.engines import PlanGenerationResultStatus as UpStatus
        from unified_planning.exceptions import UPException
        from unified_planning.io import PDDLReader
        from unified_planning.shortcuts import OneshotPlanner, get_environment

        get_environment().credits_stream = None
        start = time.monotonic()
        try:
            problem = PDDLReader().parse_problem_string(task.domain_pddl, task.problem_pddl)
        except (UPException, SyntaxError, ValueError) as err:
            return PlanResult(PlanStatus.ERROR, (), self.name, f"unified-planning could not read the task: {err}")
        engine, params = ("fast-downward-opt", {}) if optimal else ("fast-downward", {"fast_downward_alias": ALIAS})
        with OneshotPlanner(name=engine, params=params) as planner:
            result: Any = planner.solve(problem, timeout=timeout_s)
        elapsed = time.monotonic() - start
        log = "".join(m.message for m in result.log_messages or ())
        status = result.status
        if status in (UpStatus.SOLVED_SATISFICING, UpStatus.SOLVED_OPTIMALLY) and result.plan is not None:
            steps = tuple(
                Step(a.action.name, tuple(p.object().name for p in a.actual_parameters)) for a in result.plan.actions
            )
            return PlanResult(PlanStatus.SOLVED, steps, self.name, "", log, elapsed)
        if status == UpStatus.UNSOLVABLE_PROVEN:
            return PlanResult(
                PlanStatus.UNSOLVABLE_PROVEN, (), self.name, "Fast Downward proved the task unsolvable", log, elapsed
            )
        if status == UpStatus.TIMEOUT:
            return PlanResult(PlanStatus.TIMEOUT, (), self.name, f"no plan within {timeout_s:g} s", log, elapsed)
        return PlanResult(
            PlanStatus.ERROR, (), self.name, f"Fast Downward ended with status {status.name}", log, elapsed
        )
