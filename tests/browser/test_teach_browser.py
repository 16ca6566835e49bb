"""The teaching features in real Chromium: the player runs and stops (over RIC and over speed),
compare mode shows both sides on equal axes and colour scale and fits a 1024 px window, a lesson
sets the URL, the view and its text, projector mode enlarges the figures' fonts, those built
later included. Screenshots go to $BEARING_APP_SHOTS (default /work/shots/teach-play) when that
directory exists."""

import os
import re
import time
from pathlib import Path

import pytest

from helpers import WATCH_SOURCES_JS, checkbox, drag_slider, slider_title, wait_for_page

pytestmark = pytest.mark.browser

SHOTS = Path(os.environ.get("BEARING_APP_SHOTS", "/work/shots/teach-play"))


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
    # a frame already on its way may still land, late on a loaded machine: wait until none has
    # come for 1.5 s (a player still running at 8 frames/s never is that quiet)
    deadline, n = time.monotonic() + 20, _rp_changes(page)
    quiet_since = time.monotonic()
    while time.monotonic() - quiet_since < 1.5:
        assert time.monotonic() < deadline, "the recurrence plot kept changing after Pause"
        time.sleep(0.25)
        if _rp_changes(page) != n:
            n, quiet_since = _rp_changes(page), time.monotonic()
    ric = _ric(page)
    time.sleep(2.0)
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


_BUILT_AHEAD_JS = ("() => [...Bokeh.documents[0].all_models].filter(m => m.type === "
                   "'ColumnDataSource' && 'url' in m.data && m.data.url.length > 0).length >= 3")


def test_compare_shows_both_sides_on_equal_axes_and_colour_scale(page, server):
    _open(page, server.url)
    # left still, the page gets the section ahead, hidden: none of it shows or takes room
    below = page.get_by_text("RQA of this point")
    y0 = below.bounding_box()["y"]
    page.wait_for_function(_BUILT_AHEAD_JS, timeout=120_000)
    time.sleep(1.0)
    assert not page.get_by_text("Compare A and B").is_visible()
    assert not page.get_by_text("B · RIC 42 µm", exact=False).is_visible()
    assert below.bounding_box()["y"] == y0
    _shot(page, "compare-built-ahead-off", 1600, 1000)
    _shot(page, "compare-built-ahead-off", 1024, 768)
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


def _small_page(browser):
    """A 1024×768 page (a projector) that records its console errors."""
    ctx = browser.new_context(viewport={"width": 1024, "height": 768})
    page = ctx.new_page()
    page.console_errors = []
    page.on("console", lambda m: page.console_errors.append(m.text)
            if m.type == "error" else None)
    return ctx, page


def _speed_in_url(page):
    q = page.evaluate("() => new URLSearchParams(location.search).get('speed_rpm')")
    return None if q is None else float(q)


def test_play_over_speed_moves_the_speed_and_the_trace_and_stops(page, server):
    _open(page, server.url + "?play_axis=speed&play_step_rpm=2000&play_fps=8&play_loop=false")
    page.get_by_text("Operating conditions").click()
    _text(page, r"^Shaft speed \[rpm\]: ", 10_000)
    ric = _ric(page)
    page.evaluate(WATCH_SOURCES_JS)
    page.get_by_role("button", name="▶ Play speed").click()
    # 8061.8 rpm → 8500 (turn), 6500, 4500, 2500, 500, then it stops by itself (no loop)
    page.wait_for_function("() => new URLSearchParams(location.search).get('speed_rpm') "
                           "=== '500.0' || new URLSearchParams(location.search)"
                           ".get('speed_rpm') === '500'", timeout=90_000)
    page.get_by_role("button", name="▶ Play speed").wait_for(timeout=30_000)   # stopped
    # 5 frames; a point is published only if no newer one was asked for meanwhile
    assert page.evaluate("() => (window.__changes || []).filter(c => c.tag === 'trace')"
                         ".length") >= 3
    title = page.locator(".bk-slider-title", has_text="Shaft speed").inner_text()
    assert re.search(r"Shaft speed \[rpm\]: 500\b", title), title
    assert _ric(page) == ric                        # the clearance stayed
    n = _rp_changes(page)
    time.sleep(1.5)
    assert _rp_changes(page) == n and _speed_in_url(page) == 500.0
    _shot(page, "play-speed", 1600, 1000)
    assert page.console_errors == []


_NO_SIDEWAYS_JS = """() => [document.scrollingElement, ...document.querySelectorAll('#main, main')]
    .map(e => e.scrollWidth - e.clientWidth)"""
_BOX_JS = """(name) => { const v = Bokeh.index.query_one(v => v.model.name === name);
    const r = v.el.getBoundingClientRect(); return [r.x, r.y, r.width, r.height]; }"""


def test_compare_at_1024_does_not_scroll_sideways_and_at_1600_stands_side_by_side(browser,
                                                                                  server):
    ctx, page = _small_page(browser)
    try:
        _open(page, server.url + "?compare=true")
        _text(page, "B · RIC 42 µm", 60_000)
        time.sleep(1.0)
        assert max(page.evaluate(_NO_SIDEWAYS_JS)) <= 0
        a, b = page.evaluate(_BOX_JS, "compare-a-rp"), page.evaluate(_BOX_JS, "compare-b-rp")
        assert a[0] + a[2] <= 1024 and b[0] + b[2] <= 1024 and b[1] > a[1]   # B under A
        ranges = page.evaluate(_RANGES_JS)
        for kind in ("trace", "rp", "phase"):
            assert ranges[f"compare-a-{kind}"] == ranges[f"compare-b-{kind}"], kind
        _shot(page, "compare-fits", 1024, 768)
        page.set_viewport_size({"width": 1600, "height": 1000})
        time.sleep(1.0)
        a, b = page.evaluate(_BOX_JS, "compare-a-rp"), page.evaluate(_BOX_JS, "compare-b-rp")
        assert a[1] == b[1] and b[0] >= a[0] + a[2] and a[2:] == b[2:]     # side by side
        assert max(page.evaluate(_NO_SIDEWAYS_JS)) <= 0
        _shot(page, "compare-fits", 1600, 1000)
        # with the projector's larger fonts too
        checkbox(page, "Projector mode").click()
        page.wait_for_function("() => [...Bokeh.documents[0].all_models].some(m => m.type === "
                               "'Figure' && m.name === 'compare-b-rp' && "
                               "m.title.text_font_size === '20px')", timeout=30_000)
        page.set_viewport_size({"width": 1024, "height": 768})
        time.sleep(1.0)
        assert max(page.evaluate(_NO_SIDEWAYS_JS)) <= 0
        _shot(page, "compare-projector", 1024, 768)
        _shot(page, "compare-projector", 1600, 1000)
        assert page.console_errors == []
    finally:
        ctx.close()


_FIGURE_FONTS_JS = """(prefix) => [...Bokeh.documents[0].all_models].filter(m => m.type ===
  'Figure' && m.title && String(m.title.text).startsWith(prefix)).map(f => [f.title.text_font_size,
  [...f.left, ...f.below].filter(a => 'major_label_text_font_size' in a)
    .map(a => a.major_label_text_font_size)])"""


def test_projector_mode_reaches_cards_opened_after_the_switch(browser, server):
    ctx, page = _small_page(browser)
    try:
        _open(page, server.url)
        checkbox(page, "Projector mode").click()
        page.wait_for_function("() => location.search.includes('projector=true')",
                               timeout=10_000)
        # built after the switch: Diagnose's figures and the sampling card's controls
        page.get_by_text("Diagnose a signal").click()
        page.wait_for_function(f"() => ({_FIGURE_FONTS_JS})('Recurrence plot of its first')"
                               ".some(f => f[0] === '20px')", timeout=30_000)
        for title, ticks in page.evaluate(_FIGURE_FONTS_JS, "Recurrence plot of its first"):
            assert title == "20px" and ticks and all(t == "16px" for t in ticks)
        page.get_by_text("Sampling and RQA details").click()
        _text(page, r"^Sampling step \(time units\)", 10_000)
        assert page.get_by_text("Sampling step Δτ").count() == 0
        page.locator(".bk-tab", has_text="Spectrum").click()
        page.wait_for_function("() => [...Bokeh.documents[0].all_models].some(m => m.type === "
                               "'Figure' && m.title && String(m.title.text).includes('pectrum')"
                               " && m.title.text_font_size === '20px')", timeout=30_000)
        page.evaluate("() => Bokeh.index.query_one(v => v.model.type === 'Figure' && "
                      "String(v.model.title.text).startsWith('Recurrence plot of its first'))"
                      ".el.scrollIntoView({block: 'center'})")
        _shot(page, "projector-later", 1024, 768)
        _shot(page, "projector-later", 1600, 1000)
        # and off again: the later figures and labels go back
        checkbox(page, "Projector mode").click()
        page.wait_for_function(f"() => ({_FIGURE_FONTS_JS})('Recurrence plot of its first')"
                               ".every(f => f[0] !== '20px')", timeout=30_000)
        _text(page, r"^Sampling step Δτ", 10_000)
        assert page.console_errors == []
    finally:
        ctx.close()


UNLINK = "Unlink B: B keeps the other settings it has now"
# a figure's data, hashed whole: an image's data URL differs only far into the string
_FINGERPRINT_JS = """(name) => {
  const f = [...Bokeh.documents[0].all_models].find(m => m.name === name);
  let h = 0;
  for (const r of f.renderers) {
    const d = r.data_source && r.data_source.data;
    if (!d) continue;
    for (const k of Object.keys(d).sort()) {
      const s = k + ':' + Array.from(d[k], String).join(',');
      for (let i = 0; i < s.length; i++) h = (Math.imul(h, 31) + s.charCodeAt(i)) | 0;
    }
  }
  return h;
}"""


def test_unlinked_b_keeps_its_settings_while_a_follows_tau(page, server):
    """Unlink B, move τ: A's figures change, B's stay, and the section says where the two
    differ; linked again, B follows."""
    _open(page, server.url)
    checkbox(page, "Compare A/B").click()       # built on the click, or shown if built ahead
    _text(page, "B · RIC 42 µm", 60_000)
    page.wait_for_function("() => [...Bokeh.documents[0].all_models].filter(m => m.type === "
                           "'ColumnDataSource' && 'url' in m.data && m.data.url.length > 0)"
                           ".length >= 3", timeout=60_000)
    checkbox(page, UNLINK).click()
    time.sleep(1.0)
    before = {n: page.evaluate(_FINGERPRINT_JS, n) for n in ("compare-a-rp", "compare-b-rp",
                                                            "compare-b-trace")}
    tau0 = int(slider_title(page, 1).split(":")[1])
    drag_slider(page, 1, 40)
    note = _text(page, r"B is unlinked: .*τ \[samples\]: \d+ → " + str(tau0), 60_000)
    page.wait_for_function(f"() => ({_FINGERPRINT_JS})('compare-a-rp') !== "
                           f"{before['compare-a-rp']}", timeout=60_000)
    assert page.evaluate(_FINGERPRINT_JS, "compare-b-rp") == before["compare-b-rp"]
    assert page.evaluate(_FINGERPRINT_JS, "compare-b-trace") == before["compare-b-trace"]
    assert note.is_visible()
    _shot(page, "compare-unlinked", 1600, 1000)
    _shot(page, "compare-unlinked", 1024, 768)
    checkbox(page, UNLINK).click()                 # linked again: B takes the new τ
    page.wait_for_function(f"() => ({_FINGERPRINT_JS})('compare-b-rp') !== "
                           f"{before['compare-b-rp']}", timeout=60_000)
    _text(page, "every setting but each side's RIC and damping is shared")
    assert page.console_errors == []
