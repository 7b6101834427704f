"""The campaign's plots, drawn from ``report.json`` alone: success per volunteer, the ablations, and a sweep's seeds.

Each chart groups four bars per domain or variant — planned, valid, executed open loop, executed closed loop —
as percentages of all problems (a measure not taken counts as zero). A seed sweep's chart (``seeds.png``) draws
each variant's mean across the seeds with its 95 % interval as an error bar. Figures are made with
:class:`matplotlib.figure.Figure` on an Agg canvas of their own, so drawing needs no display and importing
this module selects no global matplotlib backend.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from onedemo.study.report_data import MEASURES, Measure, Rates, Report, ablation_names, variant_order

if TYPE_CHECKING:
    from onedemo.study.sweep import Interval, SweepReport

LABELS: dict[str, str] = {
    "planning_success": "planned",
    "plan_valid": "valid",
    "execution_success": "executed (open loop)",
    "execution_success_closed_loop": "executed (closed loop)",
}
BAR_WIDTH = 0.2
DPI = 110


def plot(report: Report, folder: Path) -> list[Path]:
    """Writes ``volunteers.png`` and ``ablations.png`` into ``folder``; returns their paths."""
    domains = report["domains"]
    names = ablation_names(report)
    volunteers = _bar_chart(
        [_heights(d) for d in domains],
        [f"#{d['volunteer']}\n{d['style']}" for d in domains],
        f"Success per volunteer ({report['overall']['method']} method)",
        (9, 4),
    )
    ablations = _bar_chart(
        [_heights(report["ablations"][n]) for n in names],
        [n.replace("_", "\n") for n in names],
        "Ablations on the same problems",
        (10, 4),
    )
    written = [folder / "volunteers.png", folder / "ablations.png"]
    for figure, path in zip((volunteers, ablations), written, strict=True):
        figure.savefig(path, dpi=DPI)
    return written


def plot_sweep(report: SweepReport, folder: Path) -> Path:
    """Writes ``seeds.png`` (every variant's means across the seeds, 95 % intervals as error bars)."""
    names = variant_order(report["variants"])
    rows = [[_mean(report["variants"][n][m]) for m in MEASURES] for n in names]
    errors = [{m: _errors(report["variants"][n][m]) for m in MEASURES} for n in names]
    seeds = report["seeds"]
    figure = _bar_chart(
        rows,
        [n.replace("_", "\n") for n in names],
        f"Every variant over seeds {seeds[0]}–{seeds[-1]} (mean, 95 % t interval)",
        (10, 4),
        errors,
    )
    path = folder / "seeds.png"
    figure.savefig(path, dpi=DPI)
    return path


def _heights(rates: Rates) -> list[float]:
    """The four measures of a domain or a variant, a measure not taken as zero."""
    return [rates[m] or 0.0 for m in MEASURES]


def _mean(stat: Interval | None) -> float:
    return 0.0 if stat is None else float(stat["mean"])


def _errors(stat: Interval | None) -> tuple[float, float]:
    """How far the interval reaches below and above the mean."""
    if stat is None:
        return (0.0, 0.0)
    return (stat["mean"] - stat["low"], stat["high"] - stat["mean"])


def _bar_chart(
    rows: Sequence[Sequence[float]],
    ticks: Sequence[str],
    title: str,
    size_in: tuple[float, float],
    errors: Sequence[Mapping[Measure, tuple[float, float]]] | None = None,
) -> Figure:
    """A figure with each row's four measures (in :data:`MEASURES`' order, with error bars) on an Agg canvas."""
    figure = Figure(figsize=size_in)
    FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    for k, measure in enumerate(MEASURES):
        xs = [i + (k - 1.5) * BAR_WIDTH for i in range(len(rows))]
        heights = [100 * row[k] for row in rows]
        if errors is None:
            ax.bar(xs, heights, BAR_WIDTH, label=LABELS[measure])
            continue
        spread = [[100 * e[measure][0] for e in errors], [100 * e[measure][1] for e in errors]]
        ax.bar(xs, heights, BAR_WIDTH, yerr=spread, capsize=2, label=LABELS[measure])
    ax.set_xticks(range(len(rows)), list(ticks), fontsize=8)
    ax.set_ylabel("% of problems")
    ax.set_ylim(0, 120)
    ax.set_title(title)
    ax.legend(loc="upper center", ncol=4, frameon=False, fontsize=8)
    figure.tight_layout()
    return figure
