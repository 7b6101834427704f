"""The campaign's report on disk: ``report.json``, ``report.md`` and the two plots.

:func:`write_report` builds the report data from the campaign's result (:mod:`onedemo.study.report_data`),
writes it as deterministic JSON, renders the markdown from it (:mod:`onedemo.study.markdown`) and draws the
plots from it (:mod:`onedemo.study.plots`). The JSON and the markdown are byte-stable for a seed.
"""

from __future__ import annotations

from pathlib import Path

from onedemo.jsonfile import dumps, write_atomic
from onedemo.study.markdown import format_markdown
from onedemo.study.plots import plot
from onedemo.study.report_data import Report, build_report
from onedemo.study.results import CampaignResult


def write_report(result: CampaignResult, folder: Path) -> Report:
    """Writes ``report.json``, ``report.md`` and the plots into ``folder``; returns the report."""
    report = build_report(result)
    folder.mkdir(parents=True, exist_ok=True)
    write_atomic(folder / "report.json", dumps(report))
    write_atomic(folder / "report.md", format_markdown(report))
    plot(report, folder)
    return report
