"""A seed sweep's report (``onedemo study --seeds A-B``): every measure's mean and 95 % interval across seeds.

Each seed's campaign has its own report (:mod:`onedemo.study.report`), kept under ``seeds/<seed>/``. The
sweep's ``report.json`` gathers, from those reports alone, every measure of the Table 4 analogue for the
headline method (planned, valid, executed open and closed loop, the ceiling, the best case, skills per domain,
demonstration time) and the four rates of every variant, across the seeds. Each measure gets its values in seed
order, their mean, their sample standard deviation ``s`` and the 95 % Student t confidence interval of the mean,
``mean ± t(0.975, n − 1) · s / √n`` over the ``n`` seeds (the seeds' campaigns being independent draws of
volunteers and arrangements); a measure not taken (closed loop of an open-loop variant) is ``null``.
``report.md`` prints them as ``mean [low, high]`` and ``seeds.png`` draws them as bars with error bars
(:func:`onedemo.study.plots.plot_sweep`). Like the seeds' reports, the sweep's holds no wall time: a range of
seeds gives the same bytes whatever runs it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TypedDict

from scipy import stats

from onedemo.jsonfile import dumps, write_atomic
from onedemo.study.markdown import percent
from onedemo.study.plots import LABELS, plot_sweep
from onedemo.study.report_data import MEASURES, Report, ablation_names, variant_order

LEVEL = 0.95
INTERVAL = "95 % Student t interval of the mean across seeds: mean ± t(0.975, n − 1) · s / √n"
HEADLINE_EXTRAS = ("ceiling", "best_case")
"""The headline's measures beside the rates."""
DOMAIN_MEANS = ("skills", "demonstration_time_s")
"""Table 4 columns averaged over a seed's domains before the seeds are compared (:func:`build_sweep_report`)."""
DIGITS = 6


class Interval(TypedDict):
    """A measure across the seeds: how many, the mean, the sample standard deviation, the interval, the values."""

    n: int
    mean: float
    sd: float
    low: float
    high: float
    values: list[float]


class SweepVariant(TypedDict):
    """One variant of the sweep's ``variants``: what it is and each rate's interval (``None``: not measured)."""

    words: str
    planning_success: Interval | None
    plan_valid: Interval | None
    execution_success: Interval | None
    execution_success_closed_loop: Interval | None


class SweepReport(TypedDict):
    """The sweep's ``report.json``."""

    format: str
    version: int
    seeds: list[int]
    volunteers: int
    problems_per_seed: int
    method: str
    planner: str
    interval: str
    overall: dict[str, Interval | None]
    variants: dict[str, SweepVariant]


def interval(values: Sequence[float]) -> Interval:
    """Mean, sample standard deviation and the 95 % t interval of ``values`` (two or more).

    Raises:
        ValueError: Fewer than two values.
    """
    n = len(values)
    if n < 2:
        raise ValueError(f"expected at least two values for an interval, got {n}")
    mean = math.fsum(values) / n
    sd = math.sqrt(math.fsum((v - mean) ** 2 for v in values) / (n - 1))
    half = float(stats.t.ppf(0.5 + LEVEL / 2, n - 1)) * sd / math.sqrt(n)
    return {
        "n": n,
        "mean": round(mean, DIGITS),
        "sd": round(sd, DIGITS),
        "low": round(mean - half, DIGITS),
        "high": round(mean + half, DIGITS),
        "values": list(values),
    }


def _measure(values: Sequence[float | None]) -> Interval | None:
    """The interval of a measure taken in every seed, ``None`` when a seed did not take it."""
    if any(v is None for v in values):
        return None
    return interval([float(v) for v in values if v is not None])


def build_sweep_report(reports: Mapping[int, Report]) -> SweepReport:
    """The sweep's report from the seeds' reports (seed → ``report.json``), two seeds or more."""
    seeds = sorted(reports)
    ordered = [reports[s] for s in seeds]
    first = ordered[0]
    overall: dict[str, Interval | None] = {m: _measure([r["overall"][m] for r in ordered]) for m in MEASURES}
    overall["ceiling"] = _measure([r["overall"]["ceiling"] for r in ordered])
    overall["best_case"] = _measure([r["overall"]["best_case"] for r in ordered])
    overall["skills"] = _measure([_domain_mean([d["skills"] for d in r["domains"]]) for r in ordered])
    overall["demonstration_time_s"] = _measure(
        [_domain_mean([d["demonstration_time_s"] for d in r["domains"]]) for r in ordered]
    )
    variants: dict[str, SweepVariant] = {}
    for name in ablation_names(first):
        taken = [r["ablations"][name] for r in ordered]
        variants[name] = {
            "words": first["ablations"][name]["words"],
            "planning_success": _measure([a["planning_success"] for a in taken]),
            "plan_valid": _measure([a["plan_valid"] for a in taken]),
            "execution_success": _measure([a["execution_success"] for a in taken]),
            "execution_success_closed_loop": _measure([a["execution_success_closed_loop"] for a in taken]),
        }
    return {
        "format": "onedemo-study-seeds",
        "version": 1,
        "seeds": seeds,
        "volunteers": len(first["domains"]),
        "problems_per_seed": first["overall"]["problems"],
        "method": first["overall"]["method"],
        "planner": first["overall"]["planner"],
        "interval": INTERVAL,
        "overall": overall,
        "variants": variants,
    }


def _domain_mean(values: Sequence[float]) -> float:
    """A column's mean over a seed's domains."""
    return math.fsum(values) / len(values)


def format_sweep_markdown(report: SweepReport) -> str:
    """The sweep's ``report.md``, from its ``report.json`` alone."""
    seeds = report["seeds"]
    o = report["overall"]
    lines = [
        f"# onedemo study: {len(seeds)} seeds ({seeds[0]}–{seeds[-1]})",
        "",
        f"Each seed is a campaign of its own: {report['volunteers']} simulated volunteers, "
        f"{report['problems_per_seed']} problems per variant. Method: {report['method']}. Planner: "
        f"{report['planner']}. Each figure is the mean over the seeds with its {report['interval']}. Every seed's "
        "own report is in `seeds/<seed>/report.md`.",
        "",
        f"## Table 4 analogue, {report['method']} method",
        "",
        "| measure | mean [95 % interval] | sd |",
        "|---|---|---|",
    ]
    names = {**LABELS, "ceiling": "ceiling", "best_case": "best case", "skills": "skills per domain"}
    names["demonstration_time_s"] = "demonstration time (s)"
    for measure in (*MEASURES, *HEADLINE_EXTRAS, *DOMAIN_MEANS):
        stat = o[measure]
        lines.append(f"| {names[measure]} | {_stat(stat, measure not in DOMAIN_MEANS)} | {_sd(stat, measure)} |")
    lines += [
        "",
        "## Every variant (the paper's Table 2 on the same problems)",
        "",
        "| variant | " + " | ".join(LABELS[m] for m in MEASURES) + " |",
        "|---|" + "---|" * len(MEASURES),
    ]
    for name in variant_order(report["variants"]):
        v = report["variants"][name]
        lines.append(f"| {name} | " + " | ".join(_stat(v[m], True) for m in MEASURES) + " |")
    return "\n".join([*lines, "", "![every variant across seeds](seeds.png)", ""])


def _stat(stat: Interval | None, rate: bool) -> str:
    if stat is None:
        return "n/a"
    if rate:
        return f"{percent(stat['mean'])} [{percent(stat['low'])}, {percent(stat['high'])}]"
    return f"{stat['mean']:.2f} [{stat['low']:.2f}, {stat['high']:.2f}]"


def _sd(stat: Interval | None, measure: str) -> str:
    if stat is None:
        return "n/a"
    return f"{stat['sd']:.2f}" if measure in DOMAIN_MEANS else percent(stat["sd"])


def write_sweep_report(reports: Mapping[int, Report], folder: Path) -> SweepReport:
    """Writes the sweep's ``report.json``, ``report.md`` and ``seeds.png`` into ``folder``; returns the report."""
    report = build_sweep_report(reports)
    folder.mkdir(parents=True, exist_ok=True)
    write_atomic(folder / "report.json", dumps(report))
    write_atomic(folder / "report.md", format_sweep_markdown(report))
    plot_sweep(report, folder)
    return report
