"""The Maps section in real Chromium: a link opens it on a small grid, the map, its marker and
the bifurcation diagram appear; a click on a cell moves the RIC slider, the speed and the URL;
a bad grid is said in the page."""

import os
import urllib.parse
from pathlib import Path

import pytest

from helpers import slider_title, wait_for_page

pytestmark = pytest.mark.browser

SHOTS = Path(os.environ.get("BEARING_APP_SHOTS", "/work/shots/maps-app"))
SMALL = "?map_ric_n=4&map_axis_n=3&map_open=true"

# the sources of the section: the map's image, the marker (x, y; one row), the section points
SOURCES_JS = """() => {
  const all = [...Bokeh.documents[0].all_models].filter(m => m.type === 'ColumnDataSource');
  const img = all.find(m => 'dw' in m.data), pts = all.find(m => 'section_x_um' in m.data);
  const mark = all.find(m => Object.keys(m.data).sort().join() === 'x,y' && m.data.x.length === 1);
  if (!img || !pts || !mark) return null;
  const im = img.data.image[0];
  return {shape: im.shape ? [...im.shape] : null, x0: img.data.x[0], dw: img.data.dw[0],
          y0: img.data.y[0], dh: img.data.dh[0], n_points: pts.data.section_x_um.length,
          marker: [mark.data.x[0], mark.data.y[0]]};
}"""

# data coordinates → page pixels on the regime map
TO_PAGE_JS = """([x, y]) => {
  const v = Bokeh.index.query_one(v => v.model.type === 'Figure' && v.model.name === 'regime-map');
  const r = v.canvas_view.el.getBoundingClientRect();
  return {x: r.x + v.frame.x_scale.compute(x), y: r.y + v.frame.y_scale.compute(y)};
}"""


def _query(page) -> dict:
    return dict(urllib.parse.parse_qsl(urllib.parse.urlparse(page.url).query))


def _wait_map(page, timeout_ms=120_000):
    page.wait_for_function(f"() => {{ const s = ({SOURCES_JS})(); return s && s.dw > 1 && "
                           "s.n_points > 0; }", timeout=timeout_ms)
    return page.evaluate(SOURCES_JS)


def _shot(page, name, w, h):
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.set_viewport_size({"width": w, "height": h})
    page.evaluate("() => Bokeh.index.query_one(v => v.model.name === 'regime-map')"
                  ".el.scrollIntoView({block: 'center'})")
    page.wait_for_timeout(400)
    page.screenshot(path=str(SHOTS / f"{name}-{w}x{h}.png"))


def test_a_small_map_shows_and_a_click_moves_the_app(server, page):
    page.goto(server.url + SMALL)
    wait_for_page(page)
    src = _wait_map(page)
    # 3 speeds × 4 RICs over 1–50 µm and 2000–10000 rpm; the cross at the app's point
    assert src["shape"] == [3, 4], src
    assert src["x0"] < 1 and src["x0"] + src["dw"] > 50 and src["y0"] < 2000
    assert src["marker"][0] == 15.0 and 8000 < src["marker"][1] < 8100
    assert src["n_points"] == 8 * 200            # bifurcation: 8 RICs × 200 revolutions
    page.wait_for_selector("text=/4 RIC × 3 speeds, law stepped/", timeout=10_000)
    assert page.locator("text=Bifurcation diagram").count() >= 1
    _shot(page, "maps", 1600, 1000)

    # the cell at RIC 33.67 µm, 6000 rpm: slider, speed and URL follow
    at = page.evaluate(TO_PAGE_JS, [33.67, 6000.0])
    page.mouse.click(at["x"], at["y"])
    page.wait_for_function("() => new URLSearchParams(location.search).get('ric_um') === "
                           "'33.67'", timeout=15_000)
    q = _query(page)
    assert q["speed_rpm"] == "6000" and q["map_open"] == "true", q
    assert slider_title(page, 0).startswith("RIC [µm]: 33.67")
    page.wait_for_function(f"() => {{ const s = ({SOURCES_JS})(); "
                           "return s.marker[0] === 33.67 && s.marker[1] === 6000; }",
                           timeout=15_000)
    _shot(page, "maps-clicked", 1024, 768)
    assert not page.console_errors, page.console_errors


def test_bad_map_grids_are_said(server, page):
    page.goto(server.url + "?map_ric_n=500&map_speed_lo=9000&map_speed_hi=8000&map_open=true")
    wait_for_page(page)
    page.wait_for_selector("text=/Map RIC points = 500 is not allowed: it must be an integer "
                           "from 2 to 100/", timeout=15_000)
    page.wait_for_selector("text=/Map speed from 9000 to 8000 rpm: the upper end must be "
                           "above the lower one/", timeout=15_000)
    assert "map_ric_n=500" not in page.url
    assert not page.console_errors, page.console_errors
