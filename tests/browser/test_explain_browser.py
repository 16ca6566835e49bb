"""What a measure counts and the linked selection, in real Chromium: the structures drawn in
the page are those the kernels count for the same point, the explanation is there, and a box
dragged in the recurrence plot marks the trace (and an interval of the trace the plot).

The kernel counts are computed in the test's own process for the page's point (the app's
default point, or the URL's N): the simulation and the RQA are deterministic."""

import os
import time
from pathlib import Path

import pytest

from bearing_app.recurrence.structures import line_segments
from bearing_app.ui.state import AppState
from helpers import wait_for_page

pytestmark = pytest.mark.browser
SHOTS = Path(os.environ.get("BEARING_APP_SHOTS", "/work/shots/teach-explain"))

# a named data source or annotation of the page, as plain data
MODEL_JS = """(name) => {
  const m = [...Bokeh.documents[0].all_models].find(m => m.name === name);
  if (m == null) return null;
  if (m.type === 'ColumnDataSource') return {n: m.data.xa.length,
      heights: [...m.data.yb].map((y, k) => y - m.data.ya[k])};
  return {left: m.left, right: m.right, bottom: m.bottom, top: m.top, visible: m.visible};
}"""
# the trace's time axis as the page has it
TIMES_JS = """() => [...[...Bokeh.documents[0].all_models].find(m => m.type === 'ColumnDataSource'
    && 't' in m.data && 'ax' in m.data).data.t]"""
# screen position of data (x, y) in the figure whose title starts with key
TO_SCREEN_JS = """([key, x, y]) => {
  const v = Bokeh.index.query_one(v => v.model.type === 'Figure' && v.model.title != null &&
                                       String(v.model.title.text).startsWith(key));
  const r = v.canvas_view.el.getBoundingClientRect();
  return [r.x + v.frame.x_scale.compute(x), r.y + v.frame.y_scale.compute(y)];
}"""


SET_RANGES_JS = """([a, b]) => { const f = [...Bokeh.documents[0].all_models].find(
    m => m.type === 'Figure' && String(m.title.text).startsWith('Recurrence plot'));
    f.x_range.setv({start: a, end: b}); f.y_range.setv({start: a, end: b}); }"""


def _open(pg, url):
    pg.goto(url)
    wait_for_page(pg)
    pg.locator(".bk-tab", has_text="What a measure counts").click()
    pg.wait_for_selector(".explain-measures", timeout=10_000)


def _choose(pg, measure):
    pg.locator(".explain-measures").get_by_role("button", name=measure, exact=True).click()


def _wait_drawn(pg, name, pred="n => n > 0", timeout_ms=10_000):
    pg.wait_for_function(f"([name]) => {{ const m = [...Bokeh.documents[0].all_models].find("
                         f"m => m.name === name); return m && ({pred})(m.data.xa.length); }}",
                         arg=[name], timeout=timeout_ms)
    return pg.evaluate(MODEL_JS, name)


def _see(pg, text):
    """Wait until the page shows ``text`` (inside the Bokeh views' shadow roots too)."""
    pg.wait_for_selector(f"text={text}", timeout=10_000)


def _rp(**kw):
    return AppState(auto_sweep=False, **kw).rp


def _drag(pg, key, a, b):
    pg.evaluate("(key) => Bokeh.index.query_one(v => v.model.type === 'Figure' && "
                "v.model.title != null && String(v.model.title.text).startsWith(key))"
                ".el.scrollIntoView({block: 'center'})", key)
    time.sleep(0.3)
    (x0, y0), (x1, y1) = (pg.evaluate(TO_SCREEN_JS, [key, *a]), pg.evaluate(TO_SCREEN_JS,
                                                                           [key, *b]))
    pg.mouse.move(x0, y0)
    pg.mouse.down()
    pg.mouse.move(x1, y1, steps=6)
    pg.mouse.up()


def _shot(pg, name, scroll_to="Recurrence plot"):
    SHOTS.mkdir(parents=True, exist_ok=True)
    pg.evaluate("(key) => Bokeh.index.query_one(v => v.model.type === 'Figure' && "
                "v.model.title != null && String(v.model.title.text).startsWith(key))"
                ".el.scrollIntoView({block: 'center'})", scroll_to)
    time.sleep(0.6)
    pg.screenshot(path=str(SHOTS / name))


def test_choosing_a_measure_draws_what_the_kernels_count(browser, server):
    """N = 400: every line is drawn; their number and lengths are the kernel's."""
    rp = _rp(n_rp=400)
    pg = browser.new_page(viewport={"width": 1600, "height": 1000})
    errors = []
    pg.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    _open(pg, server.url + "?n_rp=400")
    _choose(pg, "DET")
    drawn = _wait_drawn(pg, "explain_lines")
    seg = line_segments(rp, "diagonal", 2)
    assert drawn["n"] == len(seg)
    assert sorted(round(h) for h in drawn["heights"]) == sorted(seg.length.tolist())
    _see(pg, "DET — determinism.")
    _see(pg, "DET = Σ_{l≥lmin} l·P(l) / K")
    _see(pg, f"the {len(seg):,} diagonal lines".replace(",", " "))
    # zoomed in (the plot is redrawn pair by pair): the lines crossing the window, all of them
    pg.evaluate(SET_RANGES_JS, [0, 120])
    inside = [k for k in range(len(seg)) if seg.row[k] <= 120 and seg.col[k] <= 120]
    zoomed = _wait_drawn(pg, "explain_lines", f"n => n === {len(inside)}")
    assert zoomed["n"] == len(inside) < len(seg)
    _shot(pg, "det-zoomed-n400-1600x1000.png")
    pg.evaluate(SET_RANGES_JS, [0, 400])
    _wait_drawn(pg, "explain_lines", f"n => n === {len(seg)}")
    # the longest vertical lines, emphasised
    _choose(pg, "Vmax")
    vert = line_segments(rp, "vertical", 2)
    longest = int(vert.length.max())
    marked = _wait_drawn(pg, "explain_marked",
                         f"n => n === {int((vert.length == longest).sum())}")
    assert all(round(h) == longest for h in marked["heights"])
    _see(pg, f"Vmax = {longest}")
    _shot(pg, "vmax-n400-1600x1000.png")
    _choose(pg, "none")
    _wait_drawn(pg, "explain_lines", "n => n === 0")
    assert pg.evaluate(MODEL_JS, "explain_marked")["n"] == 0
    _see(pg, "Choose a measure")
    assert errors == []
    pg.close()


def test_a_large_plot_says_how_many_it_draws(browser, server):
    """N = 1500 (the default): more vertical lines than are drawn; the caption says how many
    of how many, the second number the kernel's count."""
    rp = _rp()
    for w, h in ((1600, 1000), (1024, 768)):
        pg = browser.new_page(viewport={"width": w, "height": h})
        _open(pg, server.url)
        _choose(pg, "LAM")
        drawn = _wait_drawn(pg, "explain_lines")
        total = len(line_segments(rp, "vertical", 2))
        note = f"showing {drawn['n']:,} of {total:,} (every".replace(",", " ")
        _see(pg, note)
        _shot(pg, f"lam-{w}x{h}.png")
        _choose(pg, "DET")
        _wait_drawn(pg, "explain_lines", f"n => n !== {drawn['n']}")
        _shot(pg, f"det-{w}x{h}.png")
        pg.close()


def test_a_box_in_the_plot_marks_the_trace_and_an_interval_marks_the_plot(browser, server):
    pg = browser.new_page(viewport={"width": 1600, "height": 1000})
    _open(pg, server.url)
    pg.locator("[title^='Select a box']").click()
    _drag(pg, "Recurrence plot", (100.3, 300.3), (159.7, 379.7))
    pg.wait_for_function(f"() => ({MODEL_JS})('trace_cols').visible", timeout=10_000)
    t = pg.evaluate(TIMES_JS)
    half = (t[1] - t[0]) / 2
    cols, rows = pg.evaluate(MODEL_JS, "rp_cols"), pg.evaluate(MODEL_JS, "rp_rows")
    assert (cols["left"], cols["right"], rows["bottom"], rows["top"]) == (100, 160, 300, 380)
    span_i, span_j = pg.evaluate(MODEL_JS, "trace_cols"), pg.evaluate(MODEL_JS, "trace_rows")
    assert span_i["left"] == pytest.approx(t[100] - half) and \
        span_i["right"] == pytest.approx(t[159] + half)
    assert span_j["left"] == pytest.approx(t[300] - half) and \
        span_j["right"] == pytest.approx(t[379] + half)
    _see(pg, "Columns i 100–159")
    _shot(pg, "box-select-1600x1000.png", scroll_to="Vertical acceleration")
    # an interval of the trace: its vectors become a column band and a row band of the plot
    pg.locator("[title^='Select an interval']").click()
    _drag(pg, "Vertical acceleration", (t[600] + 0.1 * half, 0.0), (t[700] - 0.1 * half, 1.0))
    pg.wait_for_function(f"() => ({MODEL_JS})('rp_cols').left === 601", timeout=10_000)
    cols, rows = pg.evaluate(MODEL_JS, "rp_cols"), pg.evaluate(MODEL_JS, "rp_rows")
    assert (cols["left"], cols["right"]) == (rows["bottom"], rows["top"]) == (601, 700)
    _shot(pg, "trace-select-1600x1000.png")
    # clearing removes every mark
    pg.get_by_role("button", name="Clear the selection").click()
    pg.wait_for_function(f"() => !({MODEL_JS})('rp_cols').visible", timeout=10_000)
    assert not any(pg.evaluate(MODEL_JS, n)["visible"]
                   for n in ("rp_rows", "trace_cols", "trace_rows"))
    pg.close()


def test_a_link_with_a_measure_opens_with_its_structures_and_a_bad_one_is_said(browser, server):
    """The chosen measure is in the URL: a link with it shows its lines, its explanation and
    its button chosen; an unknown name is refused in the page, the link's other values kept."""
    rp = _rp(n_rp=400)
    pg = browser.new_page(viewport={"width": 1600, "height": 1000})
    errors = []
    pg.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    pg.goto(server.url + "?n_rp=400&measure=LAM")
    wait_for_page(pg)
    drawn = _wait_drawn(pg, "explain_lines", timeout_ms=30_000)
    seg = line_segments(rp, "vertical", 2)
    assert drawn["n"] == len(seg)
    _see(pg, "LAM — laminarity.")              # its tab is open, with the explanation
    active = pg.locator(".explain-measures .bk-btn.bk-active").inner_text()
    assert active == "LAM"
    _shot(pg, "link-lam-n400-1600x1000.png")
    # a click moves the URL on
    _choose(pg, "DET")
    pg.wait_for_function("() => new URLSearchParams(location.search).get('measure') === 'DET'",
                         timeout=10_000)
    # an unknown name: said, naming the control and its choices; nothing drawn; N kept
    pg.goto(server.url + "?n_rp=400&measure=LAMX&ric_um=42")
    wait_for_page(pg)
    msg = pg.locator("text=/In the link, Measure shown in the recurrence plot = 'LAMX'/")
    msg.wait_for(timeout=30_000)
    assert "is not allowed: it must be one of none, RR, DET" in msg.inner_text()
    q = pg.evaluate("() => Object.fromEntries(new URLSearchParams(location.search))")
    assert q["n_rp"] == "400" and float(q["ric_um"]) == 42.0 and q["measure"] == "none"
    assert pg.evaluate(MODEL_JS, "explain_lines")["n"] == 0
    pg.set_viewport_size({"width": 1024, "height": 768})
    time.sleep(0.5)
    pg.screenshot(path=str(SHOTS / "link-bad-measure-1024x768.png"))
    assert errors == []
    pg.close()
