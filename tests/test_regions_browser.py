"""End-to-end: named places on the web page in headless Chromium. Picks the Willow map,
sees its bundled regions drawn and named, clicks a name on the map and a chip to insert
them into the instruction, and checks that a plan request carries the regions id. Saves a
screenshot: into docs/figures/regions_web.png when IGPRM_UPDATE_DOCS=1, else into tmp_path.

Needs /usr/bin/chromium; skipped with that reason without it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Iterator

import pytest

from browsing import BROWSER_MARKS, chromium, page_on_map, served_app

DOCS_SHOT = Path(__file__).resolve().parents[1] / "docs" / "figures" / "regions_web.png"
MAP_ID = "willow-full"

pytestmark = BROWSER_MARKS


@pytest.fixture(scope="module")
def server_url() -> Iterator[str]:
    with served_app() as url:
        yield url


@pytest.fixture()
def page(server_url: str) -> Iterator[Any]:
    with chromium() as browser, page_on_map(browser, server_url, MAP_ID) as (pg, errors):
        yield pg
    assert not errors, f"JavaScript errors on the page: {errors}"


def test_regions_drawn_named_and_inserted(page: Any, tmp_path: Path) -> None:
    from igprm.regions import bundled_regions_path, load_regions

    names = list(load_regions(bundled_regions_path(MAP_ID)).names)
    assert page.input_value("#regions-select") == f"bundled-{MAP_ID}"
    chips = page.locator("#regions-list .place")
    assert chips.count() == len(names)
    drawn = page.evaluate("window.igprm.state.labelBoxes.map((b) => b.name)")
    assert drawn == names

    # click the name drawn on the map: it goes into the instruction box
    page.fill("#instruction", "stay out of the ")
    box = page.evaluate("window.igprm.state.labelBoxes.find((b) => b.name === 'lobby')")
    canvas = page.locator("#map-canvas").bounding_box()
    scale = canvas["width"] / page.evaluate("document.getElementById('map-canvas').width")
    page.mouse.click(canvas["x"] + (box["x"] + box["w"] / 2) * scale, canvas["y"] + (box["y"] + box["h"] / 2) * scale)
    assert page.input_value("#instruction") == "stay out of the lobby"
    assert page.evaluate("window.igprm.state.start") is None  # a place click sets no point

    page.evaluate("document.getElementById('instruction').setSelectionRange(1e6, 1e6)")
    page.type("#instruction", " and go through the")
    page.locator("#regions-list .place", has_text="west corridor").click()
    assert page.input_value("#instruction") == "stay out of the lobby and go through the west corridor"

    shot = DOCS_SHOT if os.environ.get("IGPRM_UPDATE_DOCS") == "1" else tmp_path / "regions_web.png"
    shot.parent.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(shot), full_page=False)
    assert shot.stat().st_size > 10_000

    # hiding the places stops name clicks; a plan request carries the regions id
    page.uncheck("#show-regions")
    assert page.evaluate("window.igprm.state.labelBoxes.length") == 0
    for x, y in ((175.5, 320.5), (420.5, 320.5)):  # free cells of the Willow map (north corridor row)
        at = page.evaluate(f"window.igprm.toClient({x}, {y})")
        page.mouse.click(at["x"], at["y"])
    assert page.evaluate("window.igprm.state.goal") is not None
    page.click("#plan-btn")
    page.wait_for_function("['planned', 'error', 'refused'].includes(document.body.dataset.state)", timeout=120_000)
    assert page.evaluate("window.igprm.state.request.regions") == f"bundled-{MAP_ID}"


def test_choosing_no_regions_clears_them(page: Any) -> None:
    page.select_option("#regions-select", "")
    assert page.evaluate("window.igprm.state.regions") is None
    assert "no regions chosen" in page.inner_text("#regions-list")
