"""Distances between delay vectors and the threshold pass that packs them into bits (private).

Definitions (docs/rqa.md §1): the distance of the delay vectors v_i, v_j (i, j = 0..N−1) is a
sequential loop over the m coordinates c = 0..m−1 of d_c = x_{i+cτ} − x_{j+cτ}: Euclidean
√(Σ d_c²), maximum norm max |d_c|, Manhattan Σ |d_c| (added in that order, so results are
reproducible bit for bit). The kernels take the metric as a code, :data:`METRIC_CODE`.

Implementation (numba kernels, ``nogil``, no N×N float matrix anywhere):

* Distances are computed along diagonals k = j − i: D_k[t] = (x_t − x_{t+k})² (or |·|) once per
  diagonal, then s(i, i+k) = (…((D_k[i] + D_k[i+τ]) + D_k[i+2τ]) + …) — the same operands and the
  same summation order as the plain loop over coordinates (:func:`_pair_sq`), so every pass (and
  tests/naive.py) gets identical bits.
* Euclidean passes work on the squared sums s; ε = √s* and the test √s ≤ ε (or < ε) is done as
  s ≤ T with T the largest double passing it (:func:`squared_threshold`), which is exactly
  equivalent because √ is correctly rounded and monotone. For the max and Manhattan norms s is
  the distance itself (:func:`_plain_threshold`); :func:`_test_threshold` picks the rule.
* :func:`_diag_partial` computes a stretch of rows of one diagonal; the pass over all pairs
  that packs them into bits, collects or histograms them is :mod:`._rowpass` (by row blocks).
  :class:`_Workspace` holds the scratch buffers of the kernels off the hot path.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import float64, int64, types, void

from ._bitset import _ONE
from .conventions import METRICS

#: metric name → the code the kernels take (0 Euclidean, 1 max, 2 Manhattan)
METRIC_CODE = {name: code for code, name in enumerate(METRICS)}

# read-only series: kernels take the caller's (possibly read-only) arrays without copying
_X = types.Array(float64, 1, "C", readonly=True)


def squared_threshold(eps: float, strict: bool) -> float:
    """The largest double T ≥ 0 with √T ≤ ε (√T < ε if strict); −1 if there is none.

    For every double s ≥ 0: ``s <= T`` ⇔ ``sqrt(s) <= eps`` (``< eps`` if strict), because
    sqrt is correctly rounded and monotone. Passes compare squared sums with T instead of
    taking a square root per pair.
    """
    if eps < 0.0 or (strict and eps == 0.0):
        return -1.0

    def ok(s):
        r = math.sqrt(s)
        return r < eps if strict else r <= eps

    t = min(eps * eps, 1.7976931348623157e308)
    while t > 0.0 and not ok(t):
        t = math.nextafter(t, -math.inf)
    while True:
        up = math.nextafter(t, math.inf)
        if up == math.inf or not ok(up):
            return t
        t = up


def _plain_threshold(eps: float, strict: bool) -> float:
    """T with s ≤ T ⇔ s ≤ ε (or s < ε) for the max and Manhattan norms (no square root)."""
    if strict:
        return math.nextafter(eps, -math.inf) if eps > 0.0 else -1.0
    return eps


def _test_threshold(value: float, metric: int, strict: bool) -> float:
    """T in the pass domain (s) for the test d < value or d ≤ value."""
    if metric == 0:
        return squared_threshold(value, strict)
    return _plain_threshold(value, strict)


def _sq_bound(x: np.ndarray, m: int, metric: int) -> float:
    """An upper bound of every s, computed with the pass arithmetic (rounding is monotone)."""
    d = float(x.max() - x.min())
    s = 0.0
    for _ in range(m):
        if metric == 0:
            s += d * d
        elif metric == 1:
            s = max(s, d)
        else:
            s += d
    return s


# ----------------------------------------------------------------------------------------------
# Kernels
# ----------------------------------------------------------------------------------------------


@numba.njit(float64(_X, int64, int64, int64, int64, int64), cache=True, nogil=True,
            inline="always")
def _pair_sq(x, m, tau, metric, i, j):
    """s(i, j): squared Euclidean distance, or the max / Manhattan distance, of v_i and v_j."""
    s = 0.0
    if metric == 0:
        for c in range(m):
            d = x[i + c * tau] - x[j + c * tau]
            s += d * d
    elif metric == 1:
        for c in range(m):
            s = max(s, abs(x[i + c * tau] - x[j + c * tau]))
    else:
        for c in range(m):
            s += abs(x[i + c * tau] - x[j + c * tau])
    return s


@numba.njit(void(_X, int64, int64, int64, int64, int64, int64, float64[::1], float64[::1]),
            cache=True, nogil=True)
def _diag_partial(x, m, tau, metric, r0, ls, k, dbuf, sbuf):
    """Rows t = r0..r0+ls−1 of diagonal k: dbuf[u] = D_k[r0 + u] = (x_t − x_{t+k})² (or |·|),
    u < ls + (m − 1)τ, and sbuf[u] = the sum (or max) of the first m − 1 coordinates of
    s(r0 + u, r0 + u + k) (0 for m = 1). Needs r0 + ls ≤ N − k.

    The consumer adds the last coordinate, dbuf[(m − 1)τ + u], in its own loop, so s is never
    stored: s = (…((D[t] + D[t+τ]) + D[t+2τ]) + …) + D[t+(m−1)τ], the same operands and the same
    order as :func:`_pair_sq`. Loops run over slices from index 0 (numba then drops
    negative-index handling and LLVM vectorises them); up to four coordinates per pass.
    """
    span = ls + (m - 1) * tau
    a = x[r0:r0 + span]
    b = x[r0 + k:r0 + k + span]
    d = dbuf[0:span]
    if metric == 0:
        for t in range(span):
            e = a[t] - b[t]
            d[t] = e * e
    else:
        for t in range(span):
            d[t] = abs(a[t] - b[t])
    s = sbuf[0:ls]
    if m == 1:
        for t in range(ls):
            s[t] = 0.0
        return
    d0 = dbuf[0:ls]
    c = 1                                     # coordinates summed so far
    if metric == 1:
        for t in range(ls):
            s[t] = d0[t]
        for c in range(1, m - 1):
            dc = dbuf[c * tau:c * tau + ls]
            for t in range(ls):
                s[t] = max(s[t], dc[t])
        return
    if m - 1 >= 4:
        d1 = dbuf[tau:tau + ls]
        d2 = dbuf[2 * tau:2 * tau + ls]
        d3 = dbuf[3 * tau:3 * tau + ls]
        for t in range(ls):
            s[t] = ((d0[t] + d1[t]) + d2[t]) + d3[t]
        c = 4
    elif m - 1 == 3:
        d1 = dbuf[tau:tau + ls]
        d2 = dbuf[2 * tau:2 * tau + ls]
        for t in range(ls):
            s[t] = (d0[t] + d1[t]) + d2[t]
        c = 3
    elif m - 1 == 2:
        d1 = dbuf[tau:tau + ls]
        for t in range(ls):
            s[t] = d0[t] + d1[t]
        c = 2
    else:
        for t in range(ls):
            s[t] = d0[t]
    while c + 2 < m:                           # two more per pass, keeping the order
        da = dbuf[c * tau:c * tau + ls]
        db = dbuf[(c + 1) * tau:(c + 1) * tau + ls]
        for t in range(ls):
            s[t] = (s[t] + da[t]) + db[t]
        c += 2
    if c + 1 < m:
        da = dbuf[c * tau:c * tau + ls]
        for t in range(ls):
            s[t] = s[t] + da[t]


@numba.njit(void(_X, int64, int64, int64, int64, float64[::1], float64[::1]),
            cache=True, nogil=True)
def _diag_sq(x, m, tau, metric, k, dbuf, sbuf):
    """sbuf[t] = s(t, t + k) for t = 0..N−k−1 (the full value; used off the hot path)."""
    nv = x.shape[0] - (m - 1) * tau
    ls = nv - k
    _diag_partial(x, m, tau, metric, 0, ls, k, dbuf, sbuf)
    s = sbuf[0:ls]
    dl = dbuf[(m - 1) * tau:(m - 1) * tau + ls]
    if metric == 1:
        for t in range(ls):
            s[t] = max(s[t], dl[t])
    else:
        for t in range(ls):
            s[t] = s[t] + dl[t]


@numba.njit(void(_X, int64, int64, int64, int64, int64, float64[::1]), cache=True, nogil=True)
def _sample_sq(x, m, tau, metric, kmin, seed, out):
    """s of len(out) pairs drawn uniformly (xorshift64*, fixed seed) from those with j − i ≥ kmin.

    The pairs are (t, t + kmin + d) with t, d ≥ 0, t + d ≤ L0 − 1 (L0 = N − kmin), a triangle of
    L0(L0 + 1)/2 points. A uniform point (a, b) of the (L0 + 1) × L0 rectangle is mapped to it by
    (a, b) ↦ (L0 − a, L0 − 1 − b) when a + b > L0 − 1: a bijection of the two halves, so the
    sample is uniform over the pairs with no rejection.
    """
    nv = x.shape[0] - (m - 1) * tau
    len0 = nv - kmin
    state = np.uint64(seed) | _ONE
    fa = (len0 + 1) * 2.0 ** -32
    fb = len0 * 2.0 ** -32
    for got in range(out.shape[0]):
        state ^= state >> np.uint64(12)
        state ^= state << np.uint64(25)
        state ^= state >> np.uint64(27)
        r = state * np.uint64(2685821657736338717)
        a = min(int64(float64(r >> np.uint64(32)) * fa), len0)
        b = min(int64(float64(r & np.uint64(0xFFFFFFFF)) * fb), len0 - 1)
        if a + b > len0 - 1:
            a = len0 - a
            b = len0 - 1 - b
        out[got] = _pair_sq(x, m, tau, metric, a, a + kmin + b)


class _Workspace:
    """Per-call scratch buffers (the kernels never allocate per pair)."""

    def __init__(self, n: int, nv: int):
        self.dbuf = np.empty(n)
        self.sbuf = np.empty(n)
