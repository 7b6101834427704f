"""How to plan: the one options value every plan request takes, from the command line to the campaign.

A :class:`PlanOptions` names the planner (a name of :data:`onedemo.planning.planners.PLANNERS`), the search
(``optimal=True`` for a shortest plan, ``False`` for the first plan a satisficing search finds, ``None`` for a
shortest plan when its search ends within a budget, else a satisficing one with a note:
:func:`onedemo.planning.session.search`), the time limit of the planner calls together, and the validator of a
found plan (``unified-planning`` reads the emitted PDDL text back; ``replay`` replays the plan in onedemo's own
STRIPS semantics, for batches of small tasks that the reference model checks again).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from onedemo.planning.planners import DEFAULT_PLANNER

Validator = Literal["unified-planning", "replay"]

DEFAULT_TIMEOUT_S = 60.0
"""The planner calls' time limit when none is given (``onedemo plan --timeout-s``)."""


@dataclass(frozen=True)
class PlanOptions:
    """How to plan.

    Attributes:
        planner: The planner's registry name.
        optimal: ``True`` for an optimal plan, ``False`` for a satisficing one, ``None`` for an optimal one when
            its search ends within :data:`onedemo.planning.session.OPTIMAL_BUDGET_S` (else a satisficing one).
        timeout_s: Time limit of the planner calls, together.
        validator: How a found plan is validated.
    """

    planner: str = DEFAULT_PLANNER
    optimal: bool | None = None
    timeout_s: float = DEFAULT_TIMEOUT_S
    validator: Validator = "unified-planning"
