"""End-to-end: the real server on 127.0.0.1 driven by headless Chromium (Playwright with the
system browser). Loads the page, clicks start and goal on the canvas, types an instruction,
plans, and checks the drawn path and the JSON behind it. Saves a screenshot: into
docs/images/web.png when IGPRM_UPDATE_DOCS=1, else into the test's tmp_path.

Needs /usr/bin/chromium (Debian package ``chromium``); skipped with that reason without it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest

from browsing import BROWSER_MARKS, chromium, page_on_map, served_app

DOCS_SHOT = Path(__file__).resolve().parents[1] / "docs" / "images" / "web.png"

pytestmark = BROWSER_MARKS

MAP_ID = "synthetic-7"
INSTRUCTION = "Squeeze through the narrowest gaps you can find."
PLAN_TIMEOUT_MS = 120_000


@pytest.fixture(scope="module")
def server_url() -> Iterator[str]:
    with served_app() as url:
        yield url


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    with chromium() as b:
        yield b


@pytest.fixture()
def page(browser: Any, server_url: str) -> Iterator[Any]:
    with page_on_map(browser, server_url, MAP_ID) as (pg, errors):
        yield pg
    assert not errors, f"JavaScript errors on the page: {errors}"


def scene() -> Any:
    from igprm.envs.synthetic import generate_scene

    return generate_scene(7)


def click_map(page: Any, x: float, y: float) -> None:
    """Click the map canvas at map pixel (x, y)."""
    at = page.evaluate(f"window.igprm.toClient({x}, {y})")
    page.mouse.click(at["x"], at["y"])


def drawn_path_fraction(page: Any) -> float:
    """Share of path segment midpoints whose canvas pixel has the path colour."""
    return page.evaluate("""() => {
        const res = window.igprm.lastResult.results[0];
        const c = document.getElementById('map-canvas'), ctx = c.getContext('2d');
        const hex = window.igprm.pathColor, want = [1, 3, 5].map(i => parseInt(hex.slice(i, i + 2), 16));
        const pts = res.path.pixels;
        let hits = 0, n = 0;
        for (let i = 0; i + 1 < pts.length; i++) {
            const mx = (pts[i][0] + pts[i + 1][0]) / 2, my = (pts[i][1] + pts[i + 1][1]) / 2;
            const p = window.igprm.toCanvas(mx, my);
            const d = ctx.getImageData(Math.floor(p.x), Math.floor(p.y), 1, 1).data;
            n++;
            if (Math.abs(d[0] - want[0]) + Math.abs(d[1] - want[1]) + Math.abs(d[2] - want[2]) < 40) hits++;
        }
        return n ? hits / n : 0;
    }""")


def test_click_start_and_goal_type_plan_and_see_the_path(page: Any, tmp_path: Path) -> None:
    sc = scene()
    (sx, sy), (gx, gy) = sc.start.tolist(), sc.goal.tolist()
    click_map(page, sx, sy)
    click_map(page, gx, gy)
    assert page.evaluate("window.igprm.state.start") == [sx, sy]
    assert page.evaluate("window.igprm.state.goal") == [gx, gy]
    page.fill("#nodes", "300")
    page.fill("#instruction", INSTRUCTION)
    page.click("#plan-btn")
    page.wait_for_selector("body[data-state=planned]", timeout=PLAN_TIMEOUT_MS)

    data = page.evaluate("window.igprm.lastResult")
    assert data["map"]["id"] == MAP_ID and len(data["results"]) == 1
    result = data["results"][0]
    assert result["success"], result["message"]
    path = np.asarray(result["path"]["pixels"])
    np.testing.assert_allclose(path[0], [sx, sy])
    np.testing.assert_allclose(path[-1], [gx, gy])
    for a, b in zip(path[:-1], path[1:]):  # collision-free on the scene's occupancy
        s = a + np.linspace(0, 1, 400)[:, None] * (b - a)
        assert not sc.occupancy[np.floor(s[:, 1]).astype(int), np.floor(s[:, 0]).astype(int)].any()
    assert result["interpretation"]["text"] == INSTRUCTION
    assert result["metrics"]["nodes"] == 300

    assert drawn_path_fraction(page) >= 0.7
    understood = page.inner_text("#understood")
    assert result["interpretation"]["intent"].replace("_", " ") in understood
    assert "nearest training sentence" in understood
    hrefs = page.eval_on_selector_all("#downloads a", "els => els.map(e => e.getAttribute('href'))")
    assert result["downloads"]["path_yaml"] in hrefs and result["downloads"]["nav2_mask_zip"] in hrefs

    out = DOCS_SHOT if os.environ.get("IGPRM_UPDATE_DOCS") == "1" else tmp_path / "web.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(out), full_page=True)
    assert out.stat().st_size > 10_000


def test_compare_mode_draws_one_panel_per_instruction(page: Any) -> None:
    sc = scene()
    click_map(page, *sc.start.tolist())
    click_map(page, *sc.goal.tolist())
    page.check("#compare-mode")
    texts = ["Take the wider passage through each wall.", "Take the narrower passage through each wall."]
    page.fill("#instruction", "\n".join(texts))
    page.click("#plan-btn")
    page.wait_for_selector("body[data-state=planned]", timeout=PLAN_TIMEOUT_MS)
    data = page.evaluate("window.igprm.lastResult")
    assert [r["instruction"] for r in data["results"]] == texts
    assert page.locator("#compare-results .panel").count() == 2
    assert page.locator("#compare-results canvas").count() == 2


def test_third_click_starts_over_and_walls_are_not_accepted(page: Any) -> None:
    sc = scene()
    click_map(page, *sc.start.tolist())
    click_map(page, *sc.goal.tolist())
    click_map(page, *sc.goal.tolist())
    assert page.evaluate("window.igprm.state.goal") is None
    assert page.evaluate("window.igprm.state.start") == sc.goal.tolist()
    row, col = np.argwhere(sc.occupancy)[0]
    click_map(page, col + 0.5, row + 0.5)
    assert page.evaluate("window.igprm.state.goal") is None
    assert "obstacle" in page.inner_text("#status")


def test_refused_instruction_shows_the_reason_and_plans_anyway(page: Any) -> None:
    sc = scene()
    click_map(page, *sc.start.tolist())
    click_map(page, *sc.goal.tolist())
    page.fill("#instruction", "what a lovely day, shall we have tea?")
    page.click("#plan-btn")
    page.wait_for_selector("body[data-state=refused]", timeout=PLAN_TIMEOUT_MS)
    assert page.is_visible("#refusal")
    assert "lovely day" in page.inner_text("#refusal-clauses")
    page.click("#force-btn")
    page.wait_for_selector("body[data-state=planned]", timeout=PLAN_TIMEOUT_MS)
    assert "nothing about the route" in page.inner_text("#refusal-message")
    result = page.evaluate("window.igprm.lastResult.results[0]")
    assert result["refusal"] is None and any("forced" in n for n in result["notes"])
    assert "not understood" in page.inner_text("#understood")


def test_a_refusal_replaces_the_previous_reading_and_path(page: Any) -> None:
    sc = scene()
    click_map(page, *sc.start.tolist())
    click_map(page, *sc.goal.tolist())
    page.fill("#instruction", INSTRUCTION)
    page.click("#plan-btn")
    page.wait_for_selector("body[data-state=planned]", timeout=PLAN_TIMEOUT_MS)
    assert "Not planned" not in page.inner_text("#understood")
    page.fill("#instruction", "what a lovely day, shall we have tea?")
    page.click("#plan-btn")
    page.wait_for_selector("body[data-state=refused]", timeout=PLAN_TIMEOUT_MS)
    understood = page.inner_text("#understood")
    assert "Not planned" in understood and "nearest training sentence" not in understood
    assert page.evaluate("window.igprm.state.response") is None
    assert "No plan yet" in page.inner_text("#metrics")
