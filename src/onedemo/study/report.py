"""The campaign's report: a Table 4 analogue, the ablations, every failure explained, and plots.

Rates are fractions in [0, 1] of all problems posed to a domain (``plan_valid`` and ``execution_success`` as
fractions of all problems too, not of the solved ones). The headline ("overall") is the paper's method; the
other variants are the ablations. A failure is explained by the domain (volunteer), the problem (init and
goal arrangement), and the reason: the missing-skill diagnosis when no plan was found, the reference model's
objection when the plan is invalid, or the step and fact at which execution failed. Execution is measured
open loop (the program as written) and closed loop (each skill's frames re-measured before it runs).

Each domain also gets its *ceiling* (:mod:`onedemo.study.ceiling`): the fraction of its problems the
reference model can solve with the kinds of action its skills provide, the most any planner could find with
them; and, when that is below one, the *best case* over every choice of N distinct arrangements of the cell.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from onedemo.jsonfile import dumps, write_atomic
from onedemo.study.arrangement import Arrangement
from onedemo.study.ceiling import REFERENCE_VERBS, best_case, ceiling, reachable
from onedemo.study.reference import KINDS, classify
from onedemo.study.results import VARIANTS, CampaignResult, Outcome

MEASURES = ("planning_success", "plan_valid", "execution_success", "execution_success_closed_loop")
HEADLINE = "paper"
PAPER_PLANNING_SUCCESS = 0.935
"""The paper's overall planning success (section 4, Table 4)."""


def rates(outcomes: Sequence[Outcome]) -> dict[str, Any]:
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


def ablation_names(report: dict[str, Any]) -> list[str]:
    """The report's variants in the campaign's order (JSON sorts them by name)."""
    order = [v.name for v in VARIANTS]
    return sorted(report["ablations"], key=lambda n: (order.index(n) if n in order else len(order), n))


def percent(rate: float | None, digits: int = 1) -> str:
    """A rate as a percentage, ``n/a`` when it was not measured."""
    return "n/a" if rate is None else f"{rate:.{digits}%}"


def mmss(seconds: float) -> str:
    """``m:ss``."""
    total = round(seconds)
    return f"{total // 60}:{total % 60:02d}"


def build_report(result: CampaignResult) -> dict[str, Any]:
    """The report as JSON."""
    by_variant: dict[str, list[Outcome]] = {}
    for outcome in result.outcomes:
        by_variant.setdefault(outcome.variant, []).append(outcome)
    headline = HEADLINE if HEADLINE in by_variant else result.variants[0].name
    main = by_variant[headline]
    arrangements = [v.left for v in result.volunteers]
    cubes = sorted(c for _, stack in arrangements[0].stacks for c in stack)
    spots = [s for s, _ in arrangements[0].stacks]
    n = len(arrangements)
    domains = []
    best_cases = []
    taught: dict[int, list[str]] = {}
    bounds: dict[tuple[str, ...], int] = {}  # one 0–1 program per set of reference actions
    for demo in result.demonstrations:
        index = demo.volunteer.index
        mine = [o for o in main if o.volunteer == index]
        skills = result.skills[(headline, index)]
        kinds = Counter(classify(s).kind for s in skills)
        verbs = sorted({verb for s in skills for verb, _ in classify(s).actions})
        top = ceiling(arrangements, verbs)
        if top < 1.0 and tuple(verbs) not in bounds:
            bounds[tuple(verbs)] = best_case(n, verbs, cubes, spots)
        best = n * n - n if top == 1.0 else bounds[tuple(verbs)]
        best_cases.append(best)
        taught[index] = verbs
        missing = sorted({m for o in mine for m in o.missing})
        domains.append(
            {
                "volunteer": index,
                "style": demo.volunteer.style,
                "skills": len(skills),
                "kinds": {k: kinds.get(k, 0) for k in KINDS},
                "demonstration_time_s": round(demo.duration_s, 1),
                "demonstration_time": mmss(demo.duration_s),
                **{k: v for k, v in rates(mine).items() if k != "problems"},
                "problems": len(mine),
                "missing": missing,
                "reference_actions": verbs,
                "ceiling": top,
                "best_case": best / (n * n - n),
            }
        )
    ablations = {}
    for variant in result.variants:
        outcomes = by_variant.get(variant.name, [])
        ablations[variant.name] = {"words": variant.words, **rates(outcomes)}
    non_atomic = _non_atomic(by_variant)
    failures = [
        {
            **o.to_json(),
            "stage": _stage(o),
            "reference": _reference_verdict(o, taught[o.volunteer], arrangements) if not o.planned else "",
        }
        for o in main
        if not o.executed
    ]
    overall_best = sum(best_cases) / len(main) if main else 0.0
    return {
        "format": "onedemo-study",
        "version": 1,
        "overall": {
            "method": headline,
            "planner": f"{result.planner} ({'optimal' if result.optimal else 'satisficing'})",
            **rates(main),
            "ceiling": sum(d["ceiling"] * d["problems"] for d in domains) / len(main) if main else 0.0,
            "best_case": overall_best,
        },
        "domains": domains,
        "ablations": ablations,
        "hysteresis": {"spurious_flips": dict(result.flips), "window_s": 0.5},
        "non_atomic": non_atomic,
        "arrangements": [{"index": v.index, "arrangement": v.left.describe()} for v in result.volunteers],
        "failures": failures,
        "work": dict(result.counts),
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


def _non_atomic(by_variant: dict[str, list[Outcome]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name in ("paper", "split"):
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


def format_markdown(report: dict[str, Any]) -> str:
    """``report.md``."""
    o = report["overall"]
    lines = [
        "# onedemo study: the paper's validation campaign (section 4, Table 4)",
        "",
        f"{len(report['domains'])} simulated volunteers, {o['problems']} problems (every domain against every "
        f"init/goal pair of arrangements). Method: {o['method']}. Planner: {o['planner']}.",
        "",
        f"- planning success: **{o['planning_success']:.1%}** (the paper: 93.5 %; the most these domains could "
        f"plan on these arrangements: {o['ceiling']:.1%}; on any {len(report['domains'])} distinct arrangements of "
        f"the cell: {o['best_case']:.1%})",
        f"- plan valid in the independent reference model: **{o['plan_valid']:.1%}**",
        "- execution success in the physics cell, open loop (the program as written): "
        f"**{o['execution_success']:.1%}**",
        f"- execution success, closed loop (each skill's frames re-measured before it runs): "
        f"**{percent(o['execution_success_closed_loop'])}**",
        "",
        "## Table 4 analogue",
        "",
        "| volunteer | style | skills | pick | place | stack | unstack | move | other | time | ceiling | planned "
        "| valid | executed (open loop) | executed (closed loop) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for d in report["domains"]:
        k = d["kinds"]
        lines.append(
            f"| #{d['volunteer']} | {d['style']} | {d['skills']} | {k['pick']} | {k['place']} | {k['stack']} | "
            f"{k['unstack']} | {k['move']} | {k['other']} | {d['demonstration_time']} | {d['ceiling']:.0%} | "
            f"{d['planning_success']:.0%} | {d['plan_valid']:.0%} | {d['execution_success']:.0%} | "
            f"{percent(d['execution_success_closed_loop'], 0)} |"
        )
    lines += [
        "",
        "*Ceiling*: the share of the domain's problems that the reference model solves with the kinds of action "
        "the domain's skills provide (its reference actions), i.e. the most any planner could find with them.",
        "",
    ]
    for d in report["domains"]:
        if d["ceiling"] < 1.0:
            lines.append(
                f"- #{d['volunteer']} has only {', '.join(d['reference_actions']) or 'no actions'}: {d['ceiling']:.0%} "
                f"of its problems here, and at most {d['best_case']:.1%} over any choice of "
                f"{len(report['domains'])} distinct arrangements of the cell (an exact 0–1 program over every "
                "arrangement)."
            )
    if o["best_case"] < PAPER_PLANNING_SUCCESS:
        lines += [
            "",
            f"No choice of {len(report['domains'])} distinct arrangements of this cell lets domains of these kinds "
            f"plan the paper's {PAPER_PLANNING_SUCCESS:.1%}: with each domain at its own best case, they plan at most "
            f"{o['best_case']:.1%} of the {o['problems']} problems. (The paper's figure has its domain without "
            "unstacking at 48 %.)",
        ]
    lines += ["", "Missing skills (diagnosis of the problems without a plan):", ""]
    for d in report["domains"]:
        for m in d["missing"]:
            lines.append(f"- #{d['volunteer']}: {m}")
    if not any(d["missing"] for d in report["domains"]):
        lines.append("- none")
    lines += [
        "",
        "## Ablations (the paper's Table 2, measured on the same problems)",
        "",
        "| variant | what | planned | valid | executed (open loop) | executed (closed loop) |",
        "|---|---|---|---|---|---|",
    ]
    for name in ablation_names(report):
        a = report["ablations"][name]
        lines.append(
            f"| {name} | {a['words']} | {a['planning_success']:.1%} | {a['plan_valid']:.1%} | "
            f"{a['execution_success']:.1%} | {percent(a['execution_success_closed_loop'])} |"
        )
    h = report["hysteresis"]["spurious_flips"]
    lines += [
        "",
        f"Spurious triplet flips (a triplet that changes and changes back within {report['hysteresis']['window_s']} s) "
        f"over all demonstration logs under the default perception noise: **{h['with_hysteresis']}** with "
        f"hysteresis, **{h['without_hysteresis']}** without.",
        "",
        "## Non-atomic demonstrations",
        "",
    ]
    for name, n in report["non_atomic"].items():
        rate = "n/a" if n["execution_success"] is None else f"{n['execution_success']:.1%}"
        lines.append(
            f"- {name}: {n['plans_with_non_atomic_steps']} of {n['plans']} plans use a non-atomic skill; "
            f"{n['executed']} of them execute open loop ({rate}), {n['executed_closed_loop']} closed loop."
        )
    lines += [
        "",
        "A skill demonstrated as a whole pick-and-place holds no object at its start or end, so the decision tree "
        "of Fig. 5 gives it the world frame: it replays the demonstrated motion where it was taught. The split "
        "variant cuts such segments at the gripper's closing and opening, so each part gets its own frame.",
        "",
        "## Arrangements",
        "",
    ]
    lines += [f"- {a['index']}: {a['arrangement']}" for a in report["arrangements"]]
    lines += ["", f"## Every failure of the {o['method']} method ({len(report['failures'])})", ""]
    if report["failures"]:
        lines += [
            "| domain | init | goal | stage | why | closed loop |",
            "|---|---|---|---|---|---|",
        ]
        for f in report["failures"]:
            closed = "reached the goal" if f["executed_closed_loop"] else f["closed_loop_reason"] or "—"
            lines.append(f"| #{f['volunteer']} | {f['init']} | {f['goal']} | {f['stage']} | {f['reason']} | {closed} |")
    else:
        lines.append("none")
    lines += ["", "![per volunteer](volunteers.png)", "", "![ablations](ablations.png)", ""]
    return "\n".join(lines)


def plot(report: dict[str, Any], folder: Path) -> list[Path]:
    """Bar charts: per volunteer for the three measures, and the ablations."""
    labels = {
        "planning_success": "planned",
        "plan_valid": "valid",
        "execution_success": "executed (open loop)",
        "execution_success_closed_loop": "executed (closed loop)",
    }
    written = []
    fig, ax = plt.subplots(figsize=(9, 4))
    domains = report["domains"]
    width = 0.2
    for k, measure in enumerate(MEASURES):
        xs = [i + (k - 1.5) * width for i in range(len(domains))]
        ax.bar(xs, [100 * (d[measure] or 0.0) for d in domains], width, label=labels[measure])
    ax.set_xticks(range(len(domains)), [f"#{d['volunteer']}\n{d['style']}" for d in domains], fontsize=8)
    ax.set_ylabel("% of problems")
    ax.set_ylim(0, 120)
    ax.set_title(f"Success per volunteer ({report['overall']['method']} method)")
    ax.legend(loc="upper center", ncol=4, frameon=False, fontsize=8)
    fig.tight_layout()
    written.append(folder / "volunteers.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(10, 4))
    names = ablation_names(report)
    for k, measure in enumerate(MEASURES):
        xs = [i + (k - 1.5) * width for i in range(len(names))]
        ax.bar(xs, [100 * (report["ablations"][n][measure] or 0.0) for n in names], width, label=labels[measure])
    ax.set_xticks(range(len(names)), [n.replace("_", "\n") for n in names], fontsize=8)
    ax.set_ylabel("% of problems")
    ax.set_ylim(0, 120)
    ax.set_title("Ablations on the same problems")
    ax.legend(loc="upper center", ncol=4, frameon=False, fontsize=8)
    fig.tight_layout()
    written.append(folder / "ablations.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)
    return written


def write_report(result: CampaignResult, folder: Path) -> dict[str, Any]:
    """Writes ``report.json``, ``report.md`` and the plots; returns the report."""
    report = build_report(result)
    folder.mkdir(parents=True, exist_ok=True)
    write_atomic(folder / "report.json", dumps(report))
    write_atomic(folder / "report.md", format_markdown(report))
    plot(report, folder)
    return report
