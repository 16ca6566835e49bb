"""What a user types or links, in real Chromium: a refused value is said in the page (the
control's label, the value, the range in its unit), the widget and the URL show what the page
shows, and the server logs no traceback (conftest)."""

import re
import time
import urllib.parse

import pytest
from playwright.sync_api import expect

from helpers import slider_title, wait_for_page

pytestmark = pytest.mark.browser

MESSAGE = "text=/ is not (allowed|a number)|must look like/"


def _open(page, url):
    page.goto(url)
    wait_for_page(page)


def _query(page) -> dict:
    return dict(urllib.parse.parse_qsl(urllib.parse.urlparse(page.url).query))


def _message(page) -> str:
    page.wait_for_selector(MESSAGE, timeout=15_000)
    return page.locator(MESSAGE).first.inner_text()


def _wait_url(page, key, value):
    page.wait_for_function("([k, v]) => new URLSearchParams(location.search).get(k) === v",
                           arg=[key, value], timeout=15_000)


def _wait_sweep(page):
    # closed while the sweep still sends progress, Tornado logs a write to the closed socket
    page.wait_for_selector("text=/100 points \\(100 succeeded\\)/", timeout=180_000)


def test_a_bad_ric_in_the_link_is_said_and_the_url_corrected(page, server):
    _open(page, server.url + "?ric_um=-5")
    assert _message(page) == ("In the link, RIC [µm] = -5 is not allowed: it must be from 0 to "
                              "100 µm. Kept 15.")
    _wait_url(page, "ric_um", "15")
    assert "ric_um=-5" not in page.url
    assert slider_title(page, 0) == "RIC [µm]: 15"
    assert page.console_errors == []
    _wait_sweep(page)


def test_every_bad_value_of_a_link_is_said(page, server):
    _open(page, server.url + "?m=1000&rr=2&tau=abc&damping=foo&variable_law=table"
                             "&table=1:0.1,25:x&ric_um=42")
    box = page.locator(MESSAGE).first
    page.wait_for_selector(MESSAGE, timeout=15_000)
    lines = box.inner_text().splitlines()
    assert lines == [
        "In the link, Dimension m = 1000 is not allowed: it must be an integer from 1 to 30. "
        "Kept 5.",
        "In the link, Target recurrence rate = 2 is not allowed: it must be more than 0 and "
        "less than 1. Kept 0.05.",
        "In the link, Delay τ [samples] = 'abc' is not a number: it must be an integer from 1 to "
        "200 samples. Kept 5.",
        "In the link, Damping of this point = 'foo' is not allowed: it must be one of variable, "
        "constant. Kept 'variable'.",
        "In the link, Table law item 2 ('25:x') must look like 'RIC_µm:c̃', e.g. '25:0.05'. "
        "Kept '1:0.10, 25:0.05, 50:0.01'."]
    # the good values of the same link are applied (the caption follows), the bad corrected
    page.wait_for_selector("text=/RIC 42 µm/", timeout=15_000)
    _wait_url(page, "m", "5")
    q = _query(page)
    assert (q["ric_um"], q["m"], q["rr"], q["tau"], q["damping"], q["variable_law"]) == \
        ("42", "5", "0.05", "5", "variable", "table")
    assert q["table"] == "1:0.10, 25:0.05, 50:0.01"
    assert page.console_errors == []
    _wait_sweep(page)


def _ric_box(page):
    """The number input beside the RIC slider (the sidebar's first input box)."""
    return page.locator("input.bk-input").first


def test_an_out_of_range_number_typed_is_said_and_put_back(page, server):
    _open(page, server.url)
    box = _ric_box(page)
    assert box.input_value() == "15"
    box.fill("500")
    box.press("Enter")
    assert _message(page) == ("RIC [µm] = 500 is not allowed: it must be from 0 to 100 µm. "
                              "Kept 15.")
    expect(box).to_have_value("15", timeout=10_000)
    assert slider_title(page, 0) == "RIC [µm]: 15" and "ric_um=500" not in page.url
    # a value beyond the slider's span but inside the range: taken, the slider widens to it
    box.fill("80")
    box.press("Enter")
    _wait_url(page, "ric_um", "80")
    page.wait_for_selector("text=/RIC 80 µm/", timeout=15_000)
    assert slider_title(page, 0) == "RIC [µm]: 80"
    assert page.locator(MESSAGE).count() == 0           # an accepted input clears the message
    page.wait_for_selector("text=/outside the sweep's 1–50 µm/", timeout=10_000)
    assert page.console_errors == []
    _wait_sweep(page)


def test_a_theiler_window_beyond_n_is_said(page, server):
    _open(page, server.url)
    page.get_by_text("Sampling and RQA details").click()
    label = page.get_by_text("Theiler window", exact=True)
    label.wait_for(timeout=10_000)
    box = page.locator(".bk-input-group", has=label).locator("input")
    box.fill("1500")
    box.press("Enter")
    assert _message(page) == ("Theiler window = 1500 is not allowed: it must be an integer from "
                              "0 to 1499 (N − 1, with RQA length N [vectors] = 1500). Kept 1.")
    expect(box).to_have_value("1", timeout=10_000)
    assert "theiler" not in _query(page)
    assert page.console_errors == []
    _wait_sweep(page)


def test_the_message_stays_in_view_while_the_sidebar_scrolls(browser, server):
    ctx = browser.new_context(viewport={"width": 1024, "height": 768})
    pg = ctx.new_page()
    try:
        _open(pg, server.url + "?tau=abc")
        pg.wait_for_selector(MESSAGE, timeout=15_000)
        pg.get_by_text("Display", exact=False).last.scroll_into_view_if_needed()
        time.sleep(0.3)
        box = pg.locator(MESSAGE).first.bounding_box()
        assert box is not None and 0 <= box["y"] < 768, box
        _wait_sweep(pg)
    finally:
        ctx.close()


def test_the_links_values_are_rounded(page, server):
    """A slider's value reaches the URL rounded (no 0.07500000000000001), and the defaults stay
    out of it."""
    _open(page, server.url)
    # RIC; the player's step in µm, in rpm (hidden over RIC) and frames/s; table, c̃, τ, m, RR
    rr = page.locator("input.bk-input").nth(8)
    rr.fill("0.07500000000000001")
    rr.press("Enter")
    _wait_url(page, "rr", "0.075")
    assert not re.search(r"\d{13,}", page.url), page.url
    assert "speed_rpm" not in page.url
    _wait_sweep(page)


_SEND = ("(v) => { const m = [...Bokeh.documents[0].all_models].find(m => m.type === 'Slider'"
         " && String(m.title).startsWith('RIC')); m.value_throttled = v; }")


def test_values_a_websocket_sends_beyond_a_slider_are_said_or_refused_in_one_line(page, server):
    """What only a hand-made websocket message can send: a number outside the range is said in
    the page like a typed one; a value of the wrong type is refused by Bokeh before the app, in
    one line of the log, without a traceback (conftest fails on any)."""
    _open(page, server.url)
    for value, shown in ((1e9, "1000000000"), (-5, "-5"), ("Infinity", "inf")):
        page.evaluate(_SEND.replace("= v;", "= (v === 'Infinity' ? Infinity : v);"), value)
        page.wait_for_selector(f"text=/RIC \\[µm\\] = {shown} is not allowed/", timeout=15_000)
        assert "it must be from 0 to 100 µm. Kept 15." in _message(page)
    before = server.log()
    for value in ("abc", None):
        page.evaluate(_SEND, value)
    deadline = time.time() + 10
    while server.log().count("refused a value sent by a page") < 2 and time.time() < deadline:
        time.sleep(0.2)
    new = server.log()[len(before):]
    assert new.count("refused a value sent by a page") == 2, new
    assert slider_title(page, 0) == "RIC [µm]: 15"
    _wait_sweep(page)
