"""Slow, obviously-correct references (in the style of stumpy's tests/naive.py).

Each function transcribes a formula of ../shared/MODEL.md or ../shared/RQA.md as directly as
possible, in plain Python/NumPy, with no attempt at speed. The kernels must equal these.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

# ----------------------------------------------------------------------------------------------
# The bearing model (MODEL.md §3), written straight from the equations.
# ----------------------------------------------------------------------------------------------


def model_rhs(t, s, p):
    """d/dτ (X, Y, X′, Y′) with per-ball trig exactly as printed in MODEL.md §3."""
    X, Y, VX, VY = s
    wc = 0.5 * p.omega * (1.0 - p.gamma)
    fx_c = fy_c = 0.0
    for i in range(1, p.z + 1):
        psi = 2.0 * math.pi * (i - 1) / p.z + wc * t
        delta = (X * math.cos(psi) + Y * math.sin(psi) - p.ric
                 - p.a_in * math.sin(p.n_in * (psi - p.omega * t))
                 - p.a_out * math.sin(p.n_out * psi))
        q = max(delta, 0.0) ** 1.5
        fx_c += q * math.cos(psi)
        fy_c += q * math.sin(psi)
    ax = p.fx + p.ecc * p.omega ** 2 * math.cos(p.omega * t) - fx_c - p.c * VX
    ay = p.fy + p.ecc * p.omega ** 2 * math.sin(p.omega * t) - fy_c - p.c * VY
    return [VX, VY, ax, ay]


def reference_trajectory(p, t_transient, dt, n, rtol=1e-12, atol=1e-14, method="DOP853"):
    """scipy solve_ivp on :func:`model_rhs`; returns t, state (4, n) and X″, Y″ at the samples."""
    t_eval = t_transient + np.arange(n) * dt
    sol = solve_ivp(model_rhs, (0.0, t_eval[-1]), [0.0, 0.0, 0.0, 0.0], method=method,
                    t_eval=t_eval, rtol=rtol, atol=atol, args=(p,))
    assert sol.success, sol.message
    acc = np.array([model_rhs(t, sol.y[:, k], p)[2:] for k, t in enumerate(sol.t)]).T
    return sol.t, sol.y, acc[0], acc[1]


def contact_count(p, t, X, Y):
    """Number of balls with δ̃_i > 0."""
    wc = 0.5 * p.omega * (1.0 - p.gamma)
    n = 0
    for i in range(1, p.z + 1):
        psi = 2.0 * math.pi * (i - 1) / p.z + wc * t
        delta = (X * math.cos(psi) + Y * math.sin(psi) - p.ric
                 - p.a_in * math.sin(p.n_in * (psi - p.omega * t))
                 - p.a_out * math.sin(p.n_out * psi))
        n += delta > 0.0
    return n


# ----------------------------------------------------------------------------------------------
# Recurrence analysis (RQA.md). Owned by the RQA work; appended below this line.
# ----------------------------------------------------------------------------------------------
