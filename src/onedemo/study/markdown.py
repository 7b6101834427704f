"""The campaign's ``report.md``, written from ``report.json`` alone.

The page follows the paper's section 4: the headline rates (planning, plan validity in the reference model,
execution open and closed loop) against the paper's 93.5 % planning success; the Table 4 analogue, one row
per volunteer's domain, with each domain's ceiling and best case and the missing skills the diagnosis named;
the ablations of Table 2 on the same problems and the spurious flips with and without hysteresis; the
non-atomic demonstrations; the arrangements; and every failure of the headline method with its stage and
reason; with ``--faults``, the table of faulted runs per fault kind and their failures. :func:`format_markdown`
reads nothing but the report, so rendering a reloaded ``report.json`` gives
the same bytes.
"""

from __future__ import annotations

from onedemo.study.report_data import FaultReport, Report, ablation_names

PAPER_PLANNING_SUCCESS = 0.935
"""The paper's overall planning success (section 4, Table 4)."""


def percent(rate: float | None, digits: int = 1) -> str:
    """A rate as a percentage, ``n/a`` when it was not measured."""
    return "n/a" if rate is None else f"{rate:.{digits}%}"


def format_markdown(report: Report) -> str:
    """``report.md``."""
    lines = [
        *_headline(report),
        *_table4(report),
        *_ceilings(report),
        *_missing(report),
        *_ablations(report),
        *_non_atomic(report),
        *_arrangements(report),
        *_failures(report),
        *(_faults(report["faults"]) if "faults" in report else []),
        "",
        "![per volunteer](volunteers.png)",
        "",
        "![ablations](ablations.png)",
        "",
    ]
    return "\n".join(lines)


def _headline(report: Report) -> list[str]:
    o = report["overall"]
    return [
        "# onedemo study: the paper's validation campaign (section 4, Table 4)",
        "",
        f"{len(report['domains'])} simulated volunteers, {o['problems']} problems (every domain against every "
        f"init/goal pair of arrangements). Method: {o['method']}. Planner: {o['planner']}.",
        "",
        f"- planned / ceiling: **{o['planning_success']:.1%} / {o['ceiling']:.1%}** (the paper: 93.5 %, beyond the "
        f"{o['best_case']:.1%} that domains of these kinds can plan on any {len(report['domains'])} distinct "
        "arrangements of the cell, because a domain without unstacking cannot swap cubes standing alone)",
        f"- plan valid in the independent reference model: **{o['plan_valid']:.1%}**",
        "- execution success in the physics cell, open loop (the program as written): "
        f"**{o['execution_success']:.1%}**",
        f"- execution success, closed loop (each skill's frames re-measured before it runs): "
        f"**{percent(o['execution_success_closed_loop'])}**",
    ]


def _table4(report: Report) -> list[str]:
    lines = [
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
    return lines


def _ceilings(report: Report) -> list[str]:
    o = report["overall"]
    n = len(report["domains"])
    lines = [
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
                f"{n} distinct arrangements of the cell (an exact 0–1 program over every arrangement)."
            )
    if o["best_case"] < PAPER_PLANNING_SUCCESS:
        lines += [
            "",
            f"No choice of {n} distinct arrangements of this cell lets domains of these kinds "
            f"plan the paper's {PAPER_PLANNING_SUCCESS:.1%}: with each domain at its own best case, they plan at most "
            f"{o['best_case']:.1%} of the {o['problems']} problems. (The paper's figure has its domain without "
            "unstacking at 48 %.)",
        ]
    return lines


def _missing(report: Report) -> list[str]:
    lines = ["", "Missing skills (diagnosis of the problems without a plan):", ""]
    lines += [f"- #{d['volunteer']}: {m}" for d in report["domains"] for m in d["missing"]]
    if not any(d["missing"] for d in report["domains"]):
        lines.append("- none")
    return lines


def _ablations(report: Report) -> list[str]:
    lines = [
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
    ]
    return lines


def _non_atomic(report: Report) -> list[str]:
    lines = ["", "## Non-atomic demonstrations", ""]
    for name, n in report["non_atomic"].items():
        rate = "n/a" if n["execution_success"] is None else f"{n['execution_success']:.1%}"
        lines.append(
            f"- {name}: {n['plans_with_non_atomic_steps']} of {n['plans']} plans use a non-atomic skill; "
            f"{n['executed']} of them execute open loop ({rate}), {n['executed_closed_loop']} closed loop."
        )
    return [
        *lines,
        "",
        "A skill demonstrated as a whole pick-and-place holds no object at its start or end, so the decision tree "
        "of Fig. 5 gives it the world frame: it replays the demonstrated motion where it was taught. The split "
        "variant cuts such segments at the gripper's closing and opening, so each part gets its own frame.",
    ]


def _arrangements(report: Report) -> list[str]:
    return ["", "## Arrangements", "", *(f"- {a['index']}: {a['arrangement']}" for a in report["arrangements"])]


def _failures(report: Report) -> list[str]:
    lines = ["", f"## Every failure of the {report['overall']['method']} method ({len(report['failures'])})", ""]
    if not report["failures"]:
        return [*lines, "none"]
    lines += [
        "| domain | init | goal | stage | why | closed loop |",
        "|---|---|---|---|---|---|",
    ]
    for f in report["failures"]:
        closed = "reached the goal" if f["executed_closed_loop"] else f["closed_loop_reason"] or "—"
        lines.append(f"| #{f['volunteer']} | {f['init']} | {f['goal']} | {f['stage']} | {f['reason']} | {closed} |")
    return lines


def _faults(faults: FaultReport) -> list[str]:
    lines = [
        "",
        f"## Recovering from faults ({faults['method']} method, {faults['programs']} valid programs, one seeded "
        "fault per run)",
        "",
        "Each run is monitored: between two steps nothing may change, a held object must stay held, a step leaves "
        "what it does not touch alone. On a deviation the motion stops, the scene is grounded, the goal replanned "
        "optimally with the same skills and the rest of the program regenerated from the observed poses (at most "
        "3 times). A *false success* reports the goal reached while the final scene, grounded afresh, misses it. "
        "*Extra steps*: executed minus planned, over the runs that reached the goal; *over optimal*: steps run from "
        "the deviation on beyond an optimal plan from the scene observed there (more only when a cube standing on "
        "its spot by hysteresis alone is taken up and put back, or a second deviation follows). *Time*: simulated "
        "seconds from the deviation to the end of the run.",
        "",
        "| fault | runs | fault fired | reached the goal | false successes | no plan (a person must act) | other "
        "| extra steps (mean / max) | over optimal (runs, max) | time (mean / max) | detected as |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for kind, k in faults["kinds"].items():
        detected = ", ".join(f"{name} {count}" for name, count in k["detected"].items())
        extra = "n/a" if k["extra_steps_mean"] is None else f"{k['extra_steps_mean']:.2f} / {k['extra_steps_max']}"
        time = (
            "n/a"
            if k["recovery_sim_s_mean"] is None
            else f"{k['recovery_sim_s_mean']:.1f} / {k['recovery_sim_s_max']:.1f} s"
        )
        over = "n/a" if k["over_optimal_max"] is None else f"{k['over_optimal_runs']}, {k['over_optimal_max']}"
        lines.append(
            f"| {kind} | {k['runs']} | {k['injected']} | {k['reached']} ({percent(k['goal_rate'])}) | "
            f"{k['false_successes']} | {k['no_plan']} | {k['other_failures']} | {extra} | {over} | {time} | "
            f"{detected} |"
        )
    if faults["failures"]:
        lines += ["", "| fault | step | detected as | why the goal was not reached |", "|---|---|---|---|"]
        for f in faults["failures"]:
            lines.append(f"| {f['kind']} | {f['step']} | {f['detected'] or '—'} | {f['reason']} |")
    return lines
