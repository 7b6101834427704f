"""The AMLGym benchmark harness on two domains (needs the ``bench`` extra; skipped without it)."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

MISSING = [m for m in ("amlgym", "sam_learning", "pddl_plus_parser") if importlib.util.find_spec(m) is None]
pytestmark = pytest.mark.skipif(
    bool(MISSING),
    reason=f"the bench extra is not installed ({', '.join(MISSING)} missing): see docs/benchmarks.md",
)

BENCH = Path(__file__).parents[2] / "bench"


def test_the_harness_scores_onedemo_the_paper_and_sam_on_the_same_transitions(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = importlib.util.spec_from_file_location("bench_amlgym", BENCH / "bench_amlgym.py")
    assert spec is not None and spec.loader is not None
    bench_amlgym = importlib.util.module_from_spec(spec)
    sys.modules["bench_amlgym"] = bench_amlgym  # its dataclasses look their module up
    try:
        spec.loader.exec_module(bench_amlgym)
    finally:
        del sys.modules["bench_amlgym"]
    out = tmp_path / "r.json"
    args = ["--domains", "miconic,tpp", "--budgets", "one", "--no-solving", "--json", str(out)]
    assert bench_amlgym.main(args) == 0
    results = json.loads(out.read_text(encoding="utf-8"))["one"]
    assert set(results) == {"miconic", "tpp"}
    miconic = results["miconic"]
    # the paper's rule misses lift_at and origin for board: onedemo's labelled objects recover them
    assert miconic["onedemo"]["recall"] > miconic["paper"]["recall"]
    assert miconic["onedemo"]["recall"] >= miconic["sam"]["recall"]
    assert miconic["onedemo"]["precision"] > miconic["sam"]["precision"]
    table = capsys.readouterr().out
    assert "### N = one transition per operator" in table
    assert "| miconic |" in table and "| tpp |" in table
