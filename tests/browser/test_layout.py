"""The page's layout in real Chromium: what is on the first screen, what overlaps what, what
the hover and the zoom show. Measured on the rendered page (BokehJS views' boxes, the DOM)."""

import base64
import struct
import time

import pytest

from helpers import WATCH_SOURCES_JS, slider_handle, wait_for_changes, wait_for_page

pytestmark = pytest.mark.browser

# the box of the first figure whose name or title starts with the argument
FIG_BOX_JS = """(key) => {
  const v = Bokeh.index.query_one(v => v.model.type === 'Figure' && (v.model.name === key ||
      (v.model.title != null && String(v.model.title.text).startsWith(key))));
  if (v == null) return null;
  const r = v.el.getBoundingClientRect();
  return {x: r.x, y: r.y, width: r.width, height: r.height};
}"""

# every sweep-grid figure: its measure, its box, its frame's width, its title and whether the
# title fits the frame (measured with the title's own font)
GRID_JS = """() => {
  const out = [];
  const ctx = document.createElement('canvas').getContext('2d');
  for (const v of Bokeh.index.query(v => v.model.type === 'Figure' &&
                                        String(v.model.name).startsWith('sweep:'))) {
    const r = v.el.getBoundingClientRect();
    const t = v.model.title;
    ctx.font = `${t.text_font_style} ${t.text_font_size} ${t.text_font}`;
    out.push({measure: v.model.name.slice(6), x: r.x, y: r.y, width: r.width,
              frame: v.frame.bbox.width, title: t.text,
              title_px: ctx.measureText(t.text).width});
  }
  return out.sort((a, b) => a.y - b.y || a.x - b.x);
}"""

RP_IMAGE_JS = """() => {
  const src = [...Bokeh.documents[0].all_models].find(m => m.type === 'ColumnDataSource' &&
                                                     'url' in m.data);
  return {url: src.data.url[0], x: src.data.x[0], w: src.data.w[0]};
}"""


def _open(pg, url):
    pg.goto(url)
    wait_for_page(pg)
    pg.evaluate(WATCH_SOURCES_JS)


def _wait_sweep(pg, timeout_ms=180_000):
    pg.wait_for_selector("text=/100 points \\(100 succeeded\\)/", timeout=timeout_ms)
    pg.wait_for_function("() => Bokeh.index.query_one(v => v.model.type === 'Figure' && "
                         "String(v.model.name).startsWith('sweep:')) != null", timeout=30_000)


@pytest.fixture
def sized(browser):
    """A page of a given viewport size: ``sized(width, height)``."""
    contexts = []

    def make(width, height):
        ctx = browser.new_context(viewport={"width": width, "height": height})
        contexts.append(ctx)
        pg = ctx.new_page()
        pg.console_errors = []
        pg.on("pageerror", lambda e: pg.console_errors.append(f"pageerror: {e}"))
        return pg

    yield make
    for ctx in contexts:
        ctx.close()


def _inside(box, width, height):
    return (box is not None and box["x"] >= 0 and box["y"] >= 0
            and box["x"] + box["width"] <= width and box["y"] + box["height"] <= height)


def test_first_screen_holds_the_slider_trace_rp_and_a_sweep_figure(sized, server):
    """At 1600×1000, without scrolling: the RIC slider, the trace, the recurrence plot and the
    focus sweep figure with its marker, which follows the slider."""
    pg = sized(1600, 1000)
    _open(pg, server.url)
    _wait_sweep(pg)
    boxes = {"slider": slider_handle(pg, 0).bounding_box(),
             "trace": pg.evaluate(FIG_BOX_JS, "Vertical acceleration"),
             "rp": pg.evaluate(FIG_BOX_JS, "Recurrence plot"),
             "focus": pg.evaluate(FIG_BOX_JS, "focus")}
    for name, box in boxes.items():
        assert _inside(box, 1600, 1000), (name, box)
    scrolled = pg.evaluate("() => [document.documentElement, ...document.querySelectorAll("
                           "'#main, .main')].map(e => e.scrollTop)")
    assert max(scrolled) == 0
    # the focus figure's marker is at the slider's RIC, and moves with it
    marker = ("() => [...Bokeh.documents[0].all_models].find(m => m.type === 'Figure' && "
              "m.name === 'focus').center.find(r => r.type === 'Span').location")
    assert pg.evaluate(marker) == 15.0
    bb = boxes["slider"]
    pg.mouse.move(bb["x"] + bb["width"] / 2, bb["y"] + bb["height"] / 2)
    pg.mouse.down()
    pg.mouse.move(bb["x"] + bb["width"] / 2 + 80, bb["y"] + bb["height"] / 2, steps=4)
    pg.mouse.up()
    pg.wait_for_function(f"() => ({marker})() > 15.0", timeout=15_000)
    assert pg.console_errors == []


@pytest.mark.parametrize("width", [1600, 1024])
def test_sweep_grid_titles_fit_and_follow_the_buttons_order(sized, server, width):
    """Three columns on a wide screen, two at 1024 px, every title inside its frame; the
    figures stay in the buttons' order whatever order the measures are toggled in."""
    pg = sized(width, 1200)
    _open(pg, server.url)
    _wait_sweep(pg)
    grid = pg.evaluate(GRID_JS)
    assert [g["measure"] for g in grid] == ["DET", "L", "LAM", "TT", "Vmax", "T2", "RTE",
                                            "Clust", "Trans"]
    columns = len({round(g["x"]) for g in grid})
    assert columns == (3 if width == 1600 else 2)
    for g in grid:
        assert g["title_px"] + 5 <= g["frame"], g
    # toggle DET off and on again (it is then last in the list) and add RR: the buttons' order
    buttons = pg.locator(".bk-btn-group").filter(has_text="Trans").first
    shown = "(m) => Bokeh.index.query_one(v => v.model.name === 'sweep:' + m) != null"
    buttons.get_by_text("DET", exact=True).click()
    pg.wait_for_function(f"() => !({shown})('DET')", timeout=15_000)
    buttons.get_by_text("DET", exact=True).click()
    pg.wait_for_function(f"() => ({shown})('DET')", timeout=15_000)
    buttons.get_by_text("RR", exact=True).click()
    pg.wait_for_function(f"() => ({shown})('RR')", timeout=15_000)
    time.sleep(0.5)              # laid out
    order = [g["measure"] for g in pg.evaluate(GRID_JS)]
    assert order == ["RR", "DET", "L", "LAM", "TT", "Vmax", "T2", "RTE", "Clust", "Trans"]
    assert pg.console_errors == []


def test_hovering_a_sweep_figure_shows_one_tooltip(sized, server):
    pg = sized(1600, 1200)
    _open(pg, server.url)
    _wait_sweep(pg)
    det = pg.evaluate(GRID_JS)[0]
    # the middle of the frame, inside the CN band (hovered, a band would answer too)
    pg.evaluate("() => Bokeh.index.query_one(v => v.model.name === 'sweep:DET')"
                ".el.scrollIntoView({block: 'center'})")
    time.sleep(0.5)
    frame = pg.evaluate("""() => { const v = Bokeh.index.query_one(
        v => v.model.name === 'sweep:DET'); const r = v.el.getBoundingClientRect();
        const b = v.frame.bbox; return {x: r.x + b.left, y: r.y + b.top, w: b.width,
        h: b.height}; }""")
    assert det["measure"] == "DET"
    pg.mouse.move(frame["x"] + frame["w"] * 0.3, frame["y"] + frame["h"] * 0.5)
    pg.wait_for_selector(".bk-Tooltip", state="visible", timeout=5_000)
    time.sleep(0.3)
    tips = [t for t in pg.locator(".bk-Tooltip").all() if t.is_visible()]
    assert len(tips) == 1
    text = tips[0].evaluate("e => (e.shadowRoot ? e.shadowRoot.textContent : '') + e.textContent")
    assert "RIC" in text and "constant" in text and "stepped" in text and "???" not in text


def test_zooming_into_the_rp_draws_the_window_at_full_resolution(sized, server):
    """The overview of N = 1500 is 500 px (3×3-pair blocks); a 200-vector window comes back
    as one pair per 3×3 pixels (600 px), and the full range brings the overview back."""
    pg = sized(1600, 1000)
    _open(pg, server.url)

    def png_size():
        img = pg.evaluate(RP_IMAGE_JS)
        head = base64.b64decode(img["url"].split(",", 1)[1][:44])
        return struct.unpack(">II", head[16:24]), img["x"], img["w"]

    assert png_size() == ((500, 500), 0, 1500)
    set_ranges = """([a, b]) => { const f = [...Bokeh.documents[0].all_models].find(
        m => m.type === 'Figure' && String(m.title.text).startsWith('Recurrence plot'));
        f.x_range.setv({start: a, end: b}); f.y_range.setv({start: a, end: b}); }"""
    t0 = pg.evaluate("() => performance.now()")
    pg.evaluate(set_ranges, [600, 800])
    wait_for_changes(pg, ["rp"], t0, timeout_ms=10_000)
    assert png_size() == ((600, 600), 600, 200)
    t1 = pg.evaluate("() => performance.now()")
    pg.evaluate(set_ranges, [0, 1500])
    wait_for_changes(pg, ["rp"], t1, timeout_ms=10_000)
    assert png_size() == ((500, 500), 0, 1500)
    assert pg.console_errors == []


def test_operating_conditions_stay_inside_their_card_and_labels_apart(sized, server):
    """Sidebar 370 px: every input of the opened card inside the card, no two labels on top of
    each other."""
    pg = sized(1600, 1400)
    _open(pg, server.url)
    pg.get_by_text("Operating conditions").click()
    pg.get_by_text("inner amplitude").first.wait_for(timeout=10_000)
    time.sleep(0.5)
    card = pg.locator(".card").filter(has_text="Operating conditions").first.bounding_box()
    inputs = [b for b in (el.bounding_box() for el in
                          pg.locator(".card input, .card .noUi-target").all()) if b]
    assert len(inputs) >= 8
    for b in inputs:
        assert card["x"] <= b["x"] and b["x"] + b["width"] <= card["x"] + card["width"], b
    labels = [b for b in (el.bounding_box() for el in pg.locator(".card label").all()) if b]
    for k, a in enumerate(labels):
        for b in labels[k + 1:]:
            apart = (a["x"] + a["width"] <= b["x"] or b["x"] + b["width"] <= a["x"]
                     or a["y"] + a["height"] <= b["y"] or b["y"] + b["height"] <= a["y"])
            assert apart, (a, b)
        assert a["x"] + a["width"] <= card["x"] + card["width"], a


def test_spectrum_names_its_largest_peak(page, server):
    _open(page, server.url)
    page.get_by_text("Spectrum", exact=True).click()
    label = ("() => { const l = [...Bokeh.documents[0].all_models].find(m => m.type === "
             "'Label' && String(m.text).startsWith('largest peak')); "
             "return l && l.visible ? l.text : null; }")
    page.wait_for_function(label, timeout=10_000)
    assert ") ≈ " in page.evaluate(label) and page.evaluate(label).endswith(" kHz")
    legends = page.evaluate("() => [...Bokeh.documents[0].all_models].filter(m => m.type === "
                            "'Figure' && m.title && m.title.text.startsWith('Spectrum'))"
                            ".map(f => [f.above.filter(o => o.type === 'Legend').length, "
                            "f.center.filter(o => o.type === 'Legend').length])")
    assert legends == [[1, 0]]
