"""Benchmark: the server's CPU per session, with lightweight websocket clients instead of browsers.

For each N a fresh ``bearing-app serve`` with an empty result cache is started and N Bokeh
clients (``bokeh.client``, threads of this process) open the app at once, each telling the
server its page is ready (as a browser does, which starts the session's sweep), and wait until
their document says the sweep's 100 points are done. Printed per N: the server's CPU seconds
from the first session to the last sweep finished, split into its main thread (the event loop
where every session's models are built, serialized and patched) and its other threads (the
numerics, shared between sessions by single flight), and the wall time. The difference between
two N over the sessions added is a session's own server cost, without any browser competing for
the cores.

    .venv/bin/python benchmarks/session_cpu.py [--sessions 1 20] [--timeout 300]
                                               [--py-spy out.txt]

``--py-spy FILE``: sample the server of the last N with ``py-spy`` (``pip install py-spy``,
a tool only, not imported), GIL holders only, collapsed stacks to FILE.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "browser"))

from helpers import free_port  # noqa: E402

DONE = "100 points (100 succeeded)"


def _cpu(pid: int) -> tuple[float, float]:
    """(main thread, all threads) CPU seconds of a process, from /proc."""
    tick = os.sysconf("SC_CLK_TCK")

    def stat(path):
        fields = Path(path).read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / tick

    return stat(f"/proc/{pid}/task/{pid}/stat"), stat(f"/proc/{pid}/stat")


def _serve(cache: Path, port: int) -> subprocess.Popen:
    env = {**os.environ, "BEARING_APP_CACHE_DIR": str(cache)}
    proc = subprocess.Popen([sys.executable, "-m", "bearing_app", "serve", "--port", str(port)],
                            env=env, stdout=subprocess.DEVNULL,
                            stderr=open(cache / "server.log", "w"))
    deadline = time.time() + 120
    while time.time() < deadline:
        try:
            urllib.request.urlopen(f"http://localhost:{port}/liveness", timeout=2)
            return proc
        except OSError:
            time.sleep(0.3)
    proc.kill()
    raise RuntimeError("the server did not answer within 120 s")


def _client(url: str, results: list, i: int, start: threading.Event, timeout: float):
    import panel.models  # noqa: F401  (the document's Panel model classes, to decode it)
    from bokeh.client import pull_session
    from bokeh.events import DocumentReady

    start.wait()
    t0 = time.perf_counter()
    session = pull_session(url=url)
    t_doc = time.perf_counter() - t0
    session.document.callbacks.send_event(DocumentReady())
    done = []

    def check():
        if any(DONE in (getattr(m, "text", "") or "") for m in session.document.models
               if isinstance(getattr(m, "text", None), str)):
            done.append(time.perf_counter() - t0)
            session.close()
        elif time.perf_counter() - t0 > timeout:
            session.close()

    from tornado.ioloop import PeriodicCallback
    PeriodicCallback(check, 500).start()
    session._loop_until_closed()  # bokeh.client has no public one
    results[i] = (t_doc, done[0] if done else float("nan"))


def run(n: int, timeout: float, py_spy: str | None) -> dict:
    cache = Path(tempfile.mkdtemp(prefix="bearing-session-cpu-"))
    port = free_port()
    proc = _serve(cache, port)
    spy = None
    try:
        if py_spy:
            spy = subprocess.Popen(["py-spy", "record", "--gil", "--nonblocking", "-r", "50",
                                    "--format", "raw", "-o", py_spy, "-p", str(proc.pid)],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            time.sleep(1)
        main0, all0 = _cpu(proc.pid)
        url = f"http://localhost:{port}/serve_app"
        results: list = [None] * n
        start = threading.Event()
        threads = [threading.Thread(target=_client, args=(url, results, i, start, timeout),
                                    daemon=True) for i in range(n)]
        for t in threads:
            t.start()
        t0 = time.perf_counter()
        start.set()
        for t in threads:
            t.join(timeout + 30)
        wall = time.perf_counter() - t0
        time.sleep(1.0)
        main1, all1 = _cpu(proc.pid)
    finally:
        if spy is not None:
            spy.send_signal(2)
            spy.wait(30)
        proc.terminate()
        try:
            proc.wait(30)
        except subprocess.TimeoutExpired:
            proc.kill()
        shutil.rmtree(cache, ignore_errors=True)
    docs = sorted(r[0] for r in results if r)
    dones = sorted(r[1] for r in results if r)
    return {"n": n, "main": main1 - main0, "other": (all1 - all0) - (main1 - main0),
            "wall": wall, "doc_median": docs[len(docs) // 2] if docs else float("nan"),
            "done_median": dones[len(dones) // 2] if dones else float("nan"),
            "done_count": sum(d == d for d in dones)}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sessions", type=int, nargs="+", default=[1, 20])
    p.add_argument("--timeout", type=float, default=300.0)
    p.add_argument("--py-spy", default=None)
    args = p.parse_args(argv)
    print(f"load average {os.getloadavg()[0]:.1f}")
    rows = []
    for k, n in enumerate(args.sessions):
        spy = args.py_spy if k == len(args.sessions) - 1 else None
        r = run(n, args.timeout, spy)
        rows.append(r)
        print(f"N={n:3d}: server CPU main thread {r['main']:6.1f} s, other threads "
              f"{r['other']:6.1f} s; wall {r['wall']:6.1f} s; document median "
              f"{r['doc_median']:5.2f} s; sweep done median {r['done_median']:6.1f} s "
              f"({r['done_count']}/{n}); load {os.getloadavg()[0]:.1f}", flush=True)
    if len(rows) > 1:
        a, b = rows[0], rows[-1]
        dn = b["n"] - a["n"]
        print(f"per added session: main thread {(b['main'] - a['main']) / dn:.2f} CPU-s, "
              f"other threads {(b['other'] - a['other']) / dn:.2f} CPU-s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
