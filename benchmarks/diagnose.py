"""Accuracy and speed of ``ba.diagnose`` on mystery signals (docs/diagnose.md).

    python benchmarks/diagnose.py [--seeds 40] [--workers 2]

Accuracy: ``--seeds`` mystery records (1 s at 25.6 kHz; RIC uniform over 1–50 µm; damping law
constant or stepped, even odds; white noise 0–10 % of the RMS; run-in τ 1000–2000), each
diagnosed with its true law, speed and load. To keep the number of references (≈ 20–30 s each,
cold) within a benchmark's time, the records are made at two operating points, 7200 and
8060 rpm at 118 N, the seed drawing everything else. Reported: coverage of the 90 % interval, the
median |MAP − truth| against a blind guess (the middle of the range, 25.5 µm, on the same
seeds), the share flagged out of range at the true speed and with the speed given 20 % too high
or too low, and a sine and white noise. Speed: a 1 s record with a warm reference cache, and the
first reference at a new operating point, against the peer in the same process: the RQA of the
record's windows alone (what any RQA-based diagnosis must pay).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

import bearing_app as ba  # noqa: E402
from bearing_app.study.cache import ResultCache  # noqa: E402
from bearing_app.study.diagnose import window_quantifiers, to_model_grid  # noqa: E402
from bearing_app.study.diagnosis import posterior_summary  # noqa: E402
from bearing_app.study.presets import DEFAULT  # noqa: E402

SPEEDS = (7200.0, 8060.0)
LOAD = 118.0


def _diagnose(m, speed, law, cache):
    return ba.diagnose(m.signal, m.fs_hz, speed, m.load_n, law=law, cache=cache)


def accuracy(n_seeds: int, cache) -> dict:
    rows = []
    for seed in range(n_seeds):
        m = ba.mystery_signal(seed, speed_rpm=SPEEDS[seed % 2], load_n=LOAD)
        t = m.answer.reveal()
        d = _diagnose(m, m.speed_rpm, t["law"], cache)
        lo, hi = d.interval_um
        # the untempered interval, from the same log-likelihood (docs/diagnose.md §3.1)
        prior = np.full(d.grid_um.size, 1.0 / d.grid_um.size)
        lo1, hi1 = posterior_summary(d.grid_um, d.log_likelihood, prior)["interval_um"]
        lam = d.calibration["applied"]
        rows.append({"seed": seed, "ric": t["ric_um"], "law": t["law"],
                     "noise": t["noise_rms_fraction"], "map": d.map_um, "lo": lo, "hi": hi,
                     "lo1": lo1, "hi1": hi1, "lam": lam, "in_range": d.in_range, "p": d.fit_p})
        print(f"seed {seed:3d} {t['law']:8s} noise {100 * t['noise_rms_fraction']:4.1f} % "
              f"RIC {t['ric_um']:5.1f} µm  MAP {d.map_um:5.1f}  90 % [{lo:5.1f}, {hi:5.1f}] "
              f"(λ {lam:.3g}; untempered [{lo1:5.1f}, {hi1:5.1f}])  "
              f"{'in' if d.in_range else 'OUT'} (p {d.fit_p:.2g})", flush=True)
    return rows


def off_speed(n: int, cache) -> list:
    out = []
    for seed in range(n):
        m = ba.mystery_signal(seed, speed_rpm=SPEEDS[1], load_n=LOAD)
        law = m.answer.reveal()["law"]
        for f in (1.2, 0.8):
            d = _diagnose(m, m.speed_rpm * f, law, cache)
            out.append(not d.in_range)
    return out


def timing(cache_dir: str) -> dict:
    m = ba.mystery_signal(1, speed_rpm=SPEEDS[1], load_n=LOAD)
    law = m.answer.reveal()["law"]
    warm_cache = ResultCache(cache_dir)
    _diagnose(m, m.speed_rpm, law, warm_cache)
    warm = []
    for _ in range(5):
        t0 = time.perf_counter()
        _diagnose(m, m.speed_rpm, law, warm_cache)
        warm.append(time.perf_counter() - t0)
    peer = []
    s = ba.scales()
    sim = DEFAULT.sim_for()
    for _ in range(5):
        t0 = time.perf_counter()
        y, _ = to_model_grid(np.asarray(m.signal) / s.a0, m.fs_hz, s.omega0 / sim.dt)
        window_quantifiers(y, sim.n_samples, DEFAULT.rqa, s.a0)
        peer.append(time.perf_counter() - t0)
    with tempfile.TemporaryDirectory() as fresh:
        t0 = time.perf_counter()
        _diagnose(m, 7700.0, law, ResultCache(fresh))      # an operating point not cached
        cold = time.perf_counter() - t0
    return {"warm": statistics.median(warm), "peer": statistics.median(peer), "cold": cold}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=40)
    ap.add_argument("--off-speed-seeds", type=int, default=20)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as cache_dir:
        cache = ResultCache(cache_dir)
        rows = accuracy(args.seeds, cache)
        off = off_speed(args.off_speed_seeds, cache)
        n = np.arange(25600) / 25600.0
        foreign = {"sine 150 Hz": 3.0 * np.sin(2 * np.pi * 150 * n),
                   "white noise": np.random.default_rng(0).standard_normal(n.size)}
        flags = {k: not ba.diagnose(v, 25600.0, SPEEDS[1], LOAD, cache=cache).in_range
                 for k, v in foreign.items()}
        times = timing(cache_dir)
    err = [abs(r["map"] - r["ric"]) for r in rows if r["in_range"]]
    blind = [abs(25.5 - r["ric"]) for r in rows]
    covered = [r["lo"] <= r["ric"] <= r["hi"] for r in rows]
    in_rng = [r["in_range"] for r in rows]
    cov_in = [c for c, i in zip(covered, in_rng) if i]
    cov1_in = [r["lo1"] <= r["ric"] <= r["hi1"] for r in rows if r["in_range"]]
    width = [r["hi"] - r["lo"] for r in rows if r["in_range"]]
    width1 = [r["hi1"] - r["lo1"] for r in rows if r["in_range"]]
    by_law = {law: [abs(r["map"] - r["ric"]) for r in rows if r["law"] == law and r["in_range"]]
              for law in ("constant", "stepped")}
    print()
    print(f"records: {len(rows)}; in range at the true speed: {sum(in_rng)} ({100 * np.mean(in_rng):.0f} %)")
    print(f"coverage of the 90 % interval: {100 * np.mean(cov_in):.0f} % of the in-range records "
          f"({sum(cov_in)}/{len(cov_in)}); {100 * np.mean(covered):.0f} % of all; median width "
          f"{statistics.median(width):.2f} µm; λ {min(r['lam'] for r in rows):.3g}–"
          f"{max(r['lam'] for r in rows):.3g}")
    print(f"untempered (λ = 1): {100 * np.mean(cov1_in):.0f} % of the in-range records "
          f"({sum(cov1_in)}/{len(cov1_in)}); median width {statistics.median(width1):.2f} µm")
    print(f"median |MAP − truth| (in range): {statistics.median(err):.2f} µm "
          f"(constant {statistics.median(by_law['constant']) if by_law['constant'] else float('nan'):.2f}, "
          f"stepped {statistics.median(by_law['stepped']) if by_law['stepped'] else float('nan'):.2f}); "
          f"blind guess 25.5 µm: {statistics.median(blind):.2f} µm")
    print(f"flagged out of range with the speed 20 % off: {100 * np.mean(off):.0f} % "
          f"({sum(off)}/{len(off)})")
    for k, v in flags.items():
        print(f"{k}: {'flagged out of range' if v else 'NOT flagged'}")
    print(f"1 s record, warm reference cache: {times['warm']:.3f} s (median of 5); peer (resample "
          f"+ RQA of its windows alone): {times['peer']:.3f} s; ratio {times['warm'] / times['peer']:.2f}")
    print(f"first reference at a new operating point (cold, {os.cpu_count()} cores): "
          f"{times['cold']:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
