"""End-to-end (headless Chromium, as tests/test_browser.py): the page fetches the roadmap
drawing an answer names once per roadmap (``GET /api/roadmaps/{id}/drawing``), draws it,
and a new goal on the same roadmap draws it again without fetching it."""

from __future__ import annotations

from typing import Any, Iterator

import pytest

from browsing import BROWSER_MARKS, chromium, page_on_map, served_app

pytestmark = BROWSER_MARKS

MAP_ID = "synthetic-7"
PLAN_TIMEOUT_MS = 120_000


@pytest.fixture(scope="module")
def page() -> Iterator[Any]:
    with served_app() as url, chromium() as browser, page_on_map(browser, url, MAP_ID) as (pg, errors):
        yield pg
        assert not errors, f"JavaScript errors on the page: {errors}"


def click_map(page: Any, x: float, y: float) -> None:
    at = page.evaluate(f"window.igprm.toClient({x}, {y})")
    page.mouse.click(at["x"], at["y"])


def plan(page: Any, start: list[float], goal: list[float]) -> dict[str, Any]:
    click_map(page, *start)
    click_map(page, *goal)
    page.click("#plan-btn")
    page.wait_for_selector("body[data-state=planned]", timeout=PLAN_TIMEOUT_MS)
    return page.evaluate("window.igprm.lastResult.results[0]")


def roadmap_pixels_drawn(page: Any) -> float:
    """Share of the drawn roadmap's segment midpoints whose canvas pixel changes when the
    roadmap layer is hidden (the cost map and the path hidden)."""
    return page.evaluate("""async () => {
        const res = window.igprm.lastResult.results[0];
        const drawing = window.igprm.state.drawings.get(res.roadmap.id);
        const c = document.getElementById('map-canvas'), ctx = c.getContext('2d');
        const toggle = async (id, on) => {
            const box = document.getElementById(id);
            if (box.checked !== on) { box.click(); }
        };
        await toggle('show-cost', false); await toggle('show-path', false);
        const sample = () => drawing.segments.map(([x1, y1, x2, y2]) => {
            const p = window.igprm.toCanvas((x1 + x2) / 2, (y1 + y2) / 2);
            return Array.from(ctx.getImageData(Math.floor(p.x), Math.floor(p.y), 1, 1).data).join(',');
        });
        await toggle('show-roadmap', true);
        const on = sample();
        await toggle('show-roadmap', false);
        const off = sample();
        await toggle('show-roadmap', true); await toggle('show-cost', true); await toggle('show-path', true);
        return on.filter((v, i) => v !== off[i]).length / Math.max(on.length, 1);
    }""")


def test_the_drawing_is_fetched_once_per_roadmap_and_drawn(page: Any) -> None:
    from igprm.envs.synthetic import generate_scene

    fetched: list[str] = []
    page.on("request", lambda req: fetched.append(req.url) if "/api/roadmaps/" in req.url else None)
    sc = generate_scene(7)
    page.fill("#nodes", "300")
    page.fill("#instruction", "aim for wider paths")
    first = plan(page, sc.start.tolist(), sc.goal.tolist())
    ref = first["roadmap"]
    assert first["success"] and ref["url"] == f"/api/roadmaps/{ref['id']}/drawing"
    assert "segments" not in ref and "nodes" not in ref            # the answer names the drawing
    drawing = page.evaluate(f"window.igprm.state.drawings.get('{ref['id']}')")
    assert drawing["id"] == ref["id"] and len(drawing["nodes"]) == ref["total_nodes"] == 300
    assert len(drawing["segments"]) == ref["total_edges"]
    assert [u.endswith(ref["url"]) for u in fetched] == [True]
    assert roadmap_pixels_drawn(page) >= 0.5

    second = plan(page, sc.goal.tolist(), sc.start.tolist())      # a new query on the same roadmap
    assert second["success"] and second["roadmap"] == ref and second["id"] != first["id"]
    assert len(fetched) == 1                                       # not fetched again
    assert roadmap_pixels_drawn(page) >= 0.5
