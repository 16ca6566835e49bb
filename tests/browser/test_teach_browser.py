"""The teaching features in real Chromium: the player runs and stops, compare mode shows both
sides on equal axes and colour scale, a lesson sets the URL, the view and its text, projector
mode enlarges the figures' fonts. Screenshots go to /work/shots/teach-play when it exists."""

import re
import time
from pathlib import Path

import pytest

from helpers import WATCH_SOURCES_JS, checkbox, slider_title, wait_for_page

pytestmark = pytest.mark.browser

SHOTS = Path("/work/shots/teach-play")


def _open(page, url):
    page.goto(url)
    wait_for_page(page)
    _text(page, r"RIC [\d.]+ µm \(", 60_000)


def _text(page, pattern: str, timeout_ms: float = 30_000):
    """The first element whose text matches ``pattern`` (a regex), once it is visible."""
    loc = page.locator(f"text=/{pattern}/").first
    loc.wait_for(timeout=timeout_ms)
    return loc


def _shot(page, name, width, height):
    if SHOTS.is_dir():
        page.set_viewport_size({"width": width, "height": height})
        time.sleep(1.0)
        page.screenshot(path=str(SHOTS / f"{name}-{width}x{height}.png"))


def _ric(page) -> float:
    return float(re.search(r"RIC \[µm\]: ([\d.]+)", slider_title(page, 0)).group(1))


def _rp_changes(page) -> int:
    return page.evaluate("() => (window.__changes || []).filter(c => c.tag === 'rp').length")


def test_play_advances_the_point_and_pause_stops_it(page, server):
    _open(page, server.url + "?play_fps=8")
    page.evaluate(WATCH_SOURCES_JS)
    start = _ric(page)
    page.get_by_role("button", name="▶ Play RIC").click()
    page.wait_for_function("() => (window.__changes || []).filter(c => c.tag === 'rp')"
                           ".length >= 6", timeout=60_000)
    page.wait_for_function("() => (window.__changes || []).filter(c => c.tag === 'trace')"
                           ".length >= 6", timeout=10_000)
    playing_ric = _ric(page)
    assert playing_ric >= start + 5            # 1 µm per frame, 6 frames or more
    shown = float(re.search(r"RIC ([\d.]+) µm", _text(page, r"^RIC [\d.]+ µm \(").inner_text())
                  .group(1))
    assert shown > start + 4                   # the caption follows
    page.get_by_role("button", name="❚❚ Pause").click()
    time.sleep(1.0)                            # a frame on its way may still land
    n, ric = _rp_changes(page), _ric(page)
    time.sleep(1.5)
    assert _rp_changes(page) == n and _ric(page) == ric
    assert "play_fps=8" in page.evaluate("() => location.search")
    assert page.console_errors == []


_RANGES_JS = """
() => {
  const figs = {};
  for (const m of Bokeh.documents[0].all_models)
    if (m.name && m.name.startsWith('compare-') && m.x_range) figs[m.name] = m;
  const out = {};
  for (const [name, f] of Object.entries(figs))
    out[name] = [f.x_range.start, f.x_range.end, f.y_range.start, f.y_range.end];
  return out;
}
"""

_MAPPERS_JS = """
() => [...Bokeh.documents[0].all_models].filter(m => m.type === 'ColorBar').map(
  b => [b.color_mapper.id, b.color_mapper.low, b.color_mapper.high,
        b.color_mapper.palette.length, b.color_mapper.palette[0], b.color_mapper.palette[255]])
"""


def test_compare_shows_both_sides_on_equal_axes_and_colour_scale(page, server):
    _open(page, server.url)
    checkbox(page, "Compare A/B").click()
    page.wait_for_function("() => [...Bokeh.documents[0].all_models].filter(m => m.type === "
                           "'ColumnDataSource' && 'url' in m.data && m.data.url.length > 0)"
                           ".length >= 3", timeout=60_000)
    _text(page, "B · RIC 42 µm")
    _text(page, "A · RIC 15 µm")
    assert "compare=true" in page.evaluate("() => location.search")
    time.sleep(1.0)                 # the data ranges follow the data on the next render
    ranges = page.evaluate(_RANGES_JS)
    for kind in ("trace", "rp", "phase"):
        a, b = ranges[f"compare-a-{kind}"], ranges[f"compare-b-{kind}"]
        assert a == b and all(v is not None for v in a), (kind, a, b)
    # the trace's y range holds both sides' data: B's impacts reach far below A's motion
    assert ranges["compare-a-trace"][2] < -30
    mappers = page.evaluate(_MAPPERS_JS)
    assert len(mappers) == 2 and mappers[0] == mappers[1] and mappers[0][1:3] == [0, 1]
    table = page.locator("table.compare-rqa").inner_text()
    assert "B − A" in table and "DET" in table
    _shot(page, "compare", 1600, 1000)
    _shot(page, "compare", 1024, 768)
    assert page.console_errors == []


def test_a_lesson_sets_the_url_the_view_and_shows_its_text(page, server):
    _open(page, server.url)
    page.locator("select").first.select_option(label="Impacts and contact loss: 42 µm")
    page.wait_for_function("() => location.search.includes('lesson=impacts-42')",
                           timeout=30_000)
    _text(page, r"^RIC 42 µm \(")
    assert "ric_um=42" in page.evaluate("() => location.search")
    assert page.get_by_text("Lesson: Impacts and contact loss: 42 µm.").is_visible()
    assert _text(page, "the shaft loses contact with all balls").is_visible()
    _shot(page, "lesson", 1600, 1000)
    # Next: the following lesson, compare mode on, both sides at 15 µm
    page.get_by_role("button", name="Next ▸").click()
    page.wait_for_function("() => location.search.includes('lesson=damping-laws') && "
                           "location.search.includes('compare=true')", timeout=30_000)
    _text(page, "B · RIC 15 µm", 60_000)
    _shot(page, "lesson-compare", 1024, 768)
    # the link alone gives the same view and text
    url = page.url
    page.goto("about:blank")
    _open(page, url)
    assert page.get_by_text("Lesson: Constant vs variable damping.", exact=False).is_visible()
    assert page.console_errors == []


_FONTS_JS = """
() => [...Bokeh.documents[0].all_models].filter(m => m.type === 'Figure').map(f => [
  f.title ? f.title.text_font_size : null,
  [...f.left, ...f.below].filter(a => 'major_label_text_font_size' in a)
    .map(a => a.major_label_text_font_size)])
"""


def test_projector_mode_has_large_titles_and_ticks(browser, server):
    ctx = browser.new_context(viewport={"width": 1024, "height": 768})
    page = ctx.new_page()
    try:
        _open(page, server.url + "?projector=true")
        page.wait_for_function("() => [...Bokeh.documents[0].all_models].some(m => "
                               "m.type === 'Title' && m.text_font_size === '20px')",
                               timeout=30_000)
        # and the figures that come later: the sweep's focus figure beside the trace
        page.wait_for_function("() => [...Bokeh.documents[0].all_models].some(m => "
                               "m.type === 'Figure' && m.name === 'focus' && "
                               "m.title.text_font_size === '20px')", timeout=180_000)
        fonts = page.evaluate(_FONTS_JS)
        assert len(fonts) >= 4
        for title, ticks in fonts:
            assert int(title.rstrip("px")) >= 16 and ticks
            assert all(int(t.rstrip("px")) >= 16 for t in ticks)
        assert "vertical acceleration (m/s²)" in page.evaluate(
            "() => [...Bokeh.documents[0].all_models].filter(m => m.axis_label)"
            ".map(m => m.axis_label).join('|')")
        time.sleep(1.0)
        _shot(page, "projector", 1024, 768)
        _shot(page, "projector", 1600, 1000)
    finally:
        ctx.close()
