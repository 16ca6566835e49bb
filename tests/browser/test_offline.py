"""A classroom may have no internet: nothing the page does may leave loopback. Every request of
three pages opened at once (loading, the sweep, slider moves, every tab, a download, a hostile
link) is recorded at the browser context and any other host is refused and reported."""

from __future__ import annotations

import re
import time
import urllib.request

import pytest

from helpers import drag_slider, wait_for_page

pytestmark = pytest.mark.browser

LOCAL = re.compile(r"^(https?|wss?)://(localhost|127\.0\.0\.1)(:\d+)?/|^(data|blob|about):")


def _watch(ctx, outside):
    def route(r):
        if LOCAL.match(r.request.url):
            r.continue_()
        else:
            outside.append(r.request.url)
            r.abort()
    ctx.route("**/*", route)
    # websockets are not routed: record them from each page
    return lambda page: page.on("websocket", lambda ws: None if LOCAL.match(ws.url)
                                else outside.append(ws.url))


def test_the_page_never_asks_for_anything_outside_loopback(browser, server, tmp_path):
    html = urllib.request.urlopen(server.url).read().decode()
    assert not re.findall(r"""(?:src|href)=["']https?://(?!localhost|127\.0\.0\.1)""", html)
    ctx = browser.new_context(viewport={"width": 1600, "height": 1000}, accept_downloads=True)
    outside, failed = [], []
    watch = _watch(ctx, outside)
    pages = []
    for query in ("", "?ric_um=42&damping=constant", "?measures=" + "[" + ",".join(
            ['"DET"'] * 300) + "]"):
        page = ctx.new_page()
        watch(page)
        page.on("requestfailed", lambda r: failed.append((r.url, r.failure)))
        page.goto(server.url + query)
        pages.append(page)
    for page in pages:
        wait_for_page(page)
    page = pages[0]
    page.wait_for_selector("text=100 points (100 succeeded)", timeout=180_000)
    for dx in (40, -30, 25):
        drag_slider(page, 0, dx)
        time.sleep(0.3)
    for tab in page.locator(".bk-tab").all():
        tab.click()
        time.sleep(0.2)
    with page.expect_download() as dl:
        page.locator(".bk-btn", has_text="Sweep (JSON)").click()
    dl.value.save_as(tmp_path / "sweep.json")
    assert "more than once" in pages[2].locator("text=/more than once/").first.inner_text()
    time.sleep(1.0)
    # the recorder itself: one request this test makes on purpose must be caught
    page.evaluate("() => fetch('http://example.invalid/probe').catch(() => null)")
    time.sleep(0.5)
    ctx.close()
    assert outside == ["http://example.invalid/probe"], outside
    assert [f for f in failed if not LOCAL.match(f[0])] == [
        ("http://example.invalid/probe", "net::ERR_FAILED")]
