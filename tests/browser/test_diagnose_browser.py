"""In the page: the "Diagnose a signal" section. Opened, it takes an uploaded CSV and shows its
posterior and class probabilities; a file that is not a signal is a message in the page; the
mystery bearing's answer is hidden until "Reveal"; a file over the upload limit, of any size, is
refused in the page with its size and the limit, nothing leaves loopback and the page stays
connected. Screenshots of the opened section go to
$BEARING_APP_SHOTS (if set) at 1600×1000 and 1024×768."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pytest

import bearing_app as ba
from helpers import WATCH_SOURCES_JS, drag_slider, wait_for_changes, wait_for_page

pytestmark = pytest.mark.browser

POSTERIOR_JS = """() => [...Bokeh.documents[0].all_models].filter(
  m => m.type === 'ColumnDataSource' && 'p' in m.data && 'r' in m.data)
  .map(m => Array.from(m.data.p).reduce((a, b) => a + b, 0))"""


def _shots(page, name):
    out = os.environ.get("BEARING_APP_SHOTS")
    if not out:
        return
    Path(out).mkdir(parents=True, exist_ok=True)
    for w, h in ((1600, 1000), (1024, 768)):
        page.set_viewport_size({"width": w, "height": h})
        page.get_by_text("Diagnose a signal").evaluate("e => e.scrollIntoView({block: 'start'})")
        page.mouse.wheel(0, 150)
        page.wait_for_timeout(300)
        page.screenshot(path=str(Path(out) / f"{name}-{w}x{h}.png"))
        page.mouse.move(w * 0.7, h * 0.6)            # over the main area, which scrolls
        page.mouse.wheel(0, h - 200)                 # the curve and the trend below
        page.wait_for_timeout(300)
        page.screenshot(path=str(Path(out) / f"{name}-{w}x{h}-lower.png"))
    page.set_viewport_size({"width": 1600, "height": 2300})


def test_upload_bad_file_and_mystery(page, server, tmp_path):
    m = ba.mystery_signal(11, ric_um=18.0, law="stepped", speed_rpm=8060.0, load_n=118.0,
                          noise=0.02)
    csv = tmp_path / "record.csv"
    t = np.arange(m.signal.size) / m.fs_hz
    np.savetxt(csv, np.column_stack([t, m.signal]), delimiter=",", header="t_s,ax",
               comments="", fmt="%.9g")
    bad = tmp_path / "notes.csv"
    bad.write_text("name,comment\nbob,hi\n")

    page.goto(server.url)
    wait_for_page(page)
    assert page.locator("input[type=file]").count() == 0        # closed: nothing built
    page.get_by_text("Diagnose a signal").click()
    page.wait_for_selector("input[type=file]", state="attached", timeout=30_000)
    page.set_input_files("input[type=file]", str(csv))
    page.wait_for_selector("text=Class probabilities", timeout=180_000)
    sums = page.evaluate(POSTERIOR_JS)
    assert sums and abs(max(sums) - 1.0) < 1e-6
    assert page.locator("text=/resembles the simulated bearing at RIC/").count() >= 1
    for name in ("C2", "CN", "C3", "C4"):
        assert page.locator(f"td:has-text('{name}')").count() >= 1
    _shots(page, "diagnose-upload")

    page.set_input_files("input[type=file]", str(bad))
    page.wait_for_selector("text=/notes.csv' has no numeric column/", timeout=30_000)

    assert not page.get_by_role("button", name="Reveal").is_visible()
    page.get_by_role("button", name="Mystery bearing").click()
    page.get_by_role("button", name="Reveal").wait_for(state="visible", timeout=30_000)
    speed = ba.mystery_signal(1).speed_rpm          # given with the record, like a tachometer
    page.wait_for_selector(f"text=/7 windows of 137 ms, {speed:g} rpm/", timeout=180_000)
    assert page.locator("text=/The answer: RIC/").count() == 0   # sealed
    page.get_by_role("button", name="Reveal").click()
    page.wait_for_selector("text=/The answer: RIC \\d/", timeout=30_000)
    _shots(page, "diagnose-mystery")
    # on a projector's 1024 px the opened section, its summary included, fits the main area
    page.set_viewport_size({"width": 1024, "height": 768})
    page.wait_for_timeout(500)
    overflow = page.evaluate("""() => [document.documentElement, ...document.querySelectorAll(
        '#main, .main')].map(e => e.scrollWidth - e.clientWidth)""")
    assert max(overflow) <= 0, overflow
    assert page.console_errors == []


LOCAL = re.compile(r"^(https?|wss?)://(localhost|127\.0\.0\.1)(:\d+)?/|^(data|blob|about):")


def test_a_file_over_the_limit_is_said_whatever_its_size(browser, server, tmp_path):
    """99 MB is taken; 105 MB (within the server's websocket limit, 150 MiB, as base64) and
    180 MB (over it: sent, it would end the page's connection) are each said with their size and
    the limit, and a later slider move still repaints the trace and the RP."""
    ctx = browser.new_context(viewport={"width": 1600, "height": 2300})
    outside, errors = [], []
    ctx.route("**/*", lambda r: r.continue_() if LOCAL.match(r.request.url)
              else (outside.append(r.request.url), r.abort()))
    page = ctx.new_page()
    page.on("websocket", lambda ws: None if LOCAL.match(ws.url) else outside.append(ws.url))
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    closed = []
    page.on("websocket", lambda ws: ws.on("close", lambda *a: closed.append(ws.url)))
    page.goto(server.url)
    wait_for_page(page)
    page.evaluate(WATCH_SOURCES_JS)
    page.get_by_text("Diagnose a signal").click()
    page.wait_for_selector("input[type=file]", state="attached", timeout=30_000)
    # 99 MB: taken, sent in one message of 132 MB, and read (it is no array)
    path = tmp_path / "long-99.npy"
    with open(path, "wb") as f:               # sparse: no disk used, the size is what counts
        f.truncate(99_000_000)
    page.set_input_files("input[type=file]", str(path))
    page.wait_for_selector("text='long-99.npy' is not a readable .npy array", timeout=60_000)
    for mb in (105, 180):
        path = tmp_path / f"long-{mb}.npy"
        with open(path, "wb") as f:
            f.truncate(mb * 1_000_000)
        page.set_input_files("input[type=file]", str(path))
        page.wait_for_selector(f"text=long-{mb}.npy is {mb} MB; the app takes files of at "
                               "most 100 MB", timeout=30_000)
    _shots(page, "diagnose-too-big")
    t0 = page.evaluate("() => performance.now()")
    drag_slider(page, 0, 60)
    wait_for_changes(page, ["trace", "rp"], t0)
    ctx.close()
    assert closed == [] and outside == [] and errors == [], (closed, outside, errors)
