"""The long-signal part of benchmarks/rqa.py (``--long``; see its docstring)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import bearing_app as ba
from bearing_app.recurrence.embedding import zscore
from bearing_app.recurrence import _parallel
from bearing_app.recurrence.measures import MEASURES, rqa

M, TAU = 5, 5
NO_NETWORK = tuple(k for k in MEASURES if k not in ("Clust", "Trans"))
HERE = Path(__file__).resolve().parent

_BIG = """
import resource, sys, time
import numpy as np
from bearing_app.recurrence.measures import rqa
x = np.load(sys.argv[1])
rqa(x[:3000], measures=["RR"])
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
t0 = time.perf_counter()
rqa(x, measures=sys.argv[2].split(","))
print(time.perf_counter() - t0, base, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
"""


def signal(n_vec: int) -> np.ndarray:
    """The bearing's X″ (z-scored), n_vec vectors' worth; past 200 000 samples tiled."""
    n = n_vec + (M - 1) * TAU
    x = np.asarray(ba.simulate(ba.ModelParams(), ba.SimConfig(n_samples=min(n, 200_000))).ax)
    return zscore(np.resize(x, n), 1)


def best_of(fn, repeat):
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def peers(python, x, eps, repeat):
    """{peer: (best seconds, values) or error text} from benchmarks/rqa_peers.py."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "x.npy")
        np.save(path, x)
        run = subprocess.run([python, str(HERE / "rqa_peers.py"), path, str(M), str(TAU),
                              repr(eps), str(repeat)], capture_output=True, text=True)
    out = {}
    for line in run.stdout.splitlines():
        d = json.loads(line)
        out[d["peer"]] = d.get("error") or (min(d["times"]), d["values"], d["version"])
    if not out:
        out["peers"] = f"did not run: {run.stderr.strip().splitlines()[-1:]}"
    return out


def _ours_and_peers(label, x, measures, repeat, python, rounds=2):
    """Interleaved rounds: ours (best of ``repeat``), then each peer; per-round ratios."""
    res = rqa(x, normalize=False, measures=measures)
    print(f"  {label}: eps = {res.eps:.6g}, RR = {rqa(x, normalize=False, measures=['RR'])['RR']:.4f}")
    for r in range(rounds):
        ours = best_of(lambda: rqa(x, normalize=False, measures=measures), repeat)
        line = f"    round {r + 1}: ours {ours * 1e3:9.2f} ms"
        if python:
            for name, got in peers(python, x, res.eps, max(1, repeat // 5)).items():
                if isinstance(got, str):
                    line += f"; {name}: {got}"
                else:
                    line += f"; {name} {got[2]} {got[0] * 1e3:.1f} ms = {got[0] / ours:.1f}x"
        print(line, flush=True)


def _big(n_vec):
    x = signal(n_vec)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "x.npy")
        np.save(path, x)
        out = subprocess.run([sys.executable, "-c", _BIG, path, ",".join(NO_NETWORK)],
                             capture_output=True, text=True, check=True).stdout.split()
    secs, base, peak = float(out[0]), int(out[1]), int(out[2])
    print(f"  N = {n_vec}, 11 measures (no network): {secs:.2f} s; peak RSS {peak / 1e9:.3f} GB "
          f"= {peak / (n_vec ** 2 / 8):.3f}·N²/8 (the process before the call: {base / 1e9:.3f} "
          f"GB)", flush=True)


def long_signals(python=None):
    print(f"RQA, long signals: bearing X'' (z-scored), m = {M}, tau = {TAU}, Euclidean, "
          f"RR = 5 %, {_parallel.get_threads()} threads; 1-min load before: "
          f"{os.getloadavg()[0]:.2f}", flush=True)
    _ours_and_peers("N = 1500, all 13", signal(1500), None, 30, python)
    times = {}
    for n_vec in (5000, 10000, 20000):
        x = signal(n_vec)
        rqa(x, normalize=False, measures=NO_NETWORK)
        times[n_vec] = best_of(lambda: rqa(x, normalize=False, measures=NO_NETWORK), 3)
        print(f"  N = {n_vec}, 11 measures (no network): {times[n_vec]:.3f} s", flush=True)
    ns = np.array(list(times))
    slope = np.polyfit(np.log(ns), np.log(list(times.values())), 1)[0]
    print(f"  fitted exponent over N = 5000–20000, no network: {slope:.2f}")
    x = signal(20000)
    t13 = best_of(lambda: rqa(x, normalize=False), 2)
    print(f"  N = 20000, all 13: {t13:.3f} s", flush=True)
    _ours_and_peers("N = 5000, all 13 (peers: their measures)", signal(5000), None, 3, python, 1)
    _big(100_000)
    print(f"  1-min load after: {os.getloadavg()[0]:.2f}")
