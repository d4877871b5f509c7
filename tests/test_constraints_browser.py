"""End-to-end, headless Chromium: a sentence with a speed zone on the Willow map with its
bundled regions; the page plans it, draws the zone (no JavaScript error), lists the zone
among the metrics and offers the Nav2 speed mask download.

Needs /usr/bin/chromium; skipped with that reason without it.
"""

from __future__ import annotations

from pathlib import Path

from browsing import BROWSER_MARKS, chromium, page_on_map, served_app

pytestmark = BROWSER_MARKS


def test_a_zone_is_drawn_listed_and_its_speed_mask_offered(tmp_path: Path) -> None:
    with served_app() as url, chromium() as browser, page_on_map(browser, url, "willow-full") as (page, errors):
        for x, y in ((175.5, 320.5), (420.5, 320.5)):  # free cells of the north corridor row
            at = page.evaluate(f"window.igprm.toClient({x}, {y})")
            page.mouse.click(at["x"], at["y"])
        page.fill("#instruction", "hurry, but slow down in the lobby")
        page.click("#plan-btn")
        page.wait_for_function("['planned', 'error', 'refused'].includes(document.body.dataset.state)",
                               timeout=120_000)
        assert page.evaluate("document.body.dataset.state") == "planned"
        hrefs = page.eval_on_selector_all("#downloads a", "els => els.map(e => e.getAttribute('href'))")
        assert any(h.endswith("/speed_mask.zip") for h in hrefs), hrefs
        assert "lobby: 50 % speed, careful" in page.inner_text("#single-results")
        page.screenshot(path=str(tmp_path / "zone.png"))
        assert not errors, f"JavaScript errors on the page: {errors}"
