"""The pendant in a real browser: a person follows the page's strip to teach four skills, reads them in plain
words, sets a goal, plans and runs it; the live image holds 30 frames a second."""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

from onedemo.pendant.scenes import read_start_scene
from onedemo.pendant.serve import BackgroundServer, bind, open_pendant, url_of
from onedemo.pendant.session import Settings
from pendant.driver import TOKEN

playwright = pytest.importorskip("playwright.sync_api")

if TYPE_CHECKING:
    from playwright.sync_api import Page

SCRIPT = (("grasp", "green"), ("release", "spot_3"), ("grasp", "red"), ("release", "green"))
"""Unstack green from yellow, place it on spot_3, pick red from spot_2, stack red on green."""
TIMEOUT_MS = 30_000
DEMONSTRATION = ["start", "move", "waypoint", "move", "waypoint", "gripper", "move", "waypoint", "stop"]
"""The strip's steps through one demonstration, as the page lights them."""
VARIABLE = re.compile(r"\?[A-Za-z_]")


def _idle(page: Page) -> None:
    """Waits until the page's last request has been answered."""
    page.wait_for_function("() => !document.body.classList.contains('busy')", timeout=TIMEOUT_MS)


def _click(page: Page, testid: str) -> None:
    page.get_by_test_id(testid).click()
    _idle(page)


def _lit(page: Page) -> str:
    """The step the strip lights now."""
    return page.locator("#strip li.next").get_attribute("data-step") or ""


def _drag(page: Page, source: str, target: str) -> None:
    """Drags one element of the goal sketch onto the centre of another."""
    start = page.get_by_test_id(source).bounding_box()
    end = page.get_by_test_id(target).bounding_box()
    assert start is not None and end is not None
    page.mouse.move(start["x"] + start["width"] / 2, start["y"] + start["height"] / 2)
    page.mouse.down()
    page.mouse.move(end["x"] + end["width"] / 2, end["y"] + end["height"] / 2, steps=5)
    page.mouse.up()


def _demonstrate(page: Page, node: str, cards: int) -> list[str]:
    """One demonstration done as the strip says: each lit step's button; the moves a person chooses for "move"."""
    moves = [("node", node), ("jog-z-", ""), ("jog-z+", "")]
    followed = []
    while True:
        step = _lit(page)
        followed.append(step)
        if step in ("start", "plan") and len(followed) == 1:  # "plan", or press start to teach another skill
            _click(page, "startstop")
        elif step == "move":
            what, where = moves.pop(0)
            if what == "node":
                _click(page, f"node-{where}")
            else:
                for _ in range(2):
                    _click(page, what)
        elif step in ("waypoint", "gripper"):
            _click(page, step)
        elif step == "stop":
            _click(page, "startstop")
            break
        else:
            raise AssertionError(f"the strip lit {step!r} after {followed}")
    page.wait_for_function(
        f"() => document.querySelectorAll('[data-testid=skill-card]').length === {cards}", timeout=TIMEOUT_MS
    )
    return followed


def test_a_person_follows_the_strip_to_teach_four_skills_and_runs_a_goal_nobody_demonstrated(
    chromium: str, live_server: str, library: Path, tmp_path: Path
) -> None:
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        try:
            page = browser.new_page(viewport={"width": 1700, "height": 1100})
            errors: list[str] = []
            urls: list[str] = []
            page.on("pageerror", lambda err: errors.append(str(err)))
            page.on("request", lambda request: urls.append(request.url))
            page.goto(live_server)
            assert TOKEN not in page.url  # the link's token was traded for the session cookie at once
            page.get_by_test_id("net-green").wait_for(timeout=TIMEOUT_MS)
            page.wait_for_function("() => window.pendantStats.frames > 0", timeout=TIMEOUT_MS)
            page.screenshot(path=str(tmp_path / "pendant-start.png"))
            assert _lit(page) == "start"
            for i, (_, node) in enumerate(SCRIPT, start=1):
                followed = _demonstrate(page, node, cards=i)
                assert followed[1:] == DEMONSTRATION[1:] and followed[0] in ("start", "plan")
                page.wait_for_function("() => document.querySelector('#strip li.next').dataset.step === 'plan'")
            names = page.get_by_test_id("skill-name").all_inner_texts()
            assert sorted(names) == [
                "pick_cube_from_spot",
                "place_cube_on_spot",
                "stack_cube_on_cube",
                "unstack_cube_from_cube",
            ]
            unstack = page.locator("[data-skill=unstack_cube_from_cube]")
            needs = unstack.get_by_test_id("need").all_inner_texts()
            assert any(n.startswith("green sits on yellow") for n in needs), needs
            assert any(n.startswith("the gripper holds nothing") for n in needs), needs
            assert "the gripper holds green" in unstack.get_by_test_id("afterwards").all_inner_texts()
            assert unstack.get_by_test_id("frame").inner_text().startswith("The motion is replayed relative to green")
            assert not VARIABLE.search(page.inner_text("body"))  # no ?variable anywhere on the page
            unstack.get_by_test_id("details").click()  # the PDDL is behind the toggle
            assert "(:action unstack_cube_from_cube" in unstack.inner_text()
            unstack.get_by_test_id("details").click()
            page.screenshot(path=str(tmp_path / "pendant-taught.png"))
            assert page.get_by_test_id("plan").is_visible() and page.get_by_test_id("run").is_visible()

            # a goal nobody demonstrated, needing all four skills: red back on spot_2, green on yellow.
            # First sketched: drag red (on top of green) onto spot_2, then green onto yellow
            _click(page, "sketch-reset")
            for cube, target in (("red", "spot_2"), ("green", "yellow")):
                _drag(page, f"sketch-{cube}", f"sketch-{target}")
            _click(page, "use-sketch")
            _click(page, "plan")
            sketched = page.get_by_test_id("plan-result").inner_text()
            assert all(skill in sketched for skill in names), sketched
            # then as facts, with a misspelt one first: the page's words, no command-line option
            page.reload()
            page.get_by_test_id("net-green").wait_for(timeout=TIMEOUT_MS)
            page.get_by_test_id("goal-facts").fill("(is_flying red)")
            _click(page, "plan")
            message = page.get_by_test_id("message").inner_text()
            assert "is_flying" in message and "--" not in message and "\n" not in message, message
            page.get_by_test_id("goal-facts").fill("")
            for label, a, b in (("is_occupying_spot", "red", "spot_2"), ("is_stacked_on", "green", "yellow")):
                page.get_by_test_id("fact-label").select_option(label)
                page.get_by_test_id("fact-arg1").select_option(a)
                page.get_by_test_id("fact-arg2").select_option(b)
                page.get_by_test_id("add-fact").click()
            _click(page, "plan")
            plan = page.get_by_test_id("plan-result").inner_text()
            for skill in names:
                assert skill in plan
            assert _lit(page) == "run"
            page.mouse.wheel(0, 3000)  # the plan and run panel stays in view when the page scrolls
            assert page.get_by_test_id("run").is_visible() and page.get_by_test_id("run").bounding_box() is not None
            page.get_by_test_id("run").click()  # four steps in physics, every one checked: it takes a while
            page.get_by_test_id("verdict").filter(has_text="goal reached").wait_for(timeout=4 * TIMEOUT_MS)
            page.screenshot(path=str(tmp_path / "pendant-goal-reached.png"), full_page=True)
            assert errors == []
            assert [u for u in urls[1:] if TOKEN in u] == []  # no URL after the first carries the token
        finally:
            browser.close()
    assert sorted(p.name for p in (library / "logs").glob("*.jsonl")) == [f"teach-00{i}.jsonl" for i in range(1, 5)]
    assert all((tmp_path / f"pendant-{n}.png").stat().st_size > 10_000 for n in ("start", "taught", "goal-reached"))


@pytest.fixture
def real_time_server(library: Path) -> Iterator[str]:
    """A real server of a pendant at real-time pace, with images; its URL with the token."""
    sock = bind("127.0.0.1", 0)
    with open_pendant(read_start_scene(None), Settings(library, pace=1.0), TOKEN) as app, BackgroundServer(app, sock):
        yield url_of(sock, TOKEN)


def test_the_live_image_is_there_at_once_and_holds_30_frames_a_second(chromium: str, real_time_server: str) -> None:
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        try:
            page = browser.new_page(viewport={"width": 1700, "height": 1100})
            page.goto(real_time_server)
            page.wait_for_function("() => window.pendantStats.frames > 0", timeout=TIMEOUT_MS)
            start = page.evaluate("() => window.pendantStats.arrivals.length")
            page.evaluate(  # the gripper jogs back and forth meanwhile: new images, as when a person teaches
                """() => { const go = async (i) => { if (i >= 12) return;
                     await fetch('/api/jog', {method: 'POST', headers: {'Content-Type': 'application/json'},
                                 body: JSON.stringify({dz: i % 2 ? -0.05 : 0.05})}); go(i + 1); }; go(0); }"""
            )
            page.wait_for_timeout(10_500)
            arrivals = page.evaluate("() => window.pendantStats.arrivals")[start:]
            window = [t for t in arrivals if t - arrivals[0] <= 10_000]
            assert len(window) / 10.0 >= 30.0, f"{len(window) / 10.0:.1f} frames/s"
            assert page.evaluate("() => window.pendantStats.images") > 10  # and new images, not one repeated
        finally:
            browser.close()


def test_the_page_draws_the_arm_and_a_drag_in_the_top_view_moves_it(
    chromium: str, live_server: str, tmp_path: Path
) -> None:
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        try:
            page = browser.new_page(viewport={"width": 1700, "height": 1100})
            errors: list[str] = []
            page.on("pageerror", lambda err: errors.append(str(err)))
            page.goto(live_server)
            page.wait_for_function("() => document.querySelectorAll('[data-testid=arm-link]').length === 5")
            page.wait_for_function("() => window.pendantStats.frames > 0", timeout=TIMEOUT_MS)
            page.get_by_test_id("side-arm").wait_for(timeout=TIMEOUT_MS)
            page.screenshot(path=str(tmp_path / "pendant-arm.png"))
            tcp = page.locator("[data-testid=arm-link][data-to=tcp]")
            before = [float(tcp.get_attribute(a) or "nan") for a in ("x2", "y2")]
            marker = page.get_by_test_id("gripper-marker").bounding_box()
            assert marker is not None
            _click(page, "drag-mode")
            x, y = marker["x"] + marker["width"] / 2, marker["y"] + marker["height"] / 2
            page.mouse.move(x, y)
            page.mouse.down()
            page.mouse.move(x - 40, y - 30, steps=4)  # away from the robot and to the left: x and y grow
            page.mouse.up()
            page.wait_for_function(
                "() => { const d = window.pendantDrag; return d.answered === d.sent && d.sent > 0 && !d.inflight; }",
                timeout=TIMEOUT_MS,
            )
            state = page.evaluate("() => fetch('/api/state').then((r) => r.json())")
            assert state["gripper_pose"][0] > 0.33 and state["gripper_pose"][1] > 0.02, state["gripper_pose"]
            page.wait_for_function(  # the drawing followed the arm
                f"() => Math.hypot(document.querySelector('[data-testid=arm-link][data-to=tcp]').x2.baseVal.value"
                f" - {before[0]}, document.querySelector('[data-testid=arm-link][data-to=tcp]').y2.baseVal.value"
                f" - {before[1]}) > 20",
                timeout=TIMEOUT_MS,
            )
            page.screenshot(path=str(tmp_path / "pendant-dragged.png"))
            assert errors == []
        finally:
            browser.close()
