"""Benchmark: app latency in real Chromium (Playwright + Debian's chromium), against a peer.

1. Time to first full page after server start: from spawning ``bearing-app serve`` (kernels
   already in numba's on-disk cache, result cache empty; the browser opens the page as soon
   as ``/liveness`` answers) until every live view of the page has data and has been painted
   (BokehJS idle, the recurrence plot's image and the RQA table there, two frames later),
   read off the page's clock; and until the clearance-sweep curves are drawn too (the sweep
   runs in the background on a cold result cache).
2. Slider latency: time from releasing the RIC slider (the mouseup event, page clock) to the
   repaint after both the acceleration trace and the recurrence plot received their new data.
   Median of 10 moves, alternating direction, after the sweep has finished (JIT warm). Also
   reported: the time until the second message of an update (captions, RQA table, phase
   portrait, sweep markers) has arrived and been painted.
3. CPU per move: the page's main-thread time (Chrome's Performance metrics) and the server
   process's CPU time over each move; these hardly change with the machine's load, so they
   compare two versions of the app where the latencies are noise.

The peer, measured the same way in the same run, is ``benchmarks/peer_app.py``: the same template
with one slider and one line, i.e. what ``panel serve``, Bokeh and Chromium cost on this machine
before any bearing_app code runs. The machine is shared and its speed varies from run to run by
tens of percent; the ratios to the peer vary less.

    .venv/bin/python benchmarks/app_latency.py [--moves 10] [--no-peer] [--during-bands]

``--during-bands`` opens the page with K = 8 windows and 19 surrogates per point and moves the
slider as soon as the one-window curves are drawn, while the bands still compute in the
background: the slider path must stay as fast as without them.

Targets: ≤ 300 ms per move, ≤ 5 s to the first full page.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "browser"))

from helpers import (ETA2_JS, AppServer, MARK_MOUSEUP_JS, WATCH_SOURCES_JS, drag_slider,  # noqa: E402
                     launch_chromium, next_paint, wait_for_changes, wait_for_page,
                     wait_for_sweep)

# the RQA table is the last text of an update's second message
_RQA_TEXT_JS = ("() => [...Bokeh.documents[0].all_models].find(m => m.type === 'Div' && "
                "m.text.includes('<th title=')).text")

# Installed before the page loads: on every animation frame, test whether the page is complete
# (BokehJS idle, i.e. every view rendered, and the page's own condition); two frames later
# (painted), note the page clock. Read in the page, so no Playwright polling latency is counted.
_FIRST_PAGE_INIT = """
(() => {
  const done = (doc) => { %s };
  const poll = () => {
    const doc = window.Bokeh && Bokeh.documents && Bokeh.documents[0];
    if (doc && doc.is_idle && done(doc)) {
      requestAnimationFrame(() => requestAnimationFrame(() => {
        window.__first_page = performance.timeOrigin + performance.now(); }));
      return;
    }
    requestAnimationFrame(poll);
  };
  requestAnimationFrame(poll);
})();
"""
# the app: the recurrence plot's image and the RQA table filled in; the peer: its line's data
_APP_DONE = ("const ms = [...doc.all_models]; return ms.some(m => m.type === 'ColumnDataSource' "
             "&& 'url' in m.data && m.data.url.length > 0) && ms.some(m => m.type === 'Div' && "
             "m.text.includes('<th title=') && !m.text.includes('>—<'));")
_PEER_DONE = ("return [...doc.all_models].some(m => m.type === 'ColumnDataSource' && "
              "'ax' in m.data && m.data.ax.length > 0);")



_CURVES_DRAWN_JS = """() => [...Bokeh.documents[0].all_models].some(m =>
  m.type === 'ColumnDataSource' && 'ric' in m.data && Object.keys(m.data).some(k =>
    k !== 'ric' && !k.endsWith('::lo') && !k.endsWith('::hi')
    && Array.from(m.data[k]).some(Number.isFinite)))"""


def _first_page(page, srv, query: str, app: bool) -> float:
    """Seconds from spawning the server to the first complete, painted page (page clock)."""
    page.add_init_script(_FIRST_PAGE_INIT % (_APP_DONE if app else _PEER_DONE))
    page.goto(srv.url + query)
    wait_for_page(page)
    page.wait_for_function("() => window.__first_page !== undefined", timeout=60_000)
    return page.evaluate("() => window.__first_page") / 1e3 - srv.started_epoch


class _Work:
    """CPU time spent by the page's main thread (Chrome's ThreadTime; with the wall time of its
    script, style and layout parts) and by the server process, between two reads. Unlike the latencies these do
    not grow when other programs share the cores, so they compare two versions of the app on
    a busy machine."""

    _KEYS = ("ThreadTime", "ScriptDuration", "RecalcStyleDuration", "LayoutDuration")

    def __init__(self, page, pid: int):
        self.cdp = page.context.new_cdp_session(page)
        self.cdp.send("Performance.enable")
        self.pid = pid
        self.rows: list[tuple[float, ...]] = []

    def _read(self) -> tuple[float, ...]:
        m = {x["name"]: x["value"] for x in self.cdp.send("Performance.getMetrics")["metrics"]}
        with open(f"/proc/{self.pid}/stat") as f:
            ticks = sum(int(v) for v in f.read().rsplit(")", 1)[1].split()[11:13])
        return tuple(1e3 * m[k] for k in self._KEYS) + (1e3 * ticks / os.sysconf("SC_CLK_TCK"),)

    def start(self) -> None:
        self._t0 = self._read()

    def stop(self) -> None:
        self.rows.append(tuple(b - a for a, b in zip(self._t0, self._read())))

    def summary(self) -> str:
        med = [statistics.median(col) for col in zip(*self.rows)]
        return (f"browser main thread {med[0]:4.0f} ms (script {med[1]:.0f}, style {med[2]:.0f}, "
                f"layout {med[3]:.0f}), server CPU {med[4]:4.0f} ms")


def _moves(page, n: int, tags: list[str], details: bool,
           work: _Work | None = None) -> tuple[list[float], list[float]]:
    page.evaluate(WATCH_SOURCES_JS)
    page.evaluate(MARK_MOUSEUP_JS)
    time.sleep(1.0)
    main, full = [], []
    for k in range(n):
        if work is not None:
            work.start()
        before = page.evaluate(_RQA_TEXT_JS) if details else None
        drag_slider(page, 0, 45 if k % 2 == 0 else -40)
        t_up = page.evaluate("() => window.__mouseups[window.__mouseups.length - 1]")
        wait_for_changes(page, tags, t_up)
        main.append(next_paint(page) - t_up)
        if details:
            page.wait_for_function(f"(b) => ({_RQA_TEXT_JS})() !== b", arg=before,
                                   timeout=10_000)
            full.append(next_paint(page) - t_up)
        time.sleep(0.5)
        if work is not None:
            work.stop()
    return main, full


def _stats(xs: list[float]) -> str:
    return (f"median {statistics.median(xs):4.0f} ms, min {min(xs):4.0f}, max {max(xs):4.0f}"
            f"   (all: {', '.join(f'{x:.0f}' for x in xs)})")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--moves", type=int, default=10)
    ap.add_argument("--query", default="", help="URL query to open, e.g. '?measures=[]'")
    ap.add_argument("--no-peer", action="store_true", help="skip the peer app")
    ap.add_argument("--during-bands", action="store_true",
                    help="move while K = 8 windows with 19 surrogates per point compute "
                         "(starts as soon as the one-window curves are drawn)")
    args = ap.parse_args(argv)
    if args.during_bands:
        args.query = (args.query + "&" if args.query else "?") + "windows=8&surrogates=19"
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as cache, sync_playwright() as p:
        browser = launch_chromium(p)
        try:
            srv = AppServer(cache).start()
            try:
                page = browser.new_page(viewport={"width": 1600, "height": 2300})
                first_page = _first_page(page, srv, args.query, app=True)
                if args.during_bands:    # the one-window curves are drawn, the bands still to come
                    page.wait_for_function(_CURVES_DRAWN_JS, timeout=300_000)
                else:
                    wait_for_sweep(page)
                next_paint(page)
                with_sweep = time.perf_counter() - srv.started_at
                work = _Work(page, srv.proc.pid)
                lat, full = _moves(page, args.moves, ["trace", "rp"], details=True, work=work)
                bands_pending = "computing the windows" in page.evaluate(ETA2_JS)
                page.close()
            finally:
                srv.stop()
            if not args.no_peer:
                peer = AppServer(cache, script=HERE / "peer_app.py").start()
                try:
                    page = browser.new_page(viewport={"width": 1600, "height": 2300})
                    peer_page = _first_page(page, peer, "", app=False)
                    peer_work = _Work(page, peer.proc.pid)
                    peer_lat, _ = _moves(page, args.moves, ["trace"], details=False,
                                         work=peer_work)
                finally:
                    peer.stop()
        finally:
            browser.close()

    print(f"server ready (liveness) after      {srv.ready_after:6.2f} s")
    print(f"first full page after server start {first_page:6.2f} s   (target ≤ 5 s)")
    print(f"... with the sweep curves drawn    {with_sweep:6.2f} s   (cold result cache)")
    print(f"RIC slider release → trace + RP repainted, {len(lat)} moves: {_stats(lat)}"
          "   (target ≤ 300 ms)")
    print(f"  ... and the second message (captions, RQA table, phase, markers): {_stats(full)}")
    print(f"CPU per move, median: {work.summary()}")
    if args.during_bands:
        print("  (moved while the windows' bands computed; still computing after the last "
              f"move: {'yes' if bands_pending else 'NO: the moves outlasted them'})")
    if not args.no_peer:
        print(f"peer (benchmarks/peer_app.py): ready {peer.ready_after:.2f} s, first page "
              f"{peer_page:.2f} s, slider {statistics.median(peer_lat):.0f} ms median "
              f"(all: {', '.join(f'{x:.0f}' for x in peer_lat)})")
        print(f"peer CPU per move, median: {peer_work.summary()}")
        print(f"app / peer: first page {first_page / peer_page:.2f}×, slider "
              f"{statistics.median(lat) / statistics.median(peer_lat):.2f}×")


if __name__ == "__main__":
    main()
