"""Benchmark: a class opening the app at once — N real Chromium pages against one server.

For each N (default 1 5 10 20 30) a fresh server with an empty result cache is started, N pages
are opened at the same moment (one browser, one context each), and then each page moves the
RIC slider a few times, in turn. Printed per N:

* first page: from the server's start until the page shows its first point (trace data),
  median and worst over the pages; each page stamps this and the sweep's end itself, by its own
  clock, so a busy page delays no other page's reading;
* slider: mouse release → new trace data in the page, median and p95 over all moves;
* sweep finished: until the page's status line says "100 points", median and worst;
* the server's peak RSS and its CPU seconds (with ``--num-procs N``: summed over its
  processes, pages shared between them counted in each); requests that left loopback (refused);
* the browser's CPU seconds (Chromium and Playwright, on the same cores as the server) until
  the last page showed its first point, and in all.

Everything is loopback only and bounded in time (``--timeout`` per N); a page that did not get
there in time is counted as such, not waited for.

    .venv/bin/python benchmarks/classroom.py [--pages 1 5 10 20 30] [--moves 3] [--timeout 300]
                                             [--num-procs 1]

Targets (2 cores): with 20 pages against an empty cache, first page ≤ 2.5× the single-page
time, slider median ≤ 0.6 s and p95 ≤ 2 s, sweep ≤ 2× the single-page sweep, nothing outside
loopback; with 30 pages the server stays up and every page becomes usable.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "browser"))

from helpers import AppServer, MARK_MOUSEUP_JS, drag_slider, launch_chromium  # noqa: E402

LOCAL = re.compile(r"^(https?|wss?)://(localhost|127\.0\.0\.1)(:\d+)?/|^(data|blob|about):")
# Each page stamps its own events (epoch ms, read by the page's clock, as the server's start is
# by ours): a check every 100 ms in the page, so a stamp is late by at most one check after the
# page's main thread is free again. Polling the pages from here instead serialises the
# measurement: one busy page holds up the checks of all the others, and the round trips cost
# the browser CPU that the pages need (20 pages × 20 checks/s).
_STAMP_JS = """(() => {
  const stamps = window.__bench = {first: null, sweep: null};
  const check = () => {
    const B = window.Bokeh;
    if (!B || !B.documents || !B.documents.length) return;
    for (const m of B.documents[0].all_models) {
      if (stamps.first === null && m.type === 'ColumnDataSource' && m.data && 'ax' in m.data
          && m.data.ax.length > 0) stamps.first = Date.now();
      if (stamps.sweep === null && typeof m.text === 'string'
          && m.text.includes('100 points (100 succeeded)')) stamps.sweep = Date.now();
    }
    if (stamps.first !== null && stamps.sweep !== null) clearInterval(timer);
  };
  const timer = setInterval(check, 100);
})()"""
_WATCH_TRACE = """() => {
  window.__trace = [];
  const src = [...Bokeh.documents[0].all_models].find(
    m => m.type === 'ColumnDataSource' && 'ax' in m.data && 't' in m.data);
  src.change.connect(() => window.__trace.push(performance.now()));
}"""


def _proc_stats(pid: int) -> tuple[float, float]:
    """(RSS in MB, CPU seconds) of a process and its children, from /proc."""
    rss, cpu = 0.0, 0.0
    tick = os.sysconf("SC_CLK_TCK")
    pids = [pid]
    try:
        pids += [int(p) for p in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        pass
    for p in pids:
        try:
            status = Path(f"/proc/{p}/status").read_text()
            rss += int(re.search(r"VmRSS:\s+(\d+)", status).group(1)) / 1024
            fields = Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()
            cpu += (int(fields[11]) + int(fields[12])) / tick
        except (OSError, AttributeError):
            pass
    return rss, cpu


def _browser_cpu(server_pid: int) -> float:
    """CPU seconds of this process's live descendants outside the server (Playwright's driver
    and the Chromium processes): what the pages cost on the cores the server shares."""
    tick = os.sysconf("SC_CLK_TCK")
    stats = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                f = (d / "stat").read_text().rsplit(")", 1)[1].split()
                stats[int(d.name)] = (int(f[1]), (int(f[11]) + int(f[12])) / tick)
            except OSError:
                pass

    def under(pid, root):
        while pid > 1:
            if pid == root:
                return True
            pid = stats.get(pid, (0, 0))[0]
        return False
    return sum(cpu for pid, (_, cpu) in stats.items()
               if under(pid, os.getpid()) and pid != os.getpid() and not under(pid, server_pid))


def _collect(pages, event, started_epoch, deadline, times):
    """Until ``deadline``: for each page not yet in ``times``, the time its ``event`` was
    stamped in the page (seconds since the server's start)."""
    while len(times) < len(pages) and time.time() < deadline:
        for i, page in enumerate(pages):
            if i in times:
                continue
            try:
                stamp = page.evaluate(f"() => window.__bench && window.__bench.{event}")
            except Exception:  # noqa: BLE001 - a page still loading
                continue
            if stamp:
                times[i] = stamp / 1000 - started_epoch
        time.sleep(0.5)
    return times


def run(n: int, moves: int, timeout: float, browser, procs: int = 1) -> dict:
    outside: list[str] = []
    with tempfile.TemporaryDirectory() as cache:
        srv = AppServer(cache, timeout=120, serve_args=("--num-procs", str(procs))).start()
        try:
            contexts, pages = [], []
            cpu0 = _browser_cpu(srv.proc.pid)
            for _ in range(n):
                ctx = browser.new_context(viewport={"width": 1600, "height": 1000})
                ctx.route("**/*", lambda r: r.continue_() if LOCAL.match(r.request.url)
                          else (outside.append(r.request.url), r.abort()))
                ctx.add_init_script(_STAMP_JS)
                contexts.append(ctx)
                pages.append(ctx.new_page())
            for page in pages:                              # all at once: do not wait
                page.goto(srv.url, wait_until="commit", timeout=timeout * 1000)
            deadline = time.time() + timeout
            peak_rss = 0.0
            first = _collect(pages, "first", srv.started_epoch, deadline, {})
            browser_first = _browser_cpu(srv.proc.pid) - cpu0
            lat = []
            for page in pages:
                if pages.index(page) not in first:
                    continue
                page.evaluate(MARK_MOUSEUP_JS)
                page.evaluate(_WATCH_TRACE)
            for k in range(moves):
                for i, page in enumerate(pages):
                    if i not in first or time.time() > deadline:
                        continue
                    drag_slider(page, 0, 30 if k % 2 == 0 else -25)
                    up = page.evaluate("() => window.__mouseups.at(-1)")
                    try:
                        page.wait_for_function("(up) => window.__trace.some(t => t > up)",
                                               arg=up, timeout=max(1, deadline - time.time())
                                               * 1000)
                        t = page.evaluate("(up) => window.__trace.find(t => t > up)", up)
                        lat.append((t - up) / 1000)
                    except Exception:  # noqa: BLE001 - timed out: counted below
                        lat.append(float("inf"))
                    peak_rss = max(peak_rss, _proc_stats(srv.proc.pid)[0])
            sweep = _collect(pages, "sweep", srv.started_epoch, deadline, {})
            rss, cpu = _proc_stats(srv.proc.pid)
            browser_cpu = _browser_cpu(srv.proc.pid) - cpu0
            alive = srv.proc.poll() is None
            for ctx in contexts:
                ctx.close()
        finally:
            srv.stop()
    return {"n": n, "first": first, "lat": lat, "sweep": sweep, "rss": max(rss, peak_rss),
            "cpu": cpu, "outside": outside, "alive": alive, "browser_first": browser_first,
            "browser_cpu": browser_cpu}


def _q(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(q * (len(xs) - 1))))] if xs else float("nan")


def report(r: dict) -> str:
    n, first, sweep, lat = r["n"], list(r["first"].values()), list(r["sweep"].values()), r["lat"]
    med = statistics.median
    return (f"{n:3d} pages | first page {med(first) if first else float('nan'):6.1f} s median, "
            f"{max(first) if first else float('nan'):6.1f} worst ({len(first)}/{n}) | slider "
            f"{med(lat) if lat else float('nan'):5.2f} s median, {_q(lat, 0.95):5.2f} p95 | "
            f"sweep {med(sweep) if sweep else float('nan'):6.1f} s median, "
            f"{max(sweep) if sweep else float('nan'):6.1f} worst ({len(sweep)}/{n}) | "
            f"RSS {r['rss']:5.0f} MB, CPU {r['cpu']:6.1f} s | browser CPU "
            f"{r['browser_first']:6.1f} s to the last first page, {r['browser_cpu']:6.1f} s "
            f"in all | outside loopback "
            f"{len(r['outside'])} | server {'up' if r['alive'] else 'DOWN'}"
            + (f"\n      outside: {sorted(set(r['outside']))[:5]}" if r["outside"] else ""))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pages", type=int, nargs="+", default=[1, 5, 10, 20, 30])
    ap.add_argument("--moves", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per N")
    ap.add_argument("--num-procs", type=int, default=1,
                    help="server processes (bearing-app serve --num-procs)")
    args = ap.parse_args(argv)
    from playwright.sync_api import sync_playwright

    results = []
    with sync_playwright() as p:
        browser = launch_chromium(p)
        try:
            for n in args.pages:
                results.append(run(n, args.moves, args.timeout, browser, args.num_procs))
                print(report(results[-1]), flush=True)
        finally:
            browser.close()
    one = next((r for r in results if r["n"] == 1), None)
    if one and one["first"] and one["sweep"]:
        f1, s1 = one["first"][0], one["sweep"][0]
        for r in results:
            if r["n"] > 1 and r["first"] and r["sweep"]:
                print(f"{r['n']:3d} pages / 1 page: first page "
                      f"{statistics.median(r['first'].values()) / f1:.2f}×, sweep "
                      f"{statistics.median(r['sweep'].values()) / s1:.2f}×")


if __name__ == "__main__":
    main()
