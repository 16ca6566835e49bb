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
