"""Shared helpers for the real-Chromium tests and the latency benchmark.

* :func:`launch_chromium` — Debian's chromium through Playwright, with the flags this machine
  needs (no sandbox as root, no GPU, no background networking: the network is closed).
* :class:`AppServer` — ``bearing-app serve`` in a subprocess on a free port, with its own cache
  directory; waits until the page answers; stops the whole process group.
* JavaScript helpers that watch BokehJS data sources, so a test knows when a plot was updated.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run",
                 "--disable-quic"]


def chromium_path() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


def launch_chromium(playwright):
    path = chromium_path()
    if path is None:
        raise RuntimeError("Debian's chromium is not installed (apt-get install -y chromium); "
                           "scripts/bootstrap.sh test installs it")
    return playwright.chromium.launch(executable_path=path, args=CHROMIUM_ARGS)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class AppServer:
    """``bearing-app serve`` on a free port; ``with AppServer(cache_dir) as srv: srv.url``."""

    def __init__(self, cache_dir: str | os.PathLike, port: int | None = None,
                 timeout: float = 90.0, script: str | os.PathLike | None = None,
                 serve_args: tuple[str, ...] = ()):
        """``script``: serve that Panel script with ``panel serve`` instead of the app (the
        latency benchmark's peer); ``serve_args``: more options of ``bearing-app serve``."""
        self.script = script
        self.serve_args = tuple(serve_args)
        self.cache_dir = Path(cache_dir)
        self.port = port or free_port()
        self.timeout = timeout
        self.proc: subprocess.Popen | None = None
        self.started_at = 0.0        # perf_counter() at the spawn
        self.started_epoch = 0.0     # time.time() at the spawn (to compare with page clocks)
        self.ready_after = float("nan")
        self.log_path = self.cache_dir / f"server-{self.port}.log"

    @property
    def url(self) -> str:
        return f"http://localhost:{self.port}/"

    def start(self) -> "AppServer":
        self.cache_dir.mkdir(parents=True, exist_ok=True)
        env = {**os.environ, "BEARING_APP_CACHE_DIR": str(self.cache_dir)}
        exe = Path(sys.executable).parent / "bearing-app"
        if self.script is not None:
            cmd = [sys.executable, "-m", "panel", "serve", str(self.script), "--port",
                   str(self.port), "--liveness", "--index", Path(self.script).stem]
        else:
            cmd = ([str(exe)] if exe.exists() else [sys.executable, "-m", "bearing_app"]) + \
                ["serve", "--port", str(self.port), *self.serve_args]
        self.started_at, self.started_epoch = time.perf_counter(), time.time()
        self._log = open(self.log_path, "w")
        self.proc = subprocess.Popen(cmd, env=env,
                                     stdout=self._log, stderr=subprocess.STDOUT,
                                     start_new_session=True)
        deadline = time.time() + self.timeout
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited with {self.proc.returncode}:\n{self.log()}")
            try:
                # the liveness endpoint answers without building a session
                with urllib.request.urlopen(self.url + "liveness", timeout=5) as r:
                    if r.status == 200:
                        self.ready_after = time.perf_counter() - self.started_at
                        return self
            except OSError:
                time.sleep(0.05)   # the benchmark reads the start time off this loop
        self.stop()
        raise RuntimeError(f"server did not answer within {self.timeout} s:\n{self.log()}")

    def log(self) -> str:
        try:
            return self.log_path.read_text()
        except OSError:
            return ""

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(10)
        if getattr(self, "_log", None):
            self._log.close()

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()


# JavaScript: record the time of every change of the data sources whose columns include a key.
WATCH_SOURCES_JS = """
() => {
  window.__changes = window.__changes || [];
  const seen = window.__watched = window.__watched || new Set();
  let n = 0;
  for (const doc of Bokeh.documents) {
    for (const m of doc.all_models) {
      if (m.type !== "ColumnDataSource" || seen.has(m.id)) continue;
      seen.add(m.id);
      const cols = Object.keys(m.data);
      const tag = cols.includes("ax") && cols.includes("t") ? "trace"
                : cols.includes("url") ? "rp" : cols.includes("ric") ? "sweep" : "other";
      m.change.connect(() => window.__changes.push({t: performance.now(), tag, id: m.id}));
      n++;
    }
  }
  return n;
}
"""

MARK_MOUSEUP_JS = """
() => {
  window.__mouseups = [];
  document.addEventListener("mouseup", () => window.__mouseups.push(performance.now()), true);
}
"""


def slider_handle(page, index: int):
    """The handle of the index-th slider of the page (0: RIC, 1: τ, 2: m, 3: RR)."""
    return page.locator(".noUi-target").nth(index).locator(".noUi-handle")


def drag_slider(page, index: int, dx: float) -> None:
    """Press the slider's handle, move it by dx pixels, release it (throttled: one update)."""
    bb = slider_handle(page, index).bounding_box()
    x, y = bb["x"] + bb["width"] / 2, bb["y"] + bb["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + dx, y, steps=4)
    page.mouse.up()


def slider_title(page, index: int) -> str:
    return page.locator(".bk-slider-title").nth(index).inner_text()


def wait_for_page(page, timeout_ms: float = 60_000) -> None:
    """Wait until BokehJS has rendered the document and every figure has a canvas."""
    page.wait_for_function(
        "() => window.Bokeh && Bokeh.documents.length > 0 && "
        "[...Bokeh.documents[0].all_models].some(m => m.type === 'ColumnDataSource')",
        timeout=timeout_ms)
    page.wait_for_selector("canvas", timeout=timeout_ms)


#: The η² table's HTML as the page has it (empty before the table exists).
ETA2_JS = """() => [...Bokeh.documents[0].all_models].filter(
  m => typeof m.text === 'string' && m.text.includes('eta2-table')).map(m => m.text).join('')"""


def wait_for_sweep(page, timeout_ms: float = 300_000) -> None:
    """Wait until the default clearance sweep (100 points) has finished and its status says so."""
    page.wait_for_selector("text=/100 points/", timeout=timeout_ms, state="attached")


def wait_for_changes(page, tags, since: float, timeout_ms: float = 30_000) -> list[float]:
    """Wait until each tag in ``tags`` had a data-source change after ``since`` (page clock);
    return the time of the first such change per tag."""
    page.wait_for_function(
        "([tags, since]) => tags.every(tag => (window.__changes || []).some("
        "c => c.tag === tag && c.t > since))", arg=[list(tags), since], timeout=timeout_ms)
    return page.evaluate(
        "([tags, since]) => tags.map(tag => Math.min(...window.__changes.filter("
        "c => c.tag === tag && c.t > since).map(c => c.t)))", [list(tags), since])


def next_paint(page) -> float:
    """performance.now() after the next two animation frames (the repaint has happened)."""
    return page.evaluate("() => new Promise(r => requestAnimationFrame(() => "
                         "requestAnimationFrame(() => r(performance.now()))))")


def checkbox(page, label: str):
    """The input of the Bokeh checkbox labelled ``label`` (its label is a div, not a <label>:
    clicking the text does not toggle it)."""
    return page.locator(".bk-Checkbox").filter(
        has=page.get_by_text(label, exact=True)).locator("input")
