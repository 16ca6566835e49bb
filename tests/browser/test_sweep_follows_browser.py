"""In the page: the sweep curves and downloads follow every kind of control, a burst of slider
key presses ends consistent everywhere, and a page closed mid-update leaves no traceback."""

from __future__ import annotations

import json
import re
import time

import numpy as np
import pytest
from playwright.sync_api import expect as expect_page

from helpers import MARK_MOUSEUP_JS, WATCH_SOURCES_JS, drag_slider, slider_handle, slider_title, \
    wait_for_page

pytestmark = pytest.mark.browser

DONE = "100 points (100 succeeded)"
# the law lines of the sweep figures on screen (from the rendered views: a rebuilt grid's old
# models may linger in the document): their alpha says whether they are dimmed
LINE_ALPHAS_JS = """() => {
  const out = [], seen = new Set();
  const visit = (v) => {
    if (!v || seen.has(v)) return;
    seen.add(v);
    for (const rv of (v.renderer_views ? v.renderer_views.values() : [])) {
      const m = rv.model;
      if (m.type === 'GlyphRenderer' && m.glyph.type === 'Line' && 'ric' in m.data_source.data
          && !('c' in m.data_source.data))
        out.push(m.glyph.line_alpha.value ?? m.glyph.line_alpha);
    }
    for (const c of (v.child_views || [])) visit(c);
  };
  for (const v of Bokeh.index.roots) visit(v);
  return out;
}"""


def _open(page, url):
    page.goto(url)
    wait_for_page(page)
    page.evaluate(WATCH_SOURCES_JS)
    page.evaluate(MARK_MOUSEUP_JS)


def _wait_done(page, timeout_ms=180_000):
    # text= selectors pierce the shadow DOM BokehJS renders into (innerText does not)
    page.wait_for_selector(f"text={DONE}", timeout=timeout_ms)


def _sweep_json(page, tmp_path, name) -> dict:
    with page.expect_download() as dl:
        page.locator(".bk-btn", has_text="Sweep (JSON)").click()
    path = tmp_path / name
    dl.value.save_as(path)
    return json.loads(path.read_text())


def _det(doc):
    return [(r["law"], r["ric_um"], r["DET"]) for r in doc["rows"]]


# every 25 ms: does the status line say "recomputing for <what>", and the lines' alphas
SAMPLE_JS = """(what) => {
  window._samples = [];
  const status = () => [...Bokeh.documents[0].all_models].some(
    m => typeof m.text === 'string' && m.text.includes('recomputing for')
         && m.text.includes(what));
  window._sampler = setInterval(() => window._samples.push(
    {recomputing: status(), alphas: (%s)()}), 25);
}""" % LINE_ALPHAS_JS


def _change_and_check(page, tmp_path, change, expect_status, check_meta):
    """Apply ``change``; while the status says "recomputing for …" the curves are dimmed
    (sampled in the page, so a fast sweep cannot slip past); when the sweep is done, the curves
    are bright again and the download carries the new inputs and values."""
    before = _sweep_json(page, tmp_path, "before.json")
    page.evaluate(SAMPLE_JS, expect_status)
    change()
    page.wait_for_function("() => window._samples.some(s => s.recomputing)", timeout=10_000)
    _wait_done(page)
    try:
        page.wait_for_function(f"() => ({LINE_ALPHAS_JS})().every(a => a === 1)",
                               timeout=5_000)
    except Exception:
        raise AssertionError(f"still dimmed after the sweep: {page.evaluate(LINE_ALPHAS_JS)}")
    samples = page.evaluate("() => { clearInterval(window._sampler); return window._samples; }")
    during = [s["alphas"] for s in samples if s["recomputing"]]
    assert during and all(a and all(abs(x - 0.25) < 1e-9 for x in a) for a in during), during
    after = _sweep_json(page, tmp_path, "after.json")
    check_meta(before["meta"], after["meta"])
    assert _det(after) != _det(before)


def test_curves_follow_a_slider_a_select_a_number_input_and_a_preset(page, server, tmp_path):
    _open(page, server.url)
    _wait_done(page)

    def slider():
        drag_slider(page, 1, 40)                          # τ
    _change_and_check(page, tmp_path, slider, "Delay τ = ",
                      lambda b, a: a["rqa"]["tau"] == int(slider_title(page, 1).split(":")[1])
                      != b["rqa"]["tau"] or pytest.fail(f"{b['rqa']} → {a['rqa']}"))

    def select():
        page.locator("select").filter(has_text="linear").first.select_option("linear")
    _change_and_check(page, tmp_path, select, "Variable law = linear",
                      lambda b, a: [law["name"] for law in a["laws"]] == ["constant", "linear"]
                      or pytest.fail(str(a["laws"])))

    def number():
        box = page.locator(".bk-input-group", has_text="Constant c̃").locator("input")
        box.fill("0.02")
        box.press("Enter")
    _change_and_check(page, tmp_path, number, "Constant c̃ = 0.02",
                      lambda b, a: a["laws"][0]["value"] == 0.02 != b["laws"][0]["value"]
                      or pytest.fail(str(a["laws"])))

    def preset():
        page.locator(".bk-btn", has_text="Paper settings").click()
    _change_and_check(page, tmp_path, preset, "Sampling step Δτ = 0.01",
                      lambda b, a: a["sim"]["dt"] == 0.01 != b["sim"]["dt"]
                      or pytest.fail(str(a["sim"])))
    assert page.console_errors == []


def test_a_burst_of_key_presses_ends_with_one_ric_everywhere(page, server):
    from bearing_app.dynamics.units import scales
    from bearing_app.ui.state import AppState

    _open(page, server.url)
    slider_handle(page, 0).focus()
    for _ in range(10):
        page.keyboard.press("ArrowRight")
        time.sleep(0.05)
    time.sleep(2.0)                                       # let the last point arrive
    _wait_done(page)             # the sweep's figures and their markers exist from then on
    ric = float(re.search(r"RIC \[µm\]: ([\d.]+)", slider_title(page, 0)).group(1))
    assert ric == 20.0                                    # 15 + 10 × 0.5
    caption = page.locator("text=/RIC .* µm \\(/").first
    expect_page(caption).to_contain_text(f"RIC {ric:g} µm", timeout=10_000)   # a loaded machine
    page.wait_for_function("(r) => new URLSearchParams(location.search).get('ric_um') == r",
                           arg=f"{ric:g}", timeout=5_000)
    shown = page.evaluate("() => Array.from([...Bokeh.documents[0].all_models].find(m => "
                          "m.type === 'ColumnDataSource' && 'ax' in m.data && 't' in m.data)"
                          ".data.ax)")
    expect = (np.asarray(AppState(auto_sweep=False, ric_um=ric).trajectory.ax)
              * scales().a0).astype(np.float32)
    np.testing.assert_array_equal(np.asarray(shown, dtype=np.float32), expect)
    spans = page.evaluate("() => [...Bokeh.documents[0].all_models].filter(m => m.type === "
                          "'Span' && m.line_dash && m.line_dash.length).map(m => m.location)")
    assert spans and all(s == ric for s in spans if s is not None), spans
    assert page.console_errors == []


def test_a_page_closed_mid_update_leaves_no_traceback(browser, server):
    start = len(server.log())
    for _ in range(3):
        ctx = browser.new_context(viewport={"width": 1400, "height": 1000})
        pg = ctx.new_page()
        _open(pg, server.url)
        drag_slider(pg, 1, 30)           # a sweep input: a sweep starts after the debounce
        drag_slider(pg, 0, 50)           # and a point update is on its way
        ctx.close()                      # gone mid-update
    time.sleep(3.0)                      # the deferred updates and the sweep would follow now
    log = server.log()[start:]
    for bad in ("Traceback", "WebSocketClosedError", "Task exception was never retrieved",
                "StreamClosedError"):
        assert bad not in log, log[-3000:]
