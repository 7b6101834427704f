"""The campaign's report as data: the JSON-able ``report.json`` built from a :class:`CampaignResult`.

Rates are fractions in [0, 1] of all problems posed to a domain (``plan_valid`` and ``execution_success`` as
fractions of all problems too, not of the solved ones). The headline ("overall") is onedemo's default method;
the paper's rules and the other variants are the ablations. A failure is explained by the domain (volunteer),
the problem (init and goal arrangement), and the reason: the missing-skill diagnosis when no plan was found,
the reference model's objection when the plan is invalid, or the step and fact at which execution failed.
Execution is measured open loop (the program as written) and closed loop (each skill's frames re-measured
before it runs).

Each domain also gets its *ceiling* (:mod:`onedemo.study.ceiling`): the fraction of its problems the
reference model can solve with the kinds of action its skills provide, the most any planner could find with
them; and, when that is below one, the *best case* over every choice of N distinct arrangements of the cell.
With ``--faults`` the report gains ``faults``: per fault kind, the share of the default method's valid plans
that still reach the goal with one seeded fault, the false successes, the extra steps, the simulated time from
the deviation to the end, and every run that ended without the goal; without it the report is as before.
The report holds no wall times, so a seed gives the same bytes on every run; the markdown
(:mod:`onedemo.study.markdown`) and the plots (:mod:`onedemo.study.plots`) are drawn from it alone.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from typing import Literal, NotRequired, TypedDict

from onedemo.skill.model import Skill
from onedemo.study.arrangement import Arrangement
from onedemo.study.ceiling import REFERENCE_VERBS, best_case, ceiling, reachable
from onedemo.study.reference import KINDS, classify
from onedemo.study.results import VARIANTS, CampaignResult, Demonstration, FaultOutcome, Outcome, OutcomeJson

Measure = Literal["planning_success", "plan_valid", "execution_success", "execution_success_closed_loop"]
MEASURES: tuple[Measure, ...] = ("planning_success", "plan_valid", "execution_success", "execution_success_closed_loop")
HEADLINE = "default"


class Rates(TypedDict):
    """The four rates of a set of problems, as fractions of all of them (closed loop ``None``: not measured)."""

    planning_success: float
    plan_valid: float
    execution_success: float
    execution_success_closed_loop: float | None


class Counted(Rates):
    """The rates with the number of problems."""

    problems: int


class Overall(Counted):
    """``overall``: the headline method's rates, its planner, the ceiling and the best case."""

    method: str
    planner: str
    ceiling: float
    best_case: float


class DomainRow(Counted):
    """One row of ``domains``: a volunteer's domain under the headline method (the Table 4 analogue)."""

    volunteer: int
    style: str
    skills: int
    kinds: dict[str, int]
    demonstration_time_s: float
    demonstration_time: str
    missing: list[str]
    reference_actions: list[str]
    ceiling: float
    best_case: float


class Ablation(Counted):
    """One variant of ``ablations``: what it is and its rates."""

    words: str


class Hysteresis(TypedDict):
    """``hysteresis``: the spurious flips with and without it, and their window."""

    spurious_flips: dict[str, int]
    window_s: float


class NonAtomic(TypedDict):
    """One method of ``non_atomic``: its plans that use a non-atomic skill, and how they executed."""

    plans: int
    plans_with_non_atomic_steps: int
    executed: int
    execution_success: float | None
    executed_closed_loop: int


class ArrangementRow(TypedDict):
    """One of ``arrangements``."""

    index: int
    arrangement: str


class Failure(OutcomeJson):
    """One of ``failures``: a problem the headline method did not execute, its stage and the reference's verdict."""

    stage: str
    reference: str


class FaultKind(TypedDict):
    """One kind of ``faults.kinds``: what its faulted runs did."""

    runs: int
    injected: int
    reached: int
    goal_rate: float | None
    false_successes: int
    no_plan: int
    other_failures: int
    extra_steps_mean: float | None
    extra_steps_max: int | None
    replanned_steps_mean: float | None
    over_optimal_mean: float | None
    over_optimal_max: int | None
    over_optimal_runs: int
    recoveries_mean: float | None
    recovery_sim_s_mean: float | None
    recovery_sim_s_max: float | None
    detected: dict[str, int]


class FaultFailure(TypedDict):
    """One of ``faults.failures``: a faulted run that fired and did not reach the goal."""

    kind: str
    seed: int
    planned_steps: int
    step: int | None
    detected: str | None
    reason: str


class FaultReport(TypedDict):
    """``faults`` (with ``--faults``): per kind, what the faulted runs of the default method's valid plans did."""

    method: str
    programs: int
    kinds: dict[str, FaultKind]
    failures: list[FaultFailure]


class Report(TypedDict):
    """``report.json``."""

    format: str
    version: int
    overall: Overall
    domains: list[DomainRow]
    ablations: dict[str, Ablation]
    hysteresis: Hysteresis
    non_atomic: dict[str, NonAtomic]
    arrangements: list[ArrangementRow]
    failures: list[Failure]
    work: dict[str, int]
    faults: NotRequired[FaultReport]
    sizes: NotRequired[list[dict[str, object]]]
    """The size variant's rows (``--sizes``, added by the command line)."""


def rates(outcomes: Sequence[Outcome]) -> Counted:
    """Counts and rates of a set of outcomes."""
    n = len(outcomes)
    return {
        "problems": n,
        "planning_success": sum(o.planned for o in outcomes) / n if n else 0.0,
        "plan_valid": sum(o.valid for o in outcomes) / n if n else 0.0,
        "execution_success": sum(o.executed for o in outcomes) / n if n else 0.0,
        "execution_success_closed_loop": _closed_loop_rate(outcomes),
    }


def _closed_loop_rate(outcomes: Sequence[Outcome]) -> float | None:
    """The closed-loop execution rate, ``None`` when closed loop was not measured."""
    if any(o.executed_closed_loop is None for o in outcomes):
        return None
    return sum(bool(o.executed_closed_loop) for o in outcomes) / len(outcomes) if outcomes else 0.0


def ablation_names(report: Report) -> list[str]:
    """The report's variants in the campaign's order (JSON sorts them by name)."""
    return variant_order(report["ablations"])


def variant_order(names: Iterable[str]) -> list[str]:
    """Variant names in the campaign's order (unknown names last, by name)."""
    order = [v.name for v in VARIANTS]
    return sorted(names, key=lambda n: (order.index(n) if n in order else len(order), n))


def mmss(seconds: float) -> str:
    """``m:ss``."""
    total = round(seconds)
    return f"{total // 60}:{total % 60:02d}"


def build_report(result: CampaignResult) -> Report:
    """The report as JSON."""
    by_variant: dict[str, list[Outcome]] = {}
    for outcome in result.outcomes:
        by_variant.setdefault(outcome.variant, []).append(outcome)
    headline = HEADLINE if HEADLINE in by_variant else result.variants[0].name
    main = by_variant[headline]
    arrangements = [v.left for v in result.volunteers]
    taught = {
        d.volunteer.index: _reference_actions(result.skills[(headline, d.volunteer.index)])
        for d in result.demonstrations
    }
    tops = {index: ceiling(arrangements, verbs) for index, verbs in taught.items()}
    bests = _best_cases(arrangements, taught, tops)
    problems_per_domain = len(arrangements) ** 2 - len(arrangements)
    domains = []
    for demo in result.demonstrations:
        index = demo.volunteer.index
        mine = [o for o in main if o.volunteer == index]
        skills = result.skills[(headline, index)]
        domains.append(_domain(demo, mine, skills, taught[index], tops[index], bests[index] / problems_per_domain))
    failures: list[Failure] = [
        {
            **o.to_json(),
            "stage": _stage(o),
            "reference": _reference_verdict(o, taught[o.volunteer], arrangements) if not o.planned else "",
        }
        for o in main
        if not o.executed
    ]
    report: Report = {
        "format": "onedemo-study",
        "version": 1,
        "overall": {
            "method": headline,
            "planner": f"{result.planning.planner} ({'optimal' if result.planning.optimal else 'satisficing'})",
            **rates(main),
            "ceiling": sum(d["ceiling"] * d["problems"] for d in domains) / len(main) if main else 0.0,
            "best_case": sum(bests[d.volunteer.index] for d in result.demonstrations) / len(main) if main else 0.0,
        },
        "domains": domains,
        "ablations": {v.name: {"words": v.words, **rates(by_variant.get(v.name, []))} for v in result.variants},
        "hysteresis": {"spurious_flips": dict(result.flips), "window_s": 0.5},
        "non_atomic": _non_atomic(by_variant),
        "arrangements": [{"index": v.index, "arrangement": v.left.describe()} for v in result.volunteers],
        "failures": failures,
        "work": dict(result.counts),
    }
    if result.faults:
        report["faults"] = fault_report(result.faults)
    return report


def fault_report(outcomes: Sequence[FaultOutcome]) -> FaultReport:
    """``faults`` of ``report.json``: per kind, what the faulted runs of the default method's valid plans did."""
    kinds: dict[str, list[FaultOutcome]] = {}
    for outcome in outcomes:
        kinds.setdefault(outcome.kind, []).append(outcome)
    return {
        "method": HEADLINE,
        "programs": max((len(runs) for runs in kinds.values()), default=0),
        "kinds": {kind: _fault_kind(runs) for kind, runs in kinds.items()},
        "failures": [
            {
                "kind": o.kind,
                "seed": o.seed,
                "planned_steps": o.planned_steps,
                "step": o.injected_step,
                "detected": o.detected,
                "reason": o.reason,
            }
            for o in outcomes
            if o.injected and not o.reached
        ],
    }


def _fault_kind(runs: Sequence[FaultOutcome]) -> FaultKind:
    injected = [r for r in runs if r.injected]
    reached = [r for r in injected if r.reached]
    extra = [r.executed_steps - r.planned_steps for r in reached]
    over = [r.over_optimal for r in reached if r.over_optimal is not None]
    times = [r.recovery_sim_s for r in reached if r.recoveries]
    detected = Counter(r.detected or "none" for r in injected)
    return {
        "runs": len(runs),
        "injected": len(injected),
        "reached": len(reached),
        "goal_rate": len(reached) / len(injected) if injected else None,
        "false_successes": sum(r.false_success for r in runs),
        "no_plan": sum(r.no_plan for r in injected),
        "other_failures": sum(not r.reached and not r.no_plan for r in injected),
        "extra_steps_mean": sum(extra) / len(extra) if extra else None,
        "extra_steps_max": max(extra) if extra else None,
        "replanned_steps_mean": sum(r.replanned_steps for r in reached) / len(reached) if reached else None,
        "over_optimal_mean": sum(over) / len(over) if over else None,
        "over_optimal_max": max(over) if over else None,
        "over_optimal_runs": sum(o > 0 for o in over),
        "recoveries_mean": sum(r.recoveries for r in injected) / len(injected) if injected else None,
        "recovery_sim_s_mean": round(sum(times) / len(times), 2) if times else None,
        "recovery_sim_s_max": max(times) if times else None,
        "detected": dict(sorted(detected.items())),
    }


def _reference_actions(skills: Sequence[Skill]) -> list[str]:
    """The kinds of reference action a domain's skills provide, sorted."""
    return sorted({verb for s in skills for verb, _ in classify(s).actions})


def _best_cases(
    arrangements: Sequence[Arrangement], taught: Mapping[int, list[str]], tops: Mapping[int, float]
) -> dict[int, int]:
    """Volunteer → the most problems their domain could plan on any N distinct arrangements of the cell.

    A domain at its ceiling plans all N² − N; otherwise one 0–1 program per set of reference actions decides.
    """
    n = len(arrangements)
    cubes = sorted(c for _, stack in arrangements[0].stacks for c in stack)
    spots = [s for s, _ in arrangements[0].stacks]
    below = {tuple(verbs) for index, verbs in taught.items() if tops[index] < 1.0}
    bounds = {verbs: best_case(n, list(verbs), cubes, spots) for verbs in sorted(below)}
    return {index: n * n - n if tops[index] == 1.0 else bounds[tuple(verbs)] for index, verbs in taught.items()}


def _domain(
    demo: Demonstration, mine: Sequence[Outcome], skills: Sequence[Skill], verbs: list[str], top: float, best: float
) -> DomainRow:
    """One row of the Table 4 analogue: a volunteer's domain under the headline method."""
    kinds = Counter(classify(s).kind for s in skills)
    rated = rates(mine)
    return {
        "volunteer": demo.volunteer.index,
        "style": demo.volunteer.style,
        "skills": len(skills),
        "kinds": {k: kinds.get(k, 0) for k in KINDS},
        "demonstration_time_s": round(demo.duration_s, 1),
        "demonstration_time": mmss(demo.duration_s),
        "planning_success": rated["planning_success"],
        "plan_valid": rated["plan_valid"],
        "execution_success": rated["execution_success"],
        "execution_success_closed_loop": rated["execution_success_closed_loop"],
        "problems": len(mine),
        "missing": sorted({m for o in mine for m in o.missing}),
        "reference_actions": verbs,
        "ceiling": top,
        "best_case": best,
    }


def _reference_verdict(outcome: Outcome, verbs: Sequence[str], arrangements: Sequence[Arrangement]) -> str:
    """What the reference model says of a problem the domain found no plan for."""
    init, goal = arrangements[outcome.init - 1], arrangements[outcome.goal - 1]
    have = frozenset(verbs)
    if goal in reachable(init, have):
        return "the reference model reaches this goal with the same kinds of action: the learned domain should too"
    missing = sorted(set(REFERENCE_VERBS) - have)
    needed = [m for m in missing if goal in reachable(init, have | {m})]
    if needed:
        return f"the reference model agrees: without {' or '.join(needed)} no sequence of actions reaches this goal"
    return f"the reference model agrees: without {', '.join(missing)} no sequence of actions reaches this goal"


def _stage(outcome: Outcome) -> str:
    if not outcome.planned:
        return "no plan"
    if not outcome.valid:
        return "invalid plan"
    return "execution"


def _non_atomic(by_variant: dict[str, list[Outcome]]) -> dict[str, NonAtomic]:
    out: dict[str, NonAtomic] = {}
    for name in ("default", "paper", "split"):
        outcomes = [o for o in by_variant.get(name, []) if o.planned]
        with_moves = [o for o in outcomes if o.move_steps]
        out[name] = {
            "plans": len(outcomes),
            "plans_with_non_atomic_steps": len(with_moves),
            "executed": sum(o.executed for o in with_moves),
            "execution_success": sum(o.executed for o in with_moves) / len(with_moves) if with_moves else None,
            "executed_closed_loop": sum(bool(o.executed_closed_loop) for o in with_moves),
        }
    return out
