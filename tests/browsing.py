"""Shared set-up of the headless-Chromium tests: the browser, the served app, and a page
opened on one map (Playwright driving the system browser, Debian's ``chromium``)."""

from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

import pytest

from fakes import TEST_TIMEOUT_S

CHROMIUM = Path("/usr/bin/chromium")

#: Marks of every browser test module: the marker, and a skip naming why without Chromium.
BROWSER_MARKS = [
    pytest.mark.browser,
    pytest.mark.skipif(not CHROMIUM.exists(), reason="headless Chromium not installed at /usr/bin/chromium "
                                                     "(apt-get install chromium)"),
]


@contextmanager
def served_app() -> Iterator[str]:
    """The web app served on 127.0.0.1 in a thread; yields its URL."""
    from igprm.serve import Settings, create_app
    from igprm.serve.background import serving

    with serving(create_app(Settings(timeout_s=TEST_TIMEOUT_S))) as url:
        yield url


@contextmanager
def chromium() -> Iterator[Any]:
    """A headless Chromium (Playwright) browser, closed afterwards."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=str(CHROMIUM), headless=True,
                               args=["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"])
        try:
            yield b
        finally:
            b.close()


@contextmanager
def page_on_map(browser: Any, server_url: str, map_id: str) -> Iterator[tuple[Any, list[str]]]:
    """(page, JavaScript errors): a page of the app with ``map_id`` selected and ready, and
    the list its page errors are collected in."""
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    pg = context.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda exc: errors.append(str(exc)))
    pg.goto(server_url + "/")
    pg.wait_for_selector("body[data-state=ready]", timeout=60_000)
    pg.select_option("#map-select", map_id)
    pg.wait_for_function(f"window.igprm.state.map && window.igprm.state.map.id === '{map_id}' "
                         "&& document.body.dataset.state === 'ready'", timeout=60_000)
    try:
        yield pg, errors
    finally:
        context.close()
