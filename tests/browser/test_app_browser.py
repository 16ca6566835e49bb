"""The served app in real Chromium (Debian's, driven by Playwright).

Each test loads the page from a real ``bearing-app serve`` started by the fixture, acts like a
user (drags sliders, opens URLs, clicks downloads) and checks what BokehJS received.
"""

import json
import os
import re
import time
from pathlib import Path

import pytest

from helpers import (MARK_MOUSEUP_JS, WATCH_SOURCES_JS, drag_slider, slider_title,
                     wait_for_changes, wait_for_page)

pytestmark = pytest.mark.browser
ASSETS = Path(__file__).resolve().parents[2] / "assets"


def _open(page, url):
    page.goto(url)
    wait_for_page(page)
    page.evaluate(WATCH_SOURCES_JS)
    page.evaluate(MARK_MOUSEUP_JS)


def _caption(page) -> str:
    # the visible one: compare's section, built ahead while hidden, holds captions of its own
    return page.locator("text=/RIC .* µm \\(/ >> visible=true").first.inner_text()


def _wait_sweep(page, timeout_ms=180_000):
    page.wait_for_selector("text=/100 points \\(100 succeeded\\)/", timeout=timeout_ms)


def test_page_loads_without_console_errors_and_draws_everything(page, server, tmp_path):
    _open(page, server.url)
    assert "15 µm" in _caption(page)
    _wait_sweep(page)
    time.sleep(1.0)
    tags = page.evaluate("() => [...Bokeh.documents[0].all_models].filter(m => m.type === "
                         "'ColumnDataSource').map(m => Object.keys(m.data).join('|'))")
    assert any(t.startswith("t|ax") for t in tags) and any(t.startswith("url") for t in tags)
    # nine sweep figures and the focus figure beside the trace, each with data for both laws,
    # plus four class bands per figure
    sweeps = page.evaluate("() => [...Bokeh.documents[0].all_models].filter(m => m.type === "
                           "'ColumnDataSource' && 'ric' in m.data && 'constant' in m.data)"
                           ".map(m => m.data.ric.length)")
    assert sweeps == [50] * 10
    bands = page.evaluate("() => [...Bokeh.documents[0].all_models].filter(m => m.type === "
                          "'ColumnDataSource' && 'x0' in m.data && 'x1' in m.data)"
                          ".map(m => m.data.name.join(','))")
    assert bands and all(b == "C2,CN,C3,C4" for b in bands)
    strips = page.evaluate("() => [...Bokeh.documents[0].all_models].filter(m => m.type === "
                           "'VStrip').length")
    assert strips >= 9
    # message boxes (error, speed warning) stay hidden while they have nothing to say
    empty = page.evaluate("() => [...Bokeh.documents[0].all_models].filter(m => m.type === "
                          "'Div' && m.visible && m.text === '' && "
                          "'background-color' in (m.styles || {})).length")
    assert empty == 0
    assert page.console_errors == []
    # and the server's Bokeh validation of the page's models found nothing to warn about
    assert not re.search(r"\b[WE]-\d{4} \(", server.log()), server.log()
    # BokehJS's 1.8 MB MathJax bundle is not loaded (the page holds no Panel HTML model)
    scripts = page.evaluate("() => performance.getEntriesByType('resource')"
                            ".map(r => r.name).filter(n => n.includes('.js'))")
    assert any("bokeh.min.js" in n for n in scripts)
    assert not [n for n in scripts if "mathjax" in n.lower()], scripts
    # the README's screenshot: rewritten only when asked, so a test run leaves the checkout clean
    out = ASSETS if os.environ.get("BEARING_APP_UPDATE_ASSETS") == "1" else tmp_path
    out.mkdir(exist_ok=True)
    page.screenshot(path=str(out / "app_screenshot.png"),
                    clip={"x": 0, "y": 0, "width": 1600, "height": 1880})
    assert (out / "app_screenshot.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_moving_ric_changes_trace_and_recurrence_plot(page, server):
    _open(page, server.url)
    before = _caption(page)
    t0 = page.evaluate("() => performance.now()")
    drag_slider(page, 0, 90)
    wait_for_changes(page, ["trace", "rp"], t0)
    page.wait_for_function("(before) => !document.body.innerText.includes(before)", arg=before,
                           timeout=10_000)
    ric = float(re.search(r"RIC \[µm\]: ([\d.]+)", slider_title(page, 0)).group(1))
    assert ric > 15.0 and f"{ric:g} µm" in _caption(page)
    assert page.console_errors == []


@pytest.mark.parametrize("index, label", [(1, "Delay τ"), (2, "Dimension m"),
                                          (3, "Target recurrence rate")])
def test_rqa_controls_recompute(page, server, index, label):
    _open(page, server.url)
    rp_text = page.locator("text=/N = 1500, ε =/").first.inner_text()
    t0 = page.evaluate("() => performance.now()")
    drag_slider(page, index, 40)
    assert label in slider_title(page, index)
    wait_for_changes(page, ["rp"], t0)
    page.wait_for_function("(before) => !document.body.innerText.includes(before)",
                           arg=rp_text, timeout=10_000)
    if index == 3:
        rr = float(slider_title(page, 3).split(":")[1])
        assert f"RR = {rr:.3%}" in page.locator("text=/N = 1500, ε =/").first.inner_text()
    assert page.console_errors == []


def test_url_parameters_restore_the_state(page, server):
    _open(page, server.url + "?ric_um=42&tau=3&damping=constant")
    cap = _caption(page)
    assert "42 µm" in cap and "c̃ = 0.01" in cap
    assert slider_title(page, 0).endswith("42") and slider_title(page, 1).endswith("3")
    # and the other way round: moving a control writes the URL
    drag_slider(page, 2, 40)
    page.wait_for_function("() => location.search.includes('m=')", timeout=10_000)
    assert "ric_um=42" in page.url


def test_downloads_work(page, server, tmp_path):
    _open(page, server.url)
    with page.expect_download() as dl:
        page.locator(".bk-btn", has_text="RQA (JSON)").click()
    path = tmp_path / "rqa.json"
    dl.value.save_as(path)
    data = json.loads(path.read_text())     # the format of ``bearing-app rqa``
    assert data["command"] == "app" and data["source"]["app_settings"]["ric_um"] == 15.0
    assert 0.0 < data["measures"]["DET"] <= 1.0
    assert abs(data["measures"]["RR"] - 0.05) < 1e-3 and data["eps"] > 0
    assert data["n_vectors"] == 1500 and data["settings"]["tau"] == 5
    with page.expect_download() as dl:
        page.locator(".bk-btn", has_text="Trace (CSV)").click()
    csv = tmp_path / "trace.csv"
    dl.value.save_as(csv)
    lines = csv.read_text().splitlines()     # the format of ``bearing-app simulate``
    assert lines[0].startswith("# bearing_app") and '"ric_um": 15.0' in lines[0]
    assert lines[1].startswith("# ModelParams(") and lines[2].startswith("# SimConfig(")
    assert lines[3].startswith("t,t_s,x,x_um")
    assert len(lines) == 4 + 1520


def test_two_sessions_stay_responsive(browser, server):
    pages = []
    for _ in range(2):
        ctx = browser.new_context(viewport={"width": 1400, "height": 1200})
        pg = ctx.new_page()
        _open(pg, server.url)
        pages.append(pg)
    starts = [pg.evaluate("() => performance.now()") for pg in pages]
    for pg in pages:
        drag_slider(pg, 0, 60)
    for pg, t0 in zip(pages, starts):
        wait_for_changes(pg, ["trace", "rp"], t0, timeout_ms=15_000)
    for pg in pages:
        pg.context.close()


def test_advanced_section_opens_and_drives_the_model(page, server):
    _open(page, server.url)
    sliders = page.locator(".noUi-target").count()
    assert page.locator("text=/exceeds the 6309/").count() == 0
    page.get_by_text("Operating conditions").click()
    page.locator(".noUi-target").nth(sliders).wait_for(timeout=10_000)  # built on opening
    assert slider_title(page, 4).startswith("Shaft speed [rpm]: 806")
    before = _caption(page)
    t0 = page.evaluate("() => performance.now()")
    drag_slider(page, 4, 400)                                   # to the top of the range
    wait_for_changes(page, ["trace", "rp"], t0)
    page.wait_for_selector("text=/exceeds the 6309's limiting speed of 8500 rpm/",
                           timeout=30_000)          # behind the point at 15000 rpm when loaded
    rpm = float(re.search(r"\[rpm\]: ([\d.]+)", slider_title(page, 4)).group(1))
    assert rpm > 8500
    page.wait_for_function("(before) => !document.body.innerText.includes(before)", arg=before,
                           timeout=10_000)
    assert page.console_errors == []


def test_a_tab_opened_later_shows_its_figure_with_data(page, server):
    _open(page, server.url)
    has_spectrum = ("() => [...Bokeh.documents[0].all_models].some(m => m.type === "
                    "'ColumnDataSource' && 'f' in m.data && 'amp' in m.data && m.data.f.length > 0)")
    assert not page.evaluate(has_spectrum)                      # built on first opening
    page.get_by_text("Spectrum", exact=True).click()
    page.wait_for_function(has_spectrum, timeout=10_000)
    assert page.console_errors == []


@pytest.mark.parametrize("width, stacked", [(1024, True), (1600, False)])
def test_narrow_window_puts_the_tabs_under_the_recurrence_plot(browser, server, width, stacked):
    """On a projector's 1024 px the tabs go under the RP instead of being squeezed beside it;
    on a wide screen they stay beside it. Neither scrolls sideways."""
    ctx = browser.new_context(viewport={"width": width, "height": 900})
    pg = ctx.new_page()
    try:
        _open(pg, server.url)
        rp = pg.locator("text=/^N = \\d+, ε = /").first.bounding_box()      # the RP caption
        tab = pg.get_by_text("Phase portrait", exact=True).first.bounding_box()
        if stacked:
            assert tab["y"] > rp["y"] + 450            # below the 500 px RP column
            assert tab["x"] < rp["x"] + 30
        else:
            assert abs(tab["y"] - (rp["y"] + rp["height"])) < 40   # the row under the caption
            assert tab["x"] > rp["x"] + 450
        overflow = pg.evaluate("""() => [document.documentElement, ...document.querySelectorAll(
            '#main, .main')].map(e => e.scrollWidth - e.clientWidth)""")
        assert max(overflow) <= 1, overflow
        # closed while the sweep still sends progress, Tornado logs a write to the closed
        # socket (its own "Task exception was never retrieved"), which the traceback check
        # of the next test would report
        _wait_sweep(pg)
    finally:
        ctx.close()
