"""The report's parts: the markdown is a function of report.json alone, and the plots need no global backend."""

import json
import subprocess
import sys
from pathlib import Path

from onedemo.study.markdown import format_markdown, percent
from onedemo.study.plots import plot

SEED0 = Path(__file__).parents[2] / "docs" / "study-seed0"


def test_the_seed0_markdown_is_rendered_from_the_seed0_json() -> None:
    report = json.loads((SEED0 / "report.json").read_text(encoding="utf-8"))
    assert format_markdown(report) == (SEED0 / "report.md").read_text(encoding="utf-8")


def test_an_unmeasured_rate_is_not_a_percentage() -> None:
    assert percent(None) == "n/a"
    assert percent(0.935) == "93.5%"
    assert percent(0.5, 0) == "50%"


def test_the_plots_are_drawn_from_the_report_without_choosing_a_global_backend(tmp_path: Path) -> None:
    script = (
        "import json, sys\n"
        "from pathlib import Path\n"
        "import matplotlib\n"
        "import onedemo.study.report\n"
        "from onedemo.study.plots import plot\n"
        f"plot(json.loads(Path({str(SEED0 / 'report.json')!r}).read_text()), Path({str(tmp_path)!r}))\n"
        "assert matplotlib.rcParams._get_backend_or_none() is None, matplotlib.rcParams._get_backend_or_none()\n"
        "assert 'matplotlib.pyplot' not in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", script], check=True)
    for name in ("volunteers.png", "ablations.png"):
        assert (tmp_path / name).read_bytes().startswith(b"\x89PNG")


def test_the_plots_are_the_seed0_plots(tmp_path: Path) -> None:
    report = json.loads((SEED0 / "report.json").read_text(encoding="utf-8"))
    written = plot(report, tmp_path)
    assert [p.name for p in written] == ["volunteers.png", "ablations.png"]
    for path in written:
        assert path.read_bytes() == (SEED0 / path.name).read_bytes()
