"""In the page: more windows per point fill in the bands of the same sweep figures and the η²
table; an impossible number of windows is a message in the page."""

from __future__ import annotations

import pytest

from helpers import ETA2_JS, wait_for_page

pytestmark = pytest.mark.browser

DONE = "100 points (100 succeeded)"
# the finite values of the window bands' lower edges, over the sweep figures' sources
BAND_VALUES_JS = """() => {
  let n = 0;
  for (const m of Bokeh.documents[0].all_models) {
    if (m.type !== 'ColumnDataSource' || !('ric' in m.data)) continue;
    for (const k of Object.keys(m.data))
      if (k.endsWith('::lo')) n += Array.from(m.data[k]).filter(Number.isFinite).length;
  }
  return n;
}"""


def test_windows_fill_in_the_bands_and_the_eta2_table(page, server):
    page.goto(server.url)
    wait_for_page(page)
    page.wait_for_selector(f"text={DONE}", timeout=180_000)
    assert page.evaluate(BAND_VALUES_JS) == 0                  # one window: no band
    assert "undefined with one window" in page.evaluate(ETA2_JS)
    # a link with three windows per point: the one-window curves (now cached) come at once,
    # the bands follow in the same figures
    page.goto(server.url + "?windows=3")
    wait_for_page(page)
    page.wait_for_selector(f"text={DONE}", timeout=60_000)
    figures = page.evaluate("() => [...Bokeh.documents[0].all_models].filter("
                            "m => m.type === 'Figure').map(m => m.id)")
    page.wait_for_function(f"() => ({BAND_VALUES_JS})() > 0", timeout=180_000)
    page.wait_for_function(f"() => ({ETA2_JS})().includes('3 windows per point')",
                           timeout=30_000)
    html = page.evaluate(ETA2_JS)
    assert html.count("<tr>") == 14 and "DET" in html
    assert html.count("eta2-ci") >= 13 and "pure window noise gives η²" in html   # uncertainty
    # the same figures, updated in place
    assert page.evaluate("() => [...Bokeh.documents[0].all_models].filter("
                         "m => m.type === 'Figure').map(m => m.id)") == figures
    legend = page.evaluate("() => [...Bokeh.documents[0].all_models].filter(m => m.type === "
                           "'LegendItem' && m.visible).map(m => m.label.value ?? m.label)")
    assert any("10–90 % of windows" in str(x) for x in legend), legend
    page.goto(server.url + "?windows=99")                     # beyond the app's 32
    wait_for_page(page)
    page.wait_for_selector("text=/Windows per point K = 99 is not allowed/", timeout=30_000)
    assert page.console_errors == []
