"""Benchmark: bearing_app.simulate vs scipy's solve_ivp(RK45) with a numba right-hand side.

Same problem in one run (the paper's settings): τ_transient = 1000, 1500 samples at Δτ = 0.01,
rtol 1e-7, atol 1e-10, default 6309 operating point; both sides return X″ at the samples.
Both use the Dormand–Prince 5(4) pair with the same error norm and step-size control, so the
ratio measures the implementation, not the method. JIT compilation is excluded (warm-up call).

    .venv/bin/python benchmarks/simulate.py [--repeat 7]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numba
import numpy as np
from scipy.integrate import solve_ivp

import bearing_app as ba
from bearing_app.dynamics.model import _accel, ball_table, pack


@numba.njit(cache=True)
def _rhs(t, s, p, balls):
    ax, ay, _ = _accel(t, s[0], s[1], s[2], s[3], p, balls)
    return np.array([s[2], s[3], ax, ay])


def run_scipy(params: ba.ModelParams, cfg: ba.SimConfig):
    p, balls = pack(params), ball_table(params)
    t_eval = cfg.t_transient + np.arange(cfg.n_samples) * cfg.dt
    sol = solve_ivp(_rhs, (0.0, t_eval[-1]), np.zeros(4), method="RK45", t_eval=t_eval,
                    rtol=cfg.rtol, atol=cfg.atol, args=(p, balls))
    ax = np.array([_rhs(t, sol.y[:, k], p, balls)[2] for k, t in enumerate(sol.t)])
    return ax, sol.nfev + len(t_eval), sol


def best_and_median(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times), out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args(argv)

    params = ba.ModelParams()
    cfg = ba.SimConfig(t_transient=1000.0, n_samples=1500, dt=0.01, rtol=1e-7, atol=1e-10)
    ba.simulate(params, cfg)          # JIT warm (or cache load)
    run_scipy(params, cfg)

    t_ours, m_ours, tr = best_and_median(lambda: ba.simulate(params, cfg), args.repeat)
    t_sp, m_sp, (ax_sp, nfev_sp, sol) = best_and_median(lambda: run_scipy(params, cfg),
                                                         max(3, args.repeat // 2))
    # Accuracy: sample by sample on a short horizon. The impacting dynamics are sensitive to
    # initial conditions: after τ ≈ 1000 two correct solvers (or one solver at two tolerances)
    # give different windows of the same motion, so the long run is not compared sample-wise.
    short = cfg.replace(t_transient=30.0, n_samples=1000)
    ax_short, _, _ = run_scipy(params, short)
    diff = np.max(np.abs(ba.simulate(params, short).ax - ax_short)) / np.max(np.abs(ax_short))
    print(f"problem: {params}")
    print(f"         τ_transient={cfg.t_transient:g}, N={cfg.n_samples}, Δτ={cfg.dt:g}, "
          f"rtol={cfg.rtol:g}, atol={cfg.atol:g}")
    print(f"bearing_app.simulate : best {t_ours * 1e3:8.2f} ms  median {m_ours * 1e3:8.2f} ms  "
          f"rhs calls {tr.n_rhs:7d}  steps {tr.n_steps} (+{tr.n_rejected} rejected)")
    print(f"scipy RK45 + numba rhs: best {t_sp * 1e3:8.2f} ms  median {m_sp * 1e3:8.2f} ms  "
          f"rhs calls {nfev_sp:7d}")
    print(f"speed-up (best/best) : {t_sp / t_ours:6.1f}x   (median/median {m_sp / m_ours:.1f}x)")
    print(f"short horizon τ∈[30,40]: max|ax_ours − ax_scipy|/max|ax| = {diff:.2e} "
          f"(both at rtol {cfg.rtol:g})")


if __name__ == "__main__":
    main()
