"""Golden-file comparison: ``ONEDEMO_REGEN_GOLDEN=1 pytest`` (or ``make golden``) rewrites the files."""

from __future__ import annotations

import os
from pathlib import Path

GOLDEN = Path(__file__).parent / "golden"


def check_golden(relative: str, text: str) -> None:
    """Asserts ``text`` equals the golden file, or rewrites it when regenerating."""
    path = GOLDEN / relative
    if os.environ.get("ONEDEMO_REGEN_GOLDEN"):
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    assert path.exists(), f"missing golden file {path}: run make golden"
    assert text == path.read_text(encoding="utf-8"), f"{path} differs: run make golden if the change is intended"
