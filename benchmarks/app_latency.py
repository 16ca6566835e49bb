"""Benchmark: app latency in real Chromium (Playwright + Debian's chromium).

1. Time to first full page after server start: from spawning ``bearing-app serve`` (kernels
   already in numba's on-disk cache, result cache empty) until every live view of the page has
   data and has been painted; and until the clearance-sweep curves are drawn too (the sweep
   runs in the background on a cold result cache).
2. Slider latency: time from releasing the RIC slider (the mouseup event, page clock) to the
   repaint after both the acceleration trace and the recurrence plot received their new data.
   Median of 10 moves, alternating direction, after the sweep has finished (JIT warm).

    .venv/bin/python benchmarks/app_latency.py [--moves 10]

Targets (issue 5): ≤ 300 ms per move, ≤ 5 s to the first full page.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "browser"))

from helpers import (AppServer, MARK_MOUSEUP_JS, WATCH_SOURCES_JS, drag_slider,  # noqa: E402
                     launch_chromium, next_paint, wait_for_changes, wait_for_page)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--moves", type=int, default=10)
    ap.add_argument("--query", default="", help="URL query to open, e.g. '?measures=[]'")
    args = ap.parse_args(argv)
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as cache, sync_playwright() as p:
        browser = launch_chromium(p)
        srv = AppServer(cache).start()
        try:
            page = browser.new_page(viewport={"width": 1600, "height": 2300})
            page.goto(srv.url + args.query)
            wait_for_page(page)
            page.wait_for_function("() => [...Bokeh.documents[0].all_models].some(m => "
                                   "m.type === 'ColumnDataSource' && 'url' in m.data && "
                                   "m.data.url.length > 0)")
            next_paint(page)
            first_page = time.perf_counter() - srv.started_at
            page.wait_for_selector("text=/100 points/", timeout=300_000, state="attached")
            next_paint(page)
            with_sweep = time.perf_counter() - srv.started_at
            page.evaluate(WATCH_SOURCES_JS)
            page.evaluate(MARK_MOUSEUP_JS)
            time.sleep(1.0)
            lat = []
            for k in range(args.moves):
                drag_slider(page, 0, 45 if k % 2 == 0 else -40)
                t_up = page.evaluate("() => window.__mouseups[window.__mouseups.length - 1]")
                wait_for_changes(page, ["trace", "rp"], t_up)
                t_paint = next_paint(page)
                lat.append(t_paint - t_up)
                time.sleep(0.5)
        finally:
            srv.stop()
            browser.close()

    print(f"server ready (liveness) after      {srv.ready_after:6.2f} s")
    print(f"first full page after server start {first_page:6.2f} s   (target ≤ 5 s)")
    print(f"... with the sweep curves drawn    {with_sweep:6.2f} s   (cold result cache)")
    print(f"RIC slider release → repaint over {len(lat)} moves: median {statistics.median(lat):.0f} ms, "
          f"min {min(lat):.0f} ms, max {max(lat):.0f} ms   (target ≤ 300 ms)")
    print("  all moves (ms): " + ", ".join(f"{x:.0f}" for x in lat))


if __name__ == "__main__":
    main()
