"""Benchmark: bearing_app.rqa (13 measures) vs pyunicorn 1.0 RecurrencePlot + RecurrenceNetwork.

The paper's settings: the bearing acceleration X″ of the default operating point,
n = 1520 samples → N = 1500 vectors, m = 5, τ = 5, Euclidean, fixed RR = 5 %, lmin = vmin = 2.

* ours — ``rqa(x)`` ("crp", all 13 measures) and ``rqa(x, convention="pyunicorn")`` (the same
  threshold rule as pyunicorn);
* pyunicorn — the measures it provides, computed from its classes: RR, DET, L, Lmax, ENTR, LAM,
  TT, Vmax, mean white vertical line (T2), white-line entropy (RTE-like), transitivity, global
  clustering. Timed two ways: a RecurrencePlot plus a RecurrenceNetwork (the two classes, as
  one would use them), and a single RecurrenceNetwork (it is a RecurrencePlot too: one distance
  matrix — pyunicorn's fastest way). Fresh objects each repeat (pyunicorn caches per object).

JIT compilation is excluded (numba's cache / a warm-up call). Also printed: the "pyunicorn"
convention's agreement with pyunicorn on this input (float32-rounded, see conventions.py),
throughput of 100 calls on 1 and 2 threads (the kernels release the GIL), and peak memory.

    .venv/bin/python benchmarks/rqa.py [--repeat 15]

``--long`` measures long signals instead (docs/rqa.md §6): all 13 at N = 1500; the 11 measures
without Clust and Trans and all 13 at N = 20 000; the time exponent fitted over
N = 5000–20 000 without the network; N = 100 000 without the network in a fresh process, with
its peak resident memory (ru_maxrss) against N²/8 bytes; and, with ``--peer-python PATH`` (an
interpreter with rqa-analysis and pyrqa), the peers on the same z-scored series at the same ε
(benchmarks/rqa_peers.py), interleaved with ours, as ratios. ``make bench-long`` sets the peers
up in ``.venv-peers`` (``scripts/bootstrap.sh peers``: a Python ≥ 3.12, Debian's PoCL) and runs

    .venv/bin/python benchmarks/rqa.py --long --peer-python .venv-peers/bin/python
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
import tracemalloc
import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import bearing_app as ba
from bearing_app.recurrence.measures import rqa

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import pyunicorn
    from pyunicorn.timeseries import RecurrenceNetwork, RecurrencePlot

M, TAU, RATE = 5, 5, 0.05
QUIET = 10


def timed(fn, repeat):
    times = []
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times), out


def pyunicorn_measures(rp, rn) -> dict:
    return {
        "RR": rp.recurrence_rate(), "DET": rp.determinism(2), "L": rp.average_diaglength(2),
        "Lmax": rp.max_diaglength(), "ENTR": rp.diag_entropy(2), "LAM": rp.laminarity(2),
        "TT": rp.trapping_time(2), "Vmax": rp.max_vertlength(),
        "T2": rp.mean_recurrence_time(), "RTE": rp.white_vert_entropy(),
        "Clust": rn.global_clustering(), "Trans": rn.transitivity(),
    }


def pyunicorn_two_objects(x):
    kw = dict(dim=M, tau=TAU, metric="euclidean", normalize=False, recurrence_rate=RATE,
              silence_level=QUIET)
    return pyunicorn_measures(RecurrencePlot(x, **kw), RecurrenceNetwork(x, **kw))


def pyunicorn_one_object(x):
    rn = RecurrenceNetwork(x, dim=M, tau=TAU, metric="euclidean", normalize=False,
                           recurrence_rate=RATE, silence_level=QUIET)
    return pyunicorn_measures(rn, rn)


def bearing_signal(n_samples: int) -> np.ndarray:
    return np.asarray(ba.simulate(ba.ModelParams(), ba.SimConfig(n_samples=n_samples)).ax)


def peak_bytes(fn) -> int:
    tracemalloc.start()
    tracemalloc.reset_peak()
    fn()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--long", action="store_true", help="the long-signal benchmark")
    ap.add_argument("--peer-python", default=None, help="interpreter with rqa-analysis, pyrqa")
    args = ap.parse_args(argv)
    if args.long:
        from rqa_long import long_signals

        long_signals(args.peer_python)
        return

    x = bearing_signal(1520)
    x32 = x.astype(np.float32).astype(np.float64)     # what pyunicorn sees (float32 input)
    rqa(x)
    rqa(x32, convention="pyunicorn")                   # warm (numba cache load)
    pyunicorn_one_object(x32)

    rep_ours = max(args.repeat, 30)
    t_crp, m_crp, res = timed(lambda: rqa(x), rep_ours)
    t_pyc, m_pyc, res_pyc = timed(lambda: rqa(x32, convention="pyunicorn"), rep_ours)
    t_two, m_two, theirs = timed(lambda: pyunicorn_two_objects(x32), args.repeat)
    t_one, m_one, _ = timed(lambda: pyunicorn_one_object(x32), args.repeat)

    print(f"RQA benchmark: N = {res.recurrence.n} (n = {len(x)}), m = {M}, tau = {TAU}, "
          f"Euclidean, RR = {RATE:.0%}, bearing X'' of ModelParams()  "
          f"[pyunicorn {pyunicorn.__version__}]")
    print(f"{'':34s}{'best':>10s}{'median':>10s}")
    rows = [("ours, crp (13 measures)", t_crp, m_crp),
            ("ours, pyunicorn convention (13)", t_pyc, m_pyc),
            ("pyunicorn RP + RN (12 measures)", t_two, m_two),
            ("pyunicorn RN only (12 measures)", t_one, m_one)]
    for label, best, med in rows:
        print(f"  {label:32s}{best * 1e3:8.2f} ms{med * 1e3:8.2f} ms")
    print(f"  speed-up (median, pyunicorn RP + RN / ours crp):       {m_two / m_crp:6.1f}x")
    print(f"  speed-up (median, pyunicorn RN only / ours crp):       {m_one / m_crp:6.1f}x")
    print(f"  speed-up (median, pyunicorn RN only / ours pyunicorn): {m_one / m_pyc:6.1f}x")

    worst = 0.0
    for key, want in theirs.items():
        got = res_pyc[key]
        if not (math.isnan(got) and want == 0.0):
            worst = max(worst, abs(got - want) / max(abs(want), 1e-300))
    same_r = np.array_equal(res_pyc.recurrence.matrix,
                            RecurrencePlot(x32, dim=M, tau=TAU, metric="euclidean",
                                           recurrence_rate=RATE, silence_level=QUIET).R > 0)
    print(f"  pyunicorn convention vs pyunicorn: identical R: {same_r}, "
          f"max relative difference of the 12 measures: {worst:.1e}")
    print("  ours (crp): " + ", ".join(f"{k}={v:.6g}" for k, v in res.items()))

    # throughput: 100 calls (a sweep's worth) on 1 and 2 threads
    signals = [x * (1.0 + 1e-3 * k) for k in range(100)]
    t1 = time.perf_counter()
    for s in signals:
        rqa(s)
    t1 = time.perf_counter() - t1
    with ThreadPoolExecutor(max_workers=2) as pool:
        t2 = time.perf_counter()
        list(pool.map(rqa, signals))
        t2 = time.perf_counter() - t2
    load = os.getloadavg()[0]
    print(f"  100 rqa calls: 1 thread {t1 * 1e3:.0f} ms, 2 threads {t2 * 1e3:.0f} ms "
          f"({t1 / t2:.2f}x on {os.cpu_count()} cores; 1-min load average {load:.2f}, this "
          f"benchmark included: the kernels run without the GIL, so the speed-up is bounded "
          f"by the cores other work leaves idle)")

    # peak memory
    print("  peak memory of one rqa call (tracemalloc: NumPy/Python allocations, including "
          "every work array the kernels get; not counted: numba-internal allocations, which "
          "are a 512-byte block buffer and, on the rare exact-histogram fallback path only, "
          "one bin of at most 2 MB):")
    for n_vec in (1500, 5000):
        xs = bearing_signal(n_vec + (M - 1) * TAU)
        rqa(xs)
        peak = peak_bytes(lambda: rqa(xs))
        words = (n_vec + 63) // 64
        bits = n_vec * words * 8
        dense = n_vec * n_vec * 8
        print(f"    N = {n_vec}: {peak / 2**20:6.2f} MiB  (one bit-set R = {bits / 2**20:.2f} "
              f"MiB; an N×N float64 distance matrix would be {dense / 2**20:.1f} MiB)")
    peak_pyu = peak_bytes(lambda: pyunicorn_one_object(x32))
    print(f"    pyunicorn RN only, N = 1500: {peak_pyu / 2**20:.1f} MiB")


if __name__ == "__main__":
    main()
