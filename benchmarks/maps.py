"""Benchmark: a regime map and a bifurcation diagram, locally and on a 2-process LocalCluster.

(a) map: RIC 1–50 µm (50) × speed 2000–10000 rpm in steps of 250 (33) × stepped damping,
    one window, sections of 32 revolutions, cold (a fresh cache directory), on local threads
    (all cores) — points/s and seconds. ``--settings preset`` (default): the CLI's (preset
    ``default``: Δτ = 0.2, N = 1500 vectors, τ_transient = 1000); ``--settings api``: the
    API's defaults SimConfig() and RQASettings() (Δτ = 0.01, 1500 samples);
(b) the same map, cold, on a dask LocalCluster of 2 single-threaded worker processes (started
    and warmed before the clock runs): the ratio (b)/(a) is the cluster's overhead;
(c) bifurcation: 100 RICs (0.5–50 µm) × 200 revolutions, stepped damping, cold, local threads.

JIT compilation is excluded (``warm_up()`` first, in the workers too). Besides wall time, the
CPU seconds of every process involved are printed: on a shared machine they are what the run
costs, and CPU/2 is its wall time on two idle cores. So is the CPU of the calling thread per
point (the cache look-ups before, the cache writes of every result as it arrives, the
assembly after): the map's own overhead, which on two cores competes with the two workers and
which, unlike the workers' CPU, a busy host barely changes. Target on 2 cores:
(a) ≤ 15 s, (b)/(a) ≤ 1.2, (c) ≤ 5 s. The machine may be shared: run twice, report the best
and ``uptime``.

    .venv/bin/python benchmarks/maps.py [--small]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

import numpy as np

import bearing_app as ba
from bearing_app.dynamics.units import to_model
from bearing_app.study.cache import ResultCache
from bearing_app.study.presets import DEFAULT
from bearing_app.study.tasks import connect
from bearing_app.warmup import warm_up


SETTINGS = {   # name -> (SimConfig, RQASettings)
    "preset": (DEFAULT.sim_for(), DEFAULT.rqa),              # what the CLI runs
    "api": (ba.SimConfig(), ba.RQASettings()),                # ba.regime_map's defaults
}


def _cpu(client):
    """CPU seconds of this process and, with a client, of every worker process."""
    own = time.process_time()
    if client is None:
        return own
    return own + sum(client.run(time.process_time).values())


def _map(ric, speeds, settings, executor=None):
    """(wall s, CPU s of all processes involved, CPU s of the calling thread, map)."""
    sim, rqa = SETTINGS[settings]
    with tempfile.TemporaryDirectory() as d:
        c0, t0 = _cpu(executor), time.perf_counter()
        own = time.thread_time()
        m = ba.regime_map(ric, speed_rpm=speeds, laws=("stepped",),
                          base=to_model(DEFAULT.operating), sim=sim, rqa=rqa,
                          executor=executor, cache=ResultCache(d))
        own = time.thread_time() - own
        return time.perf_counter() - t0, _cpu(executor) - c0, own, m


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--small", action="store_true", help="10 × 9 map, 20 RICs (a smoke run)")
    ap.add_argument("--settings", choices=tuple(SETTINGS), default="preset")
    args = ap.parse_args()
    small, settings = args.small, args.settings
    ric = np.arange(1.0, 51.0, 5.0 if small else 1.0)
    speeds = np.arange(2000.0, 10001.0, 1000.0 if small else 250.0)
    warm_up()
    n = len(ric) * len(speeds)
    print(f"cores: {os.cpu_count()}, map {len(ric)} RIC × {len(speeds)} speeds = {n} points, "
          f"settings {settings}")

    t_local, cpu_local, own_local, m_local = _map(ric, speeds, settings)
    print(f"(a) local threads      {t_local:7.2f} s   {n / t_local:7.1f} points/s   "
          f"CPU {cpu_local:.1f} s ({cpu_local / n * 1e3:.1f} ms/point; on 2 idle cores "
          f"≈ {cpu_local / 2:.1f} s); calling thread {own_local / n * 1e3:.2f} ms/point")

    client = connect(workers=2)
    try:
        client.run(warm_up)
        t_cluster, cpu_cluster, own_cluster, m_cluster = _map(ric, speeds, settings,
                                                              executor=client)
    finally:
        cluster = client.cluster
        client.close()
        cluster.close()
    same = all(np.array_equal(m_local.get("stepped", k), m_cluster.get("stepped", k),
                              equal_nan=True) for k in ("DET", "rms_m_s2", "n_distinct"))
    print(f"(b) LocalCluster 2 × 1 {t_cluster:7.2f} s   {n / t_cluster:7.1f} points/s   "
          f"{t_cluster / t_local:.2f}× (a); CPU {cpu_cluster:.1f} s = "
          f"{cpu_cluster / cpu_local:.2f}× (a); calling thread {own_cluster / n * 1e3:.2f} "
          f"ms/point; identical to (a): {same}")

    bif_ric = np.linspace(0.5, 50.0, 20 if small else 100)
    with tempfile.TemporaryDirectory() as d:
        c0, t0 = time.process_time(), time.perf_counter()
        ba.bifurcation(bif_ric, "stepped", base=to_model(DEFAULT.operating),
                       sim=DEFAULT.sim_for(), n_revolutions=200, cache=ResultCache(d))
        t_bif, cpu_bif = time.perf_counter() - t0, time.process_time() - c0
    print(f"(c) bifurcation {len(bif_ric)} RIC × 200 revolutions, local threads {t_bif:6.2f} s"
          f"   CPU {cpu_bif:.1f} s (on 2 idle cores ≈ {cpu_bif / 2:.1f} s)")


if __name__ == "__main__":
    main()
