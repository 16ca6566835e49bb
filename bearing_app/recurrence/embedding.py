"""Delay embedding and the z-score (docs/rqa.md §1).

Forward delays: v_i = (x_i, x_{i+τ}, …, x_{i+(m−1)τ}), i = 0..N−1, N = n − (m−1)τ.
A recurrence plot needs N ≥ 2 vectors, so every entry point requires (m − 1)·τ < n − 1.

The z-score is (x − mean)/std with mean = fsum(x)/n and std = sqrt(fsum((x − mean)²)/(n − ddof))
(the correctly rounded sum of ``math.fsum``, so the result does not depend on summation order;
ddof = 1 is MATLAB's ``std`` used by crqa, 0 numpy's used by pyunicorn). The sums run in
:func:`._fsum.exact_sum`, CPython's ``math.fsum`` algorithm in numba: bit for bit the same, and
~10× faster than ``math.fsum`` over a list (the two sums were 3 % of an RQA at N = 1500).
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import check_finite_array, check_int

__all__ = ["embed", "check_embedding", "zscore"]


def check_embedding(n: int, m, tau) -> tuple[int, int, int]:
    """Validate m, τ against a series of length n; return (m, τ, N)."""
    m = check_int("m", m, 1, math.inf)
    tau = check_int("tau", tau, 1, math.inf)
    window = (m - 1) * tau
    if window >= n - 1:
        raise ValueError(
            f"(m - 1)*tau = ({m} - 1)*{tau} = {window} must be < len(x) - 1 = {n - 1}: a series "
            f"of length {n} embedded with m = {m}, tau = {tau} gives N = {n - window} vectors, "
            f"and a recurrence plot needs at least 2 (shorten the window or lengthen x)")
    return m, tau, n - window


def embed(x, m: int, tau: int) -> np.ndarray:
    """The delay vectors of ``x`` as an (N, m) float64 array, N = len(x) − (m − 1)·τ."""
    x = check_finite_array("x", x)
    m, tau, n_vec = check_embedding(x.shape[0], m, tau)
    return np.ascontiguousarray(_embed_columns(x, m, tau, n_vec).T)


def _embed_columns(x: np.ndarray, m: int, tau: int, n_vec: int) -> np.ndarray:
    """(m, N) C-contiguous: row c holds coordinate c of every vector (contiguous over i)."""
    out = np.empty((m, n_vec))
    for c in range(m):
        out[c] = x[c * tau: c * tau + n_vec]
    return out


def zscore(x: np.ndarray, ddof: int) -> np.ndarray:
    """(x − mean)/std as in the module docstring; a constant series is an error."""
    from ._fsum import exact_sum   # here: importing the package loads no kernel

    n = x.shape[0]
    mean = exact_sum(x) / n
    dev = x - mean
    with np.errstate(over="ignore", invalid="ignore"):
        var = exact_sum(dev * dev) / (n - ddof)
    if not math.isfinite(var):
        raise ValueError("x is too large in magnitude to be z-scored (its variance overflows "
                         "float64); rescale it")
    if not var > 0.0:
        what = (f"x is constant (every value = {x[0]:g})" if np.ptp(x) == 0.0
                else "the spread of x underflows float64")
        raise ValueError(f"{what}, so it cannot be z-scored; pass normalize=False to analyse "
                         "it unscaled")
    return dev / math.sqrt(var)
