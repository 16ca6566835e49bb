"""Benchmark: the sweep with K windows per point, and iAAFT surrogates.

The app's default preset (Δτ = 0.2, n = 1520 samples per window, τ_transient = 1000, the default
tolerances, m = τ = 5, RR = 5 %), 50 clearances × 2 laws = 100 points, all cores, JIT warmed.

(a) K = 1 cold (fresh cache directory) — the peer;
(b) K = 8 cold, no surrogates — target ≤ 4 s on 2 cores; its ratio to (a), against the ideal
    split: the simulation part grows like (τ_tr + 8·n·Δτ)/(τ_tr + n·Δτ) ≈ 2.6×, the RQA part 8×
    (both parts are timed on their own, serially, at the 42 µm stepped point);
(c) K = 8 again, from the in-memory cache; (d) from disk (a new ResultCache) — target ≤ 50 ms;
(e) K = 8 cold after K = 4 on the same cache (the interior windows reused);
(f) iAAFT, 19 surrogates of one 1520-sample window (42 µm, stepped), at the sweep's 100 rounds
    and to the fixed point, against a plain numpy/scipy implementation (one surrogate at a
    time, a full argsort per round; same random start, same result) — target ≤ 20 ms; also on
    one thread (a sweep's worker), and the rounds each surrogate took; and the floor that any
    iAAFT on pocketfft has here: the two FFTs of every round alone (the same batches of rows,
    the same number of rounds), on one thread and on two, called as ours calls them (numpy.fft
    into buffers made once) and through scipy.fft (which allocates its results); and every step
    of ours but the sort, the floor that no faster rank-ordering can go below.

    .venv/bin/python benchmarks/windows.py [--repeat 3] [--only iaaft]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

import numpy as np
from scipy import fft

from bearing_app.dynamics.integrator import simulate
from bearing_app.dynamics.damping import as_law
from bearing_app.dynamics.params import Bearing, ModelParams
from bearing_app.recurrence.measures import rqa
from bearing_app.recurrence.surrogates import iaaft, spectrum_error
from bearing_app.study.cache import ResultCache
from bearing_app.study.presets import DEFAULT, DEFAULT_GRID_UM, DEFAULT_LAWS
from bearing_app.study.sweep import point_params, sweep
from bearing_app.study.windows import SURROGATE_MAX_ITER
from bearing_app.dynamics.units import to_model
from bearing_app.warmup import warm_up

SIM, RQA = DEFAULT.sim_for(), DEFAULT.rqa
BASE = to_model(DEFAULT.operating)
K = 8
N_SUR = 19         # surrogates per window in (f)
COLD_TARGET_S, CACHE_TARGET_S, IAAFT_TARGET_S = 4.0, 0.050, 0.020


def run(cache, windows):
    t0 = time.perf_counter()
    res = sweep(DEFAULT_GRID_UM, DEFAULT_LAWS, base=BASE, sim=SIM, rqa=RQA, cache=cache,
                windows=windows)
    return time.perf_counter() - t0, res


def cold(repeat, windows, tmp_root, before=None):
    times = []
    store = None
    for k in range(repeat):
        store = ResultCache(tempfile.mkdtemp(prefix=f"w{windows}-{k}-", dir=tmp_root))
        if before is not None:
            run(store, before)
        times.append(run(store, windows)[0])
    return times, store


def best(times, fn=min):
    return fn(times)


def parts():
    """Serial seconds of the simulation and of the RQA of one point, K = 1 and K = 8."""
    p = point_params(BASE, 42.0, as_law("stepped"), Bearing())
    out = {}
    for k in (1, K):
        run_cfg = SIM if k == 1 else SIM.replace(n_samples=k * SIM.n_samples)
        ts, tr = [], None
        for _ in range(5):
            t0 = time.perf_counter()
            tr = simulate(p, run_cfg)
            ts.append(time.perf_counter() - t0)
        ax = np.asarray(tr.ax)
        tq = []
        for _ in range(5):
            t0 = time.perf_counter()
            for w in range(k):
                rqa(np.ascontiguousarray(ax[w * SIM.n_samples:(w + 1) * SIM.n_samples]),
                    settings=RQA)
            tq.append(time.perf_counter() - t0)
        out[k] = (min(ts), min(tq))
    return out


def plain_iaaft(x, n_sur, seed, max_iter):
    """The peer: textbook iAAFT, one surrogate at a time, a full argsort per round."""
    n = x.size
    xs, amp = np.sort(x), np.abs(fft.rfft(x))
    start = np.argsort(np.random.default_rng(seed).random((n_sur, n)), axis=1)
    out = np.empty((n_sur, n))
    rounds = np.zeros(n_sur, dtype=np.int64)
    for i in range(n_sur):
        order = start[i]
        s = np.empty(n)
        s[order] = xs
        for _ in range(max_iter):
            rounds[i] += 1
            spec = fft.rfft(s)
            spec = amp * np.exp(1j * np.angle(spec))
            new = np.argsort(fft.irfft(spec, n))
            s = np.empty(n)
            s[new] = xs
            if np.array_equal(new, order):
                break
            order = new
        out[i] = s
    return out, rounds


def timed(fn, repeat):
    ts, res = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = fn()
        ts.append(time.perf_counter() - t0)
    return ts, res


def iaaft_window():
    """The window the iAAFT part works on: 42 µm, stepped law, the default preset."""
    return np.asarray(simulate(point_params(BASE, 42.0, as_law("stepped"), Bearing()), SIM).ax)


def bench_iaaft(x, repeat):
    """Ours on all cores, ours on one thread (as a sweep's worker runs it) and the peer, timed
    in turn so that a load spike on the shared machine hits all three alike."""
    rows = []
    for max_iter in (SURROGATE_MAX_ITER, 1000):
        t_ours, t_one, t_peer = [], [], []
        for k in range(repeat):
            t_ours += timed(lambda: iaaft(x, N_SUR, seed=1, max_iter=max_iter), 1)[0]
            t_one += timed(lambda: iaaft(x, N_SUR, seed=1, max_iter=max_iter, threads=1), 1)[0]
            if k % 2 == 0:
                t, (s_peer, rounds) = timed(lambda: plain_iaaft(x, N_SUR, 1, max_iter), 1)
                t_peer += t
        s_ours = iaaft(x, N_SUR, seed=1, max_iter=max_iter)
        rows.append((max_iter, min(t_ours), min(t_one), min(t_peer), spectrum_error(x, s_ours),
                     bool(np.array_equal(s_ours, s_peer)), rounds))
    return rows


FLOORS = {
    "numpy": "its two FFTs per round alone, numpy.fft into buffers (as ours)",
    "scipy": "its two FFTs per round alone, scipy.fft (allocating its results)",
    "nosort": "every step of ours but making and sorting the keys (FFTs, amplitudes, placing "
              "the values)",
}


def floor(x, n_sur, rounds, repeat, kind):
    """(one thread, two threads): seconds of ``rounds`` rounds of ``n_sur`` rows of len(x), in
    the row blocks our iAAFT uses, of part of a round (FLOORS): the two FFTs through numpy.fft
    into buffers made once, as our iAAFT calls them, or through scipy.fft (the same pocketfft,
    the same bits); or every step of our round except making and sorting the keys (the keys of
    the first round are reused), which no faster sort can go below."""
    import threading

    from bearing_app.recurrence import surrogates as sur

    n = x.size
    xs, amp, shift = np.sort(x), np.abs(np.fft.rfft(x)), max(1, (n - 1).bit_length())

    def part(rows):
        r = rows.shape[0]
        spec, back, keys = np.empty((r, n // 2 + 1), complex), np.empty(rows.shape), None
        order, active, changed = np.zeros((r, n), np.int64), np.arange(r), np.empty(r, bool)
        for _ in range(rounds):
            if kind == "scipy":
                fft.irfft(fft.rfft(rows, axis=1), n, axis=1, overwrite_x=True)
                continue
            np.fft.irfft(np.fft.rfft(rows, axis=1, out=spec), n, axis=1, out=back)
            if kind == "nosort":
                sur._adjust_amplitudes(spec, amp)
                if keys is None:
                    keys = np.empty(rows.shape)
                    sur._sort_keys(back, back.view(np.int64), shift, keys.view(np.int64))
                    keys.sort(axis=1)
                sur._rank_order(keys.view(np.int64), back, shift, active, order, xs, rows,
                                changed)

    one, two = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        part(np.tile(x, (n_sur, 1)))
        one.append(time.perf_counter() - t0)
        halves = [np.tile(x, (k, 1)) for k in (n_sur - n_sur // 2, n_sur // 2)]
        threads = [threading.Thread(target=part, args=(h,)) for h in halves]
        t0 = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        two.append(time.perf_counter() - t0)
    return min(one), min(two)


def verdict(t, target):
    limit = f"{target * 1e3:g} ms" if target < 1 else f"{target:g} s"
    return f"target ≤ {limit}: {'met' if t <= target else 'MISSED'}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="cold runs per variant (default 3)")
    ap.add_argument("--hits", type=int, default=20, help="cache-hit runs (default 20)")
    ap.add_argument("--only", choices=("iaaft",), help="run only (f), the iAAFT part")
    args = ap.parse_args(argv)
    cores = os.cpu_count() or 1
    print(f"windows benchmark: {len(DEFAULT_GRID_UM)} × {len(DEFAULT_LAWS)} = "
          f"{len(DEFAULT_GRID_UM) * len(DEFAULT_LAWS)} points, K = {K}, {cores} cores")
    print(f"  {SIM}\n  {RQA}")
    warm_up()
    iaaft(np.sin(np.arange(100.0)), 2, seed=0, max_iter=2)
    print(f"  load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if args.only != "iaaft":
        sweeps(args)
    print_iaaft(max(3, args.repeat))
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def sweeps(args):
    with tempfile.TemporaryDirectory(prefix="bearing-win-") as tmp_root:
        t1, _ = cold(args.repeat, 1, tmp_root)
        t8, store = cold(args.repeat, K, tmp_root)
        t_mem = [run(store, K)[0] for _ in range(args.hits)]
        t_disk = [run(ResultCache(store.directory), K)[0] for _ in range(args.hits)]
        t8_after4, _ = cold(args.repeat, K, tmp_root, before=4)
    t1_none = [run(None, 1)[0] for _ in range(args.repeat)]
    t8_none = [run(None, K)[0] for _ in range(args.repeat)]
    sp = parts()
    print()
    print(f"(a) K = 1 cold            best {min(t1):.3f} s   median {statistics.median(t1):.3f} s")
    print(f"(b) K = {K} cold            best {min(t8):.3f} s   median {statistics.median(t8):.3f} s"
          f"   {verdict(min(t8), COLD_TARGET_S)}")
    print(f"    without a cache: K = 1 best {min(t1_none):.3f} s, K = {K} best {min(t8_none):.3f} s "
          f"(ratio {min(t8_none) / min(t1_none):.2f}×; writing the cache costs "
          f"{min(t1) - min(t1_none):+.2f} s and {min(t8) - min(t8_none):+.2f} s)")
    print(f"    ratio (b)/(a): best {min(t8) / min(t1):.2f}×, median "
          f"{statistics.median(t8) / statistics.median(t1):.2f}×")
    print(f"    one point, serial: simulation {sp[1][0] * 1e3:.1f} → {sp[K][0] * 1e3:.1f} ms "
          f"({sp[K][0] / sp[1][0]:.2f}×, ideal "
          f"{(SIM.t_transient + K * SIM.n_samples * SIM.dt) / (SIM.t_transient + SIM.n_samples * SIM.dt):.2f}×), "
          f"RQA {sp[1][1] * 1e3:.1f} → {sp[K][1] * 1e3:.1f} ms ({sp[K][1] / sp[1][1]:.2f}×, "
          f"ideal {K}×)")
    print(f"(c) K = {K} from memory     best {min(t_mem) * 1e3:.2f} ms   "
          f"{verdict(min(t_mem), CACHE_TARGET_S)}")
    print(f"(d) K = {K} from disk       best {min(t_disk) * 1e3:.2f} ms   median "
          f"{statistics.median(t_disk) * 1e3:.2f} ms   {verdict(min(t_disk), CACHE_TARGET_S)}")
    print(f"(e) K = {K} after K = 4     best {min(t8_after4):.3f} s   (interior windows 0–2 "
          f"reused; the runs are simulated again)")


def print_iaaft(repeat):
    x = iaaft_window()
    for max_iter, t_ours, t_one, t_peer, err, same, rounds in bench_iaaft(x, repeat):
        print(f"(f) iAAFT {N_SUR} × {x.size}, max_iter {max_iter:4d}: {t_ours * 1e3:7.1f} ms "
              f"vs plain {t_peer * 1e3:7.1f} ms ({t_peer / t_ours:.1f}× faster), spectrum error "
              f"{err:.3f}, identical to the plain one: {same}   {verdict(t_ours, IAAFT_TARGET_S)}")
        print(f"    one thread: {t_one * 1e3:.1f} ms ({t_peer / t_one:.1f}× the plain one); "
              f"rounds per surrogate: min {rounds.min()}, median {int(np.median(rounds))}, "
              f"max {rounds.max()}, {rounds.sum()} in all")
        if max_iter == SURROGATE_MAX_ITER:
            big = N_SUR - N_SUR // 2
            half = min(timed(lambda: iaaft(x, big, seed=1, max_iter=max_iter, threads=1),
                             repeat)[0])
            print(f"    the larger half of the two threads' rows, {big} surrogates, alone on one "
                  f"core: {half * 1e3:.1f} ms (two cores at no cost to each other would give "
                  f"this)")
            for kind, label in FLOORS.items():
                one, two = floor(x, N_SUR, max_iter, repeat, kind)
                print(f"    {label}: {one * 1e3:.1f} ms on one thread, {two * 1e3:.1f} ms on "
                      f"two ({one / two:.2f}×)")


if __name__ == "__main__":
    main()
