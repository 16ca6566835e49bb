"""Benchmark: "what does this measure count?" — from the click on a measure's button to the
recurrence plot repainted with its structures, in real Chromium (Playwright + Debian's
chromium), at the app's default point (N = 1500).

1. In the page: the time from releasing the mouse on a measure's button (page clock) to the
   repaint after the structures' data source changed, for DET, LAM, T1, T2, RTE, Vmax and
   Clust, each followed by a click on RR (nothing drawn: the source is emptied). The RR clicks
   are the peer: the same round trip through the server and the same repaint of the plot with
   no structures to compute or draw.
2. In this process: the server-side time to find and lay out a measure's structures
   (``MeasureStructures`` + ``draw``) against the point's own RQA (``rqa`` of the same
   series, all 13 measures), medians of 5.

    .venv/bin/python benchmarks/highlight.py [--rounds 3]

Target: ≤ 200 ms from the click to the repaint.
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

from helpers import (AppServer, MARK_MOUSEUP_JS, launch_chromium, next_paint,  # noqa: E402
                     wait_for_page, wait_for_sweep)

MEASURES = ("DET", "LAM", "T1", "T2", "RTE", "Vmax", "Clust")

_WATCH_JS = """() => {
  window.__lines = [];
  const m = [...Bokeh.documents[0].all_models].find(m => m.name === 'explain_lines');
  m.change.connect(() => window.__lines.push(performance.now()));
}"""


def _click(page, measure: str) -> float:
    """ms from the mouse-up on the button to the repaint after the structures arrived."""
    n = page.evaluate("() => window.__lines.length")
    page.locator(".explain-measures").get_by_role("button", name=measure, exact=True).click()
    t_up = page.evaluate("() => window.__mouseups[window.__mouseups.length - 1]")
    page.wait_for_function(f"() => window.__lines.length > {n}", timeout=30_000)
    return next_paint(page) - t_up


def _in_page(rounds: int) -> tuple[dict, list]:
    from playwright.sync_api import sync_playwright

    shown: dict = {m: [] for m in MEASURES}
    peer: list = []
    with tempfile.TemporaryDirectory() as cache, sync_playwright() as p:
        browser = launch_chromium(p)
        try:
            with AppServer(cache) as srv:
                page = browser.new_page(viewport={"width": 1600, "height": 1000})
                page.goto(srv.url)
                wait_for_page(page)
                wait_for_sweep(page)
                page.locator(".bk-tab", has_text="What a measure counts").click()
                page.wait_for_selector(".explain-measures", timeout=10_000)
                page.evaluate(_WATCH_JS)
                page.evaluate(MARK_MOUSEUP_JS)
                time.sleep(1.0)
                for _ in range(rounds):
                    for m in MEASURES:
                        shown[m].append(_click(page, m))
                        time.sleep(0.3)
                        peer.append(_click(page, "RR"))
                        time.sleep(0.3)
        finally:
            browser.close()
    return shown, peer


def _server_side() -> dict:
    from bearing_app.recurrence.measures import rqa
    from bearing_app.ui.explain_state import MeasureStructures
    from bearing_app.ui.state import AppState

    s = AppState(auto_sweep=False)
    settings, x = s.point.settings, s.trajectory.ax

    def median_ms(fn):
        out = []
        for _ in range(5):
            t0 = time.perf_counter()
            fn()
            out.append((time.perf_counter() - t0) * 1e3)
        return statistics.median(out)

    base = median_ms(lambda: rqa(x, settings=settings))
    return {"rqa": base, **{m: median_ms(lambda m=m: MeasureStructures(s.rp, m).draw())
                           for m in MEASURES}}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    server = _server_side()
    shown, peer = _in_page(args.rounds)
    every = [v for vs in shown.values() for v in vs]
    print(f"click → plot repainted with the structures, N = 1500, {args.rounds} rounds "
          "(target ≤ 200 ms):")
    for m, vs in shown.items():
        print(f"  {m:5s} median {statistics.median(vs):4.0f} ms   (all: "
              f"{', '.join(f'{v:.0f}' for v in vs)})   server side {server[m]:5.1f} ms")
    print(f"  all   median {statistics.median(every):4.0f} ms, max {max(every):4.0f}")
    print(f"peer: click on RR (nothing to draw, the structures cleared): median "
          f"{statistics.median(peer):4.0f} ms (all: {', '.join(f'{v:.0f}' for v in peer)})")
    print(f"highlight / peer: {statistics.median(every) / statistics.median(peer):.2f}×")
    print(f"server side: the point's RQA (rqa, 13 measures) {server['rqa']:.1f} ms; structures "
          f"/ RQA: {statistics.median(server[m] for m in MEASURES) / server['rqa']:.2f}× median")


if __name__ == "__main__":
    main()
