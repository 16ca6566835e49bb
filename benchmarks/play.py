"""Benchmark: the clearance player and compare mode in real Chromium, against the peer app.

1. Play: after the sweep has finished (cold trajectory cache: the sweep stores measures, not
   trajectories, so the player's prefetch simulates them), press Play at the highest speed
   (12 frames/s asked, so the page's paints set the pace) and at the default 4 frames/s, and
   count the recurrence plot's image changes in the page over ``--seconds``: frames per second,
   and per frame the time from the image's arrival to its paint (the browser's share).
2. The server's share of a frame, in this process: a cached trajectory, the RQA and the
   recurrence plot's image (density + PNG) of one point.
3. Compare mode: from the click on "Compare A/B" to both sides painted (first paint: each
   side's recurrence plot and trace on screen, the plot's current image decoded, then two
   animation frames), and from a move of A's RIC slider to A repainted (B's results are kept
   and not sent again); against the app's own RIC slider update (release → trace and RP
   painted) in the same run. The page is first left still until the section is built ahead
   (hidden; up to 20 s), then the slider is moved (with it in the page) and the switch is
   clicked; then a new page is clicked as soon as its sweep is drawn (the section not yet
   built ahead: built on the click).

The peer is ``benchmarks/peer_app.py`` (one slider, one line), measured as in
``benchmarks/app_latency.py``: its update rate is 1000 / its median slider latency.

    .venv/bin/python benchmarks/play.py [--seconds 10] [--moves 6] [--no-peer] [--no-play]

Targets: ≥ 4 frames/s playing; compare's first paint ≤ 1.5× one point's update.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "browser"))
sys.path.insert(0, str(HERE))

from app_latency import _moves, _stats, _Work  # noqa: E402
from helpers import (AppServer, checkbox, drag_slider, launch_chromium, next_paint,  # noqa: E402
                     wait_for_page, wait_for_sweep)

# every image of the recurrence plots: arrival and paint (two animation frames later), page clock
_WATCH_RP_JS = """
() => {
  window.__rp = [];
  for (const m of Bokeh.documents[0].all_models) {
    if (m.type !== "ColumnDataSource" || !("url" in m.data) || m.__watched) continue;
    m.__watched = true;
    m.change.connect(() => {
      const rec = {t: performance.now(), id: m.id, painted: null};
      window.__rp.push(rec);
      requestAnimationFrame(() => requestAnimationFrame(() => { rec.painted = performance.now(); }));
    });
  }
}
"""


def _play(page, seconds: float, fps: float) -> dict:
    page.evaluate(_WATCH_RP_JS)
    page.evaluate("() => { window.__rp = []; }")
    _set_input(page, "frames/s", fps)
    t0 = page.evaluate("() => performance.now()")
    page.get_by_role("button", name="▶ Play RIC").click()
    time.sleep(seconds)
    page.get_by_role("button", name="❚❚ Pause").click()
    time.sleep(1.0)
    recs = page.evaluate("() => window.__rp")
    recs = [r for r in recs if r["t"] > t0 and r["painted"] is not None]
    span = (recs[-1]["t"] - recs[0]["t"]) / 1e3 if len(recs) > 1 else float("nan")
    return {"frames": len(recs), "fps": (len(recs) - 1) / span if len(recs) > 1 else 0.0,
            "paint_ms": [r["painted"] - r["t"] for r in recs]}


def _set_input(page, label: str, value: float) -> None:
    """Type ``value`` into the number input labelled ``label`` (Enter commits it)."""
    box = page.locator(".bk-input-group", has_text=label).locator("input").first
    box.fill(str(value))
    box.press("Enter")
    time.sleep(0.3)


def _server_frame(n: int = 5) -> dict:
    """ms of a frame's server work at one cached point: RQA, and the RP's image."""
    from bearing_app.ui.rp_figure import RecurrenceFigure
    from bearing_app.ui.state import AppState

    s = AppState(auto_sweep=False, ric_um=30.0)
    fig = RecurrenceFigure()
    point, image = [], []
    for k in range(n):
        t0 = time.perf_counter()
        s.update_point()          # cached trajectory: the RQA and the point's bookkeeping
        t1 = time.perf_counter()
        fig.prerender(s.rp)
        t2 = time.perf_counter()
        point.append(1e3 * (t1 - t0))
        image.append(1e3 * (t2 - t1))
    return {"point_ms": statistics.median(point), "rp_image_ms": statistics.median(image)}


def _painted(page, t0: float, n: int, timeout_s: float = 30.0) -> float:
    """ms from ``t0`` (page clock) until ``n`` recurrence plots got a new image, painted."""
    page.wait_for_function(
        "([t0, n]) => { const ids = new Set((window.__rp || []).filter(r => r.t > t0 && "
        "r.painted).map(r => r.id)); return ids.size >= n; }", arg=[t0, n],
        timeout=timeout_s * 1e3)
    last = page.evaluate("(t0) => Math.max(...window.__rp.filter(r => r.t > t0 && r.painted)"
                         ".map(r => r.painted))", t0)
    return last - t0


# both compare sides painted: each side's recurrence plot and trace on screen (not hidden, not
# clipped away by an ancestor, visibility visible), the plot's current image decoded, and the
# trace holding data; the paint is the next two animation frames after that (as the slider's
# update is timed)
_BOTH_SIDES_JS = """
() => {
  const on_screen = (el) => {
    const r = el.getBoundingClientRect();
    if (r.width === 0 || r.height === 0 || getComputedStyle(el).visibility !== "visible")
      return false;
    const cx = r.left + r.width / 2, cy = r.top + r.height / 2;
    for (let e = el; e != null; e = e.parentElement || e.getRootNode().host || null) {
      const s = getComputedStyle(e);
      if (s.display === "none") return false;
      if (s.overflow !== "visible") {
        const b = e.getBoundingClientRect();
        if (cx < b.left || cx > b.right || cy < b.top || cy > b.bottom) return false;
      }
    }
    return true;
  };
  return ["a", "b"].every(side => {
    const rp = Bokeh.index.query_one(v => v.model.name === `compare-${side}-rp`);
    const tr = Bokeh.index.query_one(v => v.model.name === `compare-${side}-trace`);
    if (rp == null || tr == null || !on_screen(rp.el) || !on_screen(tr.el)) return false;
    const img = [...rp.renderer_views.values()].find(r => r.glyph && "image" in r.glyph);
    const url = img && img.model.data_source.data.url;
    const line = [...tr.renderer_views.values()].find(r => r.model.data_source &&
                                                      "ax" in r.model.data_source.data);
    return url != null && url.length > 0 && img.glyph.image[0] != null &&
           img.glyph.image[0].src === url[0] && img.glyph.image[0].complete &&
           line != null && line.model.data_source.data.ax.length > 0;
  });
}
"""


_BUILT_JS = ("() => [...Bokeh.documents[0].all_models].some(m => m.name === 'compare-b-rp') "
             "&& [...Bokeh.documents[0].all_models].filter(m => m.type === 'ColumnDataSource' "
             "&& 'url' in m.data && m.data.url.length > 0).length >= 3")


def _built_ahead(page, timeout_s: float = 20.0) -> float | None:
    """s until the compare section is in the page (hidden, with data) before any click;
    None if it did not come within ``timeout_s`` (a version that builds it on the click)."""
    t0 = time.perf_counter()
    try:
        page.wait_for_function(_BUILT_JS, timeout=timeout_s * 1e3)
    except Exception:  # noqa: BLE001 - Playwright's TimeoutError
        return None
    return time.perf_counter() - t0


def _compare(page, moves: int, work: _Work) -> tuple[float, list[float]]:
    page.evaluate("() => { window.__rp = []; }")
    work.start()
    t0 = page.evaluate("() => performance.now()")
    checkbox(page, "Compare A/B").click()
    first = _first_compare_paint(page, t0)
    work.stop()
    page.evaluate(_WATCH_RP_JS)
    updates = []
    for k in range(moves):
        page.evaluate("() => { window.__rp = []; }")
        t1 = page.evaluate("() => performance.now()")
        drag_slider(page, 4, 30 if k % 2 == 0 else -25)      # A's RIC slider
        updates.append(_painted(page, t1, 1))               # B is unchanged: not resent
        time.sleep(0.4)
    return first, updates


def _compare_cold(browser, url: str) -> tuple[float, bool]:
    """A new page whose switch is clicked as soon as its sweep (cached) is drawn, before the
    page has been still long enough to build the section ahead: (first paint ms, whether the
    section was in the page already at the click)."""
    page = browser.new_page(viewport={"width": 1600, "height": 2300})
    try:
        page.goto(url)
        wait_for_page(page)
        wait_for_sweep(page)
        there = page.evaluate(_BUILT_JS)
        t0 = page.evaluate("() => performance.now()")
        checkbox(page, "Compare A/B").click()
        return _first_compare_paint(page, t0), there
    finally:
        page.close()


def _first_compare_paint(page, t0: float) -> float:
    """ms from the click to both compare sides painted (:data:`_BOTH_SIDES_JS`, then two
    animation frames)."""
    page.wait_for_function(_BOTH_SIDES_JS, timeout=30_000)
    return next_paint(page) - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--moves", type=int, default=6)
    ap.add_argument("--no-peer", action="store_true")
    ap.add_argument("--no-play", action="store_true", help="only the slider and compare mode")
    args = ap.parse_args(argv)
    from playwright.sync_api import sync_playwright

    out = {}
    with tempfile.TemporaryDirectory() as cache, sync_playwright() as p:
        browser = launch_chromium(p)
        try:
            with AppServer(cache) as srv:
                page = browser.new_page(viewport={"width": 1600, "height": 2300})
                page.goto(srv.url)
                wait_for_page(page)
                wait_for_sweep(page)
                next_paint(page)
                out["work_built"] = work = _Work(page, srv.proc.pid)
                work.start()
                out["built_after_s"] = _built_ahead(page)   # the page left still
                next_paint(page)
                work.stop()
                out["work"] = work = _Work(page, srv.proc.pid)
                out["slider"], _ = _moves(page, args.moves, ["trace", "rp"], details=False,
                                          work=work)
                if not args.no_play:
                    out["play_max"] = _play(page, args.seconds, 12)
                    out["play_4"] = _play(page, args.seconds, 4)
                time.sleep(1.0)
                out["work_click"] = work = _Work(page, srv.proc.pid)
                out["compare_first"], out["compare_updates"] = _compare(page, args.moves, work)
                page.close()
                out["compare_cold"] = _compare_cold(browser, srv.url)
            if not args.no_peer:
                with AppServer(cache, script=HERE / "peer_app.py") as peer:
                    page = browser.new_page(viewport={"width": 1600, "height": 2300})
                    page.goto(peer.url)
                    wait_for_page(page)
                    out["peer"], _ = _moves(page, args.moves, ["trace"], details=False)
        finally:
            browser.close()
    frame = _server_frame()
    _report(out, frame, args)


def _report(out: dict, frame: dict, args) -> None:
    slider = statistics.median(out["slider"])
    for key, asked in (("play_max", "12 asked: the page's paints set the pace"),
                       ("play_4", "4 asked")):
        if key not in out:
            continue
        r = out[key]
        paint = statistics.median(r["paint_ms"]) if r["paint_ms"] else float("nan")
        print(f"play ({asked}): {r['fps']:.2f} frames/s, {r['frames']} frames in "
              f"{args.seconds:g} s; image arrival → painted median {paint:.0f} ms   (target ≥ 4)")
    print(f"server share of a frame (in process): point {frame['point_ms']:.1f} ms, "
          f"RP image {frame['rp_image_ms']:.1f} ms")
    print(f"app RIC slider release → trace + RP repainted: {_stats(out['slider'])}")
    print(f"  CPU per move, median: {out['work'].summary()}")
    built = out["built_after_s"]
    print("compare section built ahead: " + ("no (not within 20 s of the sweep's curves)"
          if built is None else f"in the page {built:.1f} s after the sweep's curves; the page's "
          f"work meanwhile: {out['work_built'].summary()}"))
    first = out["compare_first"]
    print(f"compare: click → both sides painted (first paint) {first:.0f} ms = "
          f"{first / slider:.2f}× the slider's update   (target ≤ 1.5×)")
    print(f"  CPU of the click: {out['work_click'].summary()}")
    cold, there = out["compare_cold"]
    print(f"compare, clicked at once on a new page (section {'already' if there else 'not yet'} "
          f"in the page): {cold:.0f} ms = {cold / slider:.2f}× the slider's update")
    print(f"compare: A's RIC moved → A repainted (B kept): {_stats(out['compare_updates'])}")
    if "peer" in out:
        peer = statistics.median(out["peer"])
        fps = out["play_max"]["fps"] if "play_max" in out else float("nan")
        print(f"peer (benchmarks/peer_app.py): slider {peer:.0f} ms median = "
              f"{1e3 / peer:.1f} updates/s; play at the page's pace / peer rate "
              f"{fps / (1e3 / peer):.2f}×; app slider / peer {slider / peer:.2f}×")


if __name__ == "__main__":
    main()
