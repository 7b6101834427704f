"""The pendant in a real browser: a person teaches four skills by clicking, sets a goal, plans and runs it."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import pytest

playwright = pytest.importorskip("playwright.sync_api")

if TYPE_CHECKING:
    from playwright.sync_api import Page

SCRIPT = (("grasp", "green"), ("release", "spot_3"), ("grasp", "red"), ("release", "green"))
"""Unstack green from yellow, place it on spot_3, pick red from spot_2, stack red on green."""
TIMEOUT_MS = 30_000


def _idle(page: Page) -> None:
    """Waits until the page's last request has been answered."""
    page.wait_for_function("() => !document.body.classList.contains('busy')", timeout=TIMEOUT_MS)


def _click(page: Page, testid: str) -> None:
    page.get_by_test_id(testid).click()
    _idle(page)


def _drag(page: Page, source: str, target: str) -> None:
    """Drags one element of the goal sketch onto the centre of another."""
    start = page.get_by_test_id(source).bounding_box()
    end = page.get_by_test_id(target).bounding_box()
    assert start is not None and end is not None
    page.mouse.move(start["x"] + start["width"] / 2, start["y"] + start["height"] / 2)
    page.mouse.down()
    page.mouse.move(end["x"] + end["width"] / 2, end["y"] + end["height"] / 2, steps=5)
    page.mouse.up()


def _demonstrate(page: Page, action: str, node: str, cards: int) -> None:
    """One demonstration with the three buttons, the top view and the jog buttons (step 5 cm)."""
    _click(page, "startstop")
    page.get_by_test_id("startstop").filter(has_text="stop").wait_for(timeout=TIMEOUT_MS)
    page.get_by_test_id(f"node-{node}").click()
    _idle(page)
    _click(page, "waypoint")
    for _ in range(2):
        _click(page, "jog-z-")
    _click(page, "waypoint")
    _click(page, "gripper")
    expected = "gripper: open" if action == "grasp" else "gripper: close"
    page.get_by_test_id("gripper").filter(has_text=expected).wait_for(timeout=TIMEOUT_MS)
    for _ in range(2):
        _click(page, "jog-z+")
    _click(page, "waypoint")
    _click(page, "startstop")
    page.wait_for_function(
        f"() => document.querySelectorAll('[data-testid=skill-card]').length === {cards}", timeout=TIMEOUT_MS
    )


def test_a_person_teaches_four_skills_and_runs_a_goal_nobody_demonstrated(
    chromium: str, live_server: str, library: Path, tmp_path: Path
) -> None:
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        try:
            page = browser.new_page(viewport={"width": 1700, "height": 1100})
            errors: list[str] = []
            page.on("pageerror", lambda err: errors.append(str(err)))
            page.goto(live_server)
            page.get_by_test_id("net-green").wait_for(timeout=TIMEOUT_MS)
            page.screenshot(path=str(tmp_path / "pendant-start.png"))
            for i, (action, node) in enumerate(SCRIPT, start=1):
                _demonstrate(page, action, node, cards=i)
            names = page.get_by_test_id("skill-name").all_inner_texts()
            assert sorted(names) == [
                "pick_cube_from_spot",
                "place_cube_on_spot",
                "stack_cube_on_cube",
                "unstack_cube_from_cube",
            ]
            page.screenshot(path=str(tmp_path / "pendant-taught.png"))

            # a goal nobody demonstrated, needing all four skills: red back on spot_2, green on yellow.
            # First sketched: drag red (on top of green) onto spot_2, then green onto yellow
            _click(page, "sketch-reset")
            for cube, target in (("red", "spot_2"), ("green", "yellow")):
                _drag(page, f"sketch-{cube}", f"sketch-{target}")
            _click(page, "use-sketch")
            _click(page, "plan")
            sketched = page.get_by_test_id("plan-result").inner_text()
            assert all(skill in sketched for skill in names), sketched
            # then as facts
            page.reload()
            page.get_by_test_id("net-green").wait_for(timeout=TIMEOUT_MS)
            for label, a, b in (("is_occupying_spot", "red", "spot_2"), ("is_stacked_on", "green", "yellow")):
                page.get_by_test_id("fact-label").select_option(label)
                page.get_by_test_id("fact-arg1").select_option(a)
                page.get_by_test_id("fact-arg2").select_option(b)
                page.get_by_test_id("add-fact").click()
            _click(page, "plan")
            plan = page.get_by_test_id("plan-result").inner_text()
            for skill in names:
                assert skill in plan
            _click(page, "run")
            page.get_by_test_id("verdict").filter(has_text="goal reached").wait_for(timeout=TIMEOUT_MS)
            page.screenshot(path=str(tmp_path / "pendant-goal-reached.png"), full_page=True)
            assert errors == []
        finally:
            browser.close()
    assert sorted(p.name for p in (library / "logs").glob("*.jsonl")) == [f"teach-00{i}.jsonl" for i in range(1, 5)]
    assert all((tmp_path / f"pendant-{n}.png").stat().st_size > 10_000 for n in ("start", "taught", "goal-reached"))
