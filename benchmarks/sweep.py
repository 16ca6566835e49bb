"""Benchmark: the default clearance sweep (1–50 µm × constant, stepped = 100 points).

The paper's settings: SimConfig(dt=0.01, n_samples=1520, t_transient=1000, rtol=1e-7,
atol=1e-10) and RQASettings() (m = 5, τ = 5, RR = 5 %, Euclidean, crp). JIT compilation is
excluded (``warm_up()`` first). Timed:

(a) cold: a fresh temporary cache directory, all cores (threads);
(b) the same sweep again, from the in-memory cache;
(c) from disk: a new ResultCache on the same directory (a restarted app);
(d) cold on one thread (a fresh directory) — the parallel speed-up is (d)/(a);
(e) for reference, all cores with no cache at all (the cost of writing the cache is (a) − (e)).

Cold runs are repeated ``--repeat`` times, each on its own fresh directory; best and median are
printed. Targets on a 2-core machine: ≤ 1.5 s cold, ≤ 50 ms from the cache.

    .venv/bin/python benchmarks/sweep.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

import numpy as np

from bearing_app.study.cache import ResultCache
from bearing_app.dynamics.params import SimConfig
from bearing_app.recurrence.measures import RQASettings
from bearing_app.study.sweep import COLUMNS, DEFAULT_GRID_UM, DEFAULT_LAWS, sweep
from bearing_app.warmup import warm_up

SIM = SimConfig(dt=0.01, n_samples=1520, t_transient=1000.0, rtol=1e-7, atol=1e-10)
RQA = RQASettings()
COLD_TARGET_S = 1.5
CACHE_TARGET_S = 0.050


def run(cache, workers=None):
    t0 = time.perf_counter()
    res = sweep(DEFAULT_GRID_UM, DEFAULT_LAWS, sim=SIM, rqa=RQA, cache=cache, workers=workers)
    return time.perf_counter() - t0, res


def cold(repeat, workers, tmp_root):
    """``repeat`` cold sweeps, each with a fresh cache directory; (times, last result, last cache)."""
    times, res, store = [], None, None
    for k in range(repeat):
        store = ResultCache(tempfile.mkdtemp(prefix=f"cold{workers or 'all'}-{k}-", dir=tmp_root))
        t, res = run(store, workers)
        times.append(t)
    return times, res, store


def same_table(a, b) -> bool:
    for k in COLUMNS:
        x, y = np.asarray(a.columns[k]), np.asarray(b.columns[k])
        if x.dtype.kind == "f":
            if not np.array_equal(x, y, equal_nan=True):
                return False
        elif list(x) != list(y):
            return False
    return True


def fmt(times, unit="s"):
    scale = 1e3 if unit == "ms" else 1.0
    return (f"best {min(times) * scale:8.3f} {unit}   median {statistics.median(times) * scale:8.3f} "
            f"{unit}   (n = {len(times)})")


def verdict(t, target):
    limit = f"{target * 1e3:g} ms" if target < 1 else f"{target:g} s"
    return f"target ≤ {limit}: {'met' if t <= target else 'MISSED'}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="cold runs per variant (default 3)")
    ap.add_argument("--hits", type=int, default=20, help="cache-hit runs per variant (default 20)")
    args = ap.parse_args(argv)

    cores = os.cpu_count() or 1
    print(f"sweep benchmark: {len(DEFAULT_GRID_UM)} clearances × {len(DEFAULT_LAWS)} laws = "
          f"{len(DEFAULT_GRID_UM) * len(DEFAULT_LAWS)} points, {cores} cores")
    print(f"  {SIM}")
    print(f"  {RQA}")
    t0 = time.perf_counter()
    warm_up()
    print(f"  JIT warm-up (compile or load numba's cache): {time.perf_counter() - t0:.2f} s")
    print(f"  load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")

    with tempfile.TemporaryDirectory(prefix="bearing-bench-") as tmp_root:
        # (a) cold, all cores
        t_par, res_par, store = cold(args.repeat, None, tmp_root)
        # (b) the same again: the in-memory layer of the same cache
        t_mem = [run(store)[0] for _ in range(args.hits)]
        hit_mem = run(store)[1]
        # (c) a restarted app: a new ResultCache on the same directory, so a disk read each time
        t_disk, hit_disk = [], None
        for _ in range(args.hits):
            t, hit_disk = run(ResultCache(store.directory))
            t_disk.append(t)
        # (d) cold, one thread
        t_ser, res_ser, _ = cold(args.repeat, 1, tmp_root)
        # (e) no cache at all, all cores
        t_none = [run(None)[0] for _ in range(args.repeat)]

    ok = int(np.sum(res_par.columns["success"]))
    print(f"  points that succeeded: {ok} / {len(res_par)}")
    print(f"  tables identical: parallel vs serial {same_table(res_par, res_ser)}, "
          f"memory hit {same_table(res_par, hit_mem)}, disk hit {same_table(res_par, hit_disk)}")
    print()
    rows = [
        (f"(a) cold cache, {cores} threads", fmt(t_par), verdict(min(t_par), COLD_TARGET_S)),
        ("(b) from cache, in memory", fmt(t_mem, "ms"), verdict(min(t_mem), CACHE_TARGET_S)),
        ("(c) from cache, on disk", fmt(t_disk, "ms"), verdict(min(t_disk), CACHE_TARGET_S)),
        ("    (a new ResultCache on the same directory: a restarted app)", "", ""),
        ("(d) cold cache, 1 thread", fmt(t_ser), ""),
        (f"(e) no cache, {cores} threads", fmt(t_none),
         f"writing the cache costs {(min(t_par) - min(t_none)) * 1e3:+.0f} ms of (a)"),
    ]
    for label, times, note in rows:
        print(f"{label:<30s}{times}   {note}".rstrip())
    print()
    print(f"parallel speed-up over one thread ({cores} cores): best {min(t_ser) / min(t_par):.2f}×, "
          f"median {statistics.median(t_ser) / statistics.median(t_par):.2f}×")
    print(f"per point: {min(t_ser) / len(res_ser) * 1e3:.1f} ms on one thread")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())} "
          "(the machine is shared; a load above the core count slows the cold runs)")


if __name__ == "__main__":
    main()
