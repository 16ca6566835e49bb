"""Benchmark: a regime map and a bifurcation diagram, locally and on a 2-process LocalCluster.

(a) map: RIC 1–50 µm (50) × speed 2000–10000 rpm in steps of 250 (33) × stepped damping,
    one window, the CLI's default settings (preset ``default``: Δτ = 0.2, N = 1500 vectors,
    τ_transient = 1000; sections of 32 revolutions), cold (a fresh cache directory), on local
    threads (all cores) — points/s and seconds;
(b) the same map, cold, on a dask LocalCluster of 2 single-threaded worker processes (started
    and warmed before the clock runs): the ratio (b)/(a) is the cluster's overhead;
(c) bifurcation: 100 RICs (0.5–50 µm) × 200 revolutions, stepped damping, cold, local threads.

JIT compilation is excluded (``warm_up()`` first, in the workers too). Target on 2 cores:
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


def _map(ric, speeds, executor=None):
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        m = ba.regime_map(ric, speed_rpm=speeds, laws=("stepped",),
                          base=to_model(DEFAULT.operating), sim=DEFAULT.sim_for(),
                          rqa=DEFAULT.rqa, executor=executor, cache=ResultCache(d))
        return time.perf_counter() - t0, m


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--small", action="store_true", help="10 × 9 map, 20 RICs (a smoke run)")
    small = ap.parse_args().small
    ric = np.arange(1.0, 51.0, 5.0 if small else 1.0)
    speeds = np.arange(2000.0, 10001.0, 1000.0 if small else 250.0)
    warm_up()
    n = len(ric) * len(speeds)
    print(f"cores: {os.cpu_count()}, map {len(ric)} RIC × {len(speeds)} speeds = {n} points")

    t_local, m_local = _map(ric, speeds)
    print(f"(a) local threads      {t_local:7.2f} s   {n / t_local:7.1f} points/s")

    client = connect(workers=2)
    try:
        client.run(warm_up)
        t_cluster, m_cluster = _map(ric, speeds, executor=client)
    finally:
        cluster = client.cluster
        client.close()
        cluster.close()
    same = all(np.array_equal(m_local.get("stepped", k), m_cluster.get("stepped", k),
                              equal_nan=True) for k in ("DET", "rms_m_s2", "n_distinct"))
    print(f"(b) LocalCluster 2 × 1 {t_cluster:7.2f} s   {n / t_cluster:7.1f} points/s   "
          f"{t_cluster / t_local:.2f}× (a); identical to (a): {same}")

    bif_ric = np.linspace(0.5, 50.0, 20 if small else 100)
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        ba.bifurcation(bif_ric, "stepped", base=to_model(DEFAULT.operating),
                       sim=DEFAULT.sim_for(), n_revolutions=200, cache=ResultCache(d))
        t_bif = time.perf_counter() - t0
    print(f"(c) bifurcation {len(bif_ric)} RIC × 200 revolutions, local threads {t_bif:6.2f} s")


if __name__ == "__main__":
    main()
