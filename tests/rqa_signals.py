"""Seeded test signals for the RQA tests: random, periodic, noisy, chaotic and quantised."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp


def white(n, seed=0):
    return np.random.default_rng(seed).standard_normal(n)


def sine(n, period=17.3):
    return np.sin(2 * np.pi * np.arange(n) / period)


def noisy_sine(n, seed=0, noise=0.2, period=11.7):
    return sine(n, period) + noise * np.random.default_rng(seed).standard_normal(n)


def two_tone(n):
    t = np.arange(n)
    return np.sin(0.31 * t) + 0.4 * np.sin(0.077 * t + 1.0)


def logistic(n, r=3.9, x0=0.4, burn=100):
    x = x0
    out = np.empty(n)
    for i in range(burn + n):
        x = r * x * (1.0 - x)
        if i >= burn:
            out[i - burn] = x
    return out


def _flow(rhs, y0, n, dt, t_burn):
    t_eval = t_burn + dt * np.arange(n)
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), y0, t_eval=t_eval, rtol=1e-10, atol=1e-12,
                    method="DOP853")
    assert sol.success
    return np.ascontiguousarray(sol.y[0])


def lorenz(n, dt=0.04):
    def rhs(t, s):
        x, y, z = s
        return [10.0 * (y - x), x * (28.0 - z) - y, x * y - 8.0 / 3.0 * z]
    return _flow(rhs, [1.0, 1.0, 1.0], n, dt, 20.0)


def roessler(n, dt=0.3):
    def rhs(t, s):
        x, y, z = s
        return [-y - z, x + 0.2 * y, 0.2 + z * (x - 5.7)]
    return _flow(rhs, [1.0, 1.0, 0.0], n, dt, 50.0)


def quantised(n, seed=0, levels=5):
    """Few distinct values: many exactly tied distances."""
    return np.round(np.random.default_rng(seed).standard_normal(n) * levels / 3.0)


def random_walk(n, seed=0):
    return np.cumsum(np.random.default_rng(seed).standard_normal(n))


#: name -> function of n
SIGNALS = {
    "white": lambda n: white(n, 1),
    "sine": sine,
    "noisy_sine": lambda n: noisy_sine(n, 2),
    "two_tone": two_tone,
    "logistic": logistic,
    "lorenz": lorenz,
    "roessler": roessler,
    "quantised": lambda n: quantised(n, 3),
    "random_walk": lambda n: random_walk(n, 4),
}


def float32_exact(x):
    """x rounded to float32 and back: pyunicorn converts its input to float32 (conventions.py)."""
    return np.asarray(x, dtype=np.float32).astype(np.float64)
