"""Fixtures for the real-Chromium tests: one served app and one browser per module."""

import pytest

from helpers import AppServer, launch_chromium

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with AppServer(tmp_path_factory.mktemp("served-cache")) as srv:
        yield srv


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p:
        b = launch_chromium(p)
        yield b
        b.close()


@pytest.fixture
def page(browser):
    ctx = browser.new_context(viewport={"width": 1600, "height": 2300}, accept_downloads=True)
    pg = ctx.new_page()
    pg.console_errors = []
    pg.on("console", lambda m: pg.console_errors.append(m.text) if m.type == "error" else None)
    pg.on("pageerror", lambda e: pg.console_errors.append(f"pageerror: {e} {e.stack[:400]}"))
    yield pg
    ctx.close()


@pytest.fixture(autouse=True)
def _no_server_traceback(request):
    """Fail a test during which the server logged a traceback: an exception in a callback
    never reaches the page, it only shows as a control that does nothing."""
    if "server" not in request.fixturenames:
        yield
        return
    srv = request.getfixturevalue("server")
    start = len(srv.log())
    yield
    new = srv.log()[start:]
    assert "Traceback" not in new, new[-3000:]
