"""Recurrence matrices: thresholds, distances, the exact fixed-rate ε and a bit-set R (docs/rqa.md §1).

Definitions (docs/rqa.md §1; the convention's rules in :mod:`bearing_app.recurrence.conventions`):

* distance between delay vectors v_i, v_j (i, j = 0..N−1): a sequential loop over the m
  coordinates c = 0..m−1 of d_c = x_{i+cτ} − x_{j+cτ}: Euclidean √(Σ d_c²), maximum norm
  max |d_c|, Manhattan Σ |d_c| (added in that order, so results are reproducible bit for bit);
* fixed ε: R_ij = [d_ij < ε] ("crp" and "pyunicorn");
* fixed recurrence rate q: ε = the ⌈q·M⌉-th smallest pair distance ("crp", then d ≤ ε) or
  sorted(all N² distances)[int(q·(N² − 1))] ("pyunicorn", then d < ε);
* Theiler window w: R^w_ij = 0 for |i − j| < w ("pyunicorn" keeps the LOI).

Implementation (numba kernels, ``nogil``, no N×N float matrix anywhere):

* Distances are computed along diagonals k = j − i: D_k[t] = (x_t − x_{t+k})² (or |·|) once per
  diagonal, then s(i, i+k) = (…((D_k[i] + D_k[i+τ]) + D_k[i+2τ]) + …) — the same operands and the
  same summation order as the plain loop over coordinates, so every pass (and tests/naive.py)
  gets identical bits. Euclidean passes work on the squared sums s; ε = √s* and the test
  √s ≤ ε (or < ε) is done as s ≤ T with T the largest double passing it
  (:func:`squared_threshold`), which is exactly equivalent because √ is correctly rounded and
  monotone.
* Exact fixed-rate selection without storing the M distances: a deterministic random sample of
  pair distances brackets the target rank; one pass over all pairs sets the bits of the pairs
  below the bracket and collects the few inside it; the exact rank-r value is then selected
  among the collected ones. If the rank is not inside the bracket (a sampling miss, or a huge
  tie group), an exact multi-level histogram selection (65 536 bins per level, then a pass
  collecting the one bin that holds rank r) finds it, and a plain pass rebuilds R. Either way
  ε equals the value a full sort gives (tests/test_recurrence.py checks this against np.sort).
* R is a bit-set: N rows × ⌈N/64⌉ uint64 words (bit j of row i = R_ij), 288 KB at N = 1500;
  the N×N bool ``RecurrenceMatrix.matrix`` is unpacked only when asked for.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numba
import numpy as np
from numba import boolean, float64, int64, types, uint8, uint32, uint64, void

from ._bitset import ctz, transpose64
from .._validation import check_choice, check_finite_array, check_int
from .conventions import METRICS, Convention, as_convention
from .embedding import check_embedding, zscore
from .thresholds import FixedThreshold, as_threshold

__all__ = [
    "RecurrenceMatrix",
    "recurrence_matrix",
    "METRICS",
    "squared_threshold",
]

_METRIC_CODE = {name: code for code, name in enumerate(METRICS)}

_ONE = np.uint64(1)
_ZERO = np.uint64(0)
# read-only array types: kernels take the caller's (possibly read-only) arrays without copying
_X = types.Array(float64, 1, "C", readonly=True)
_BITS_RO = types.Array(uint64, 2, "C", readonly=True)
_DENSE_RO = types.Array(uint8, 2, "C", readonly=True)
_NBINS = 65536
_SAMPLE_MIN = 8192
_DIRECT_PAIRS = 40_000      # below this many pairs, collect them all and select directly
_COLLECT_CAP = 1 << 18      # collect a bin (or bracket) of at most this many pairs
_SEED = 0x2545F4914F6CDD1D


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


@numba.njit(void(_X, int64, int64, int64, int64, float64[::1], float64[::1]),
            cache=True, nogil=True)
def _diag_partial(x, m, tau, metric, k, dbuf, sbuf):
    """Diagonal k: dbuf[t] = D_k[t] = (x_t − x_{t+k})² (or |·|), and sbuf[t] = the sum (or max)
    of the first m − 1 coordinates of s(t, t + k), t = 0..N−k−1 (0 for m = 1).

    The consumer adds the last coordinate, dbuf[(m − 1)τ + t], in its own loop, so s is never
    stored: s = (…((D[t] + D[t+τ]) + D[t+2τ]) + …) + D[t+(m−1)τ], the same operands and the same
    order as :func:`_pair_sq`. Loops run over slices from index 0 (numba then drops
    negative-index handling and LLVM vectorises them); up to four coordinates per pass.
    """
    n = x.shape[0]
    nv = n - (m - 1) * tau
    span = n - k
    a = x[0:span]
    b = x[k:n]
    d = dbuf[0:span]
    if metric == 0:
        for t in range(span):
            e = a[t] - b[t]
            d[t] = e * e
    else:
        for t in range(span):
            d[t] = abs(a[t] - b[t])
    ls = nv - k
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
    _diag_partial(x, m, tau, metric, k, dbuf, sbuf)
    nv = x.shape[0] - (m - 1) * tau
    ls = nv - k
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


@numba.njit(void(_X, int64, int64, int64, int64, float64, float64, boolean, uint64[:, ::1],
                 uint64[:, ::1], float64[::1], float64[::1], uint64[::1], uint64[::1]),
            cache=True, nogil=True)
def _pack(x, m, tau, metric, ksel, lo, hi, collect, bits, cbits, dbuf, sbuf, dw, cw):
    """Upper triangle, j − i ≥ ksel: bit (i, j) of ``bits`` = [s < lo]; of ``cbits`` (if
    ``collect``) = [lo ≤ s ≤ hi].

    Diagonals are processed 64 at a time: for row t, the pairs (t, t + k0 + b), b = 0..63, form
    one word built by vectorised compare/shift/or over t, then OR-ed into two row words.
    """
    nv = x.shape[0] - (m - 1) * tau
    nwords = bits.shape[1]
    for k0 in range(ksel, nv, 64):
        kend = min(k0 + 64, nv)
        nt = nv - k0
        d = dw[0:nt]
        c = cw[0:nt]
        for t in range(nt):
            d[t] = _ZERO
        if collect:
            for t in range(nt):
                c[t] = _ZERO
        for k in range(k0, kend):
            _diag_partial(x, m, tau, metric, k, dbuf, sbuf)
            ls = nv - k
            s = sbuf[0:ls]
            dl = dbuf[(m - 1) * tau:(m - 1) * tau + ls]
            b = np.uint64(k - k0)
            dk = dw[0:ls]
            if metric == 1:
                for t in range(ls):
                    s[t] = max(s[t], dl[t])
                dl = dbuf[0:0]
            if collect:
                ck = cw[0:ls]
                if metric == 1:
                    for t in range(ls):
                        v = s[t]
                        dk[t] |= np.uint64(v < lo) << b
                        ck[t] |= np.uint64((v >= lo) & (v <= hi)) << b
                else:
                    for t in range(ls):
                        v = s[t] + dl[t]
                        dk[t] |= np.uint64(v < lo) << b
                        ck[t] |= np.uint64((v >= lo) & (v <= hi)) << b
            elif metric == 1:
                for t in range(ls):
                    dk[t] |= np.uint64(s[t] < lo) << b
            else:
                for t in range(ls):
                    dk[t] |= np.uint64((s[t] + dl[t]) < lo) << b
        for t in range(nt):
            col = t + k0
            wi = col >> 6
            sh = np.uint64(col & 63)
            bits[t, wi] |= d[t] << sh
            if sh != _ZERO and wi + 1 < nwords:
                bits[t, wi + 1] |= d[t] >> (np.uint64(64) - sh)
            if collect:
                cbits[t, wi] |= c[t] << sh
                if sh != _ZERO and wi + 1 < nwords:
                    cbits[t, wi + 1] |= c[t] >> (np.uint64(64) - sh)


@numba.njit(void(_X, int64, int64, int64, _BITS_RO, float64[::1], int64[::1]),
            cache=True, nogil=True)
def _collect(x, m, tau, metric, cbits, vals, idx):
    """s and i·N + j of the pairs marked in ``cbits`` (row-major order)."""
    nv = x.shape[0] - (m - 1) * tau
    c = 0
    for i in range(nv):
        for wi in range((i + 1) >> 6, cbits.shape[1]):     # upper triangle only
            word = cbits[i, wi]
            while word != _ZERO:
                j = wi * 64 + ctz(word)
                word &= word - _ONE
                vals[c] = _pair_sq(x, m, tau, metric, i, j)
                idx[c] = i * nv + j
                c += 1


@numba.njit(void(uint64[:, ::1], float64[::1], int64[::1], int64, float64),
            cache=True, nogil=True)
def _set_selected(bits, vals, idx, nv, thr):
    """Set bit (i, j) of the collected pairs with s ≤ thr."""
    for c in range(vals.shape[0]):
        if vals[c] <= thr:
            i = idx[c] // nv
            j = idx[c] - i * nv
            bits[i, j >> 6] |= _ONE << np.uint64(j & 63)


@numba.njit(void(uint64[:, ::1], int64), cache=True, nogil=True)
def _symmetrize(bits, nv):
    """R |= Rᵀ, by 64×64 block transposes of the upper triangle into the lower one."""
    nwords = bits.shape[1]
    blk = np.empty(64, dtype=np.uint64)
    for bi in range(nwords):
        for bj in range(bi, nwords):
            for r in range(64):
                row = bi * 64 + r
                blk[r] = bits[row, bj] if row < nv else _ZERO
            transpose64(blk)
            for r in range(64):
                row = bj * 64 + r
                if row < nv:
                    bits[row, bi] |= blk[r]


@numba.njit(int64(float64, float64, float64, float64, int64), cache=True, nogil=True)
def _bin(v, lo, pre, scale, nbins):
    b = int64(((v - lo) * pre) * scale)
    return min(max(b, 0), nbins - 1)


@numba.njit(float64(_X, int64, int64, int64, int64, int64, float64, float64,
                    int64[::1], float64[::1], float64[::1]), cache=True, nogil=True)
def _select_hist(x, m, tau, metric, ksel, rank, lo, hi, hist, dbuf, sbuf):
    """The rank-th smallest (0-based) s over the pairs with j − i ≥ ksel; all s lie in [lo, hi].

    Exact: a level histograms the values inside [lo, hi] into len(hist) bins with a monotone
    binning, finds the bin b holding the rank, then either collects that bin (if small) and
    selects in it, or narrows [lo, hi] to the exact min and max of the bin and repeats.
    """
    nv = x.shape[0] - (m - 1) * tau
    nbins = hist.shape[0]
    for _level in range(200):
        if lo == hi:
            return lo
        width = hi - lo
        pre = 1.0 if width > 1e-290 else 2.0 ** 600
        scale = nbins / (width * pre)
        hist[:] = 0
        for k in range(ksel, nv):
            _diag_sq(x, m, tau, metric, k, dbuf, sbuf)
            for t in range(nv - k):
                v = sbuf[t]
                if v >= lo and v <= hi:
                    hist[_bin(v, lo, pre, scale, nbins)] += 1
        b = 0
        while rank >= hist[b]:
            rank -= hist[b]
            b += 1
        count = hist[b]
        if count <= _COLLECT_CAP:
            vals = np.empty(count)
            c = 0
            for k in range(ksel, nv):
                _diag_sq(x, m, tau, metric, k, dbuf, sbuf)
                for t in range(nv - k):
                    v = sbuf[t]
                    if v >= lo and v <= hi and _bin(v, lo, pre, scale, nbins) == b:
                        vals[c] = v
                        c += 1
            vals.sort()
            return vals[rank]
        new_lo = np.inf
        new_hi = -np.inf
        for k in range(ksel, nv):
            _diag_sq(x, m, tau, metric, k, dbuf, sbuf)
            for t in range(nv - k):
                v = sbuf[t]
                if v >= lo and v <= hi and _bin(v, lo, pre, scale, nbins) == b:
                    new_lo = min(new_lo, v)
                    new_hi = max(new_hi, v)
        lo = new_lo
        hi = new_hi
    return lo


@numba.njit(void(uint64[:, ::1], int64), cache=True, nogil=True)
def _set_loi(bits, n):
    for i in range(n):
        bits[i, i >> 6] |= _ONE << np.uint64(i & 63)


@numba.njit(void(uint64[:, ::1], int64, int64), cache=True, nogil=True)
def _clear_band(bits, n, w):
    """Clear 0 < |i − j| < w (the LOI is left as it is)."""
    for i in range(n):
        for j in range(max(0, i - w + 1), min(n, i + w)):
            if j != i:
                bits[i, j >> 6] &= ~(_ONE << np.uint64(j & 63))


@numba.njit(void(_DENSE_RO, uint64[:, ::1]), cache=True, nogil=True)
def _pack_dense(dense, bits):
    n = dense.shape[0]
    for i in range(n):
        for j in range(n):
            if dense[i, j]:
                bits[i, j >> 6] |= _ONE << np.uint64(j & 63)


@numba.njit(void(_BITS_RO, int64, int64, uint32[:, ::1]), cache=True, nogil=True)
def _block_counts(bits, n, f, out):
    """out[a, b] += the recurrent pairs (i, j) with i // f = a and j // f = b (set bits only)."""
    for i in range(n):
        a = i // f
        for wi in range(bits.shape[1]):
            word = bits[i, wi]
            while word != _ZERO:
                j = wi * 64 + ctz(word)
                word &= word - _ONE
                out[a, j // f] += 1


@numba.njit(void(_BITS_RO, uint8[:, ::1]), cache=True, nogil=True)
def _unpack(bits, out):
    n = out.shape[0]
    for i in range(n):
        for j in range(n):
            out[i, j] = uint8((bits[i, j >> 6] >> np.uint64(j & 63)) & _ONE)


# ----------------------------------------------------------------------------------------------
# Front end
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class RecurrenceMatrix:
    """A recurrence matrix R^w (docs/rqa.md §1) as a bit-set, with the ε and the settings that made it.

    ``matrix`` is the N×N read-only bool array (unpacked on first access); ``bits`` the packed
    rows (bit j of ``bits[i, j // 64]`` is R_ij). For "crp" the LOI is 0 when w ≥ 1; for
    "pyunicorn" it is R_ii = [0 < ε]. ``eps`` is NaN for a matrix given by the caller.
    """

    bits: np.ndarray = field(repr=False)
    n: int
    eps: float
    m: int | None
    tau: int | None
    threshold: object
    metric: str | None
    theiler: int
    convention: Convention = field(repr=False)
    normalize: bool | None

    @cached_property
    def matrix(self) -> np.ndarray:
        out = np.zeros((self.n, self.n), dtype=np.uint8)
        _unpack(self.bits, out)
        out = out.view(np.bool_)
        out.flags.writeable = False
        return out

    def block_counts(self, f: int) -> np.ndarray:
        """The recurrent pairs in each f×f block, a ⌈N/f⌉ × ⌈N/f⌉ uint32 array (the last row
        and column of blocks may be smaller): a coarse picture of R for display, counted from
        the bit-set without unpacking the N×N matrix."""
        f = check_int("f", f, 1, self.n)
        k = -(-self.n // f)
        out = np.zeros((k, k), dtype=np.uint32)
        _block_counts(self.bits, self.n, f, out)
        return out

    @property
    def recurrence_count(self) -> int:
        """K = ΣR (both triangles, the LOI if present)."""
        return int(np.bitwise_count(self.bits).sum())

    def __array__(self, dtype=None, copy=None):
        return self.matrix if dtype is None else self.matrix.astype(dtype)


def _check_metric(metric) -> str:
    return check_choice("metric", metric, METRICS)


def check_theiler(theiler, n_vec: int) -> int:
    """0 ≤ w ≤ N − 1, so that at least one pair i < j with j − i ≥ w exists."""
    w = check_int("theiler", theiler, 0, math.inf)
    if w > n_vec - 1:
        raise ValueError(f"theiler = {w} leaves no pair of vectors outside the Theiler window: "
                         f"with N = {n_vec} vectors it must be in [0, {n_vec - 1}]")
    return w


def prepare_series(x, m, tau, normalize, convention: Convention):
    """Validate x, m, τ; z-score if asked (None → convention default). Returns (x, m, τ, N, z)."""
    x = check_finite_array("x", x)
    m, tau, n_vec = check_embedding(x.shape[0], m, tau)
    if normalize is None:
        normalize = convention.zscore
    elif not isinstance(normalize, (bool, np.bool_)):
        raise ValueError(f"normalize = {normalize!r} must be None, True or False")
    normalize = bool(normalize)
    if normalize:
        x = zscore(x, convention.zscore_ddof)
    return x, m, tau, n_vec, normalize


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


def _test_threshold(value: float, metric: int, strict: bool) -> float:
    """T in the pass domain (s) for the test d < value or d ≤ value."""
    if metric == 0:
        return squared_threshold(value, strict)
    return _plain_threshold(value, strict)


class _Workspace:
    """Per-call scratch buffers (the kernels never allocate per pair)."""

    def __init__(self, n: int, nv: int):
        self.dbuf = np.empty(n)
        self.sbuf = np.empty(n)
        self.dw = np.empty(nv, dtype=np.uint64)
        self.cw = np.empty(nv, dtype=np.uint64)
        self.none = np.zeros((1, 1), dtype=np.uint64)


def _bracket(x, m, tau, metric, ksel, rank, n_pairs):
    """(lo, hi): a bracket of s likely to hold the rank-th smallest pair value.

    From a deterministic uniform sample of the pair distances: ±4.5 binomial standard
    deviations around the target quantile; for few pairs [0, inf) (collect them all). Only the
    speed depends on this: the caller checks the rank against the exact counts of the pass.
    """
    if n_pairs <= _DIRECT_PAIRS:
        return 0.0, math.inf
    size = max(_SAMPLE_MIN, min(1 << 16, n_pairs // 100))
    sample = np.empty(size)
    _sample_sq(x, m, tau, metric, ksel, _SEED, sample)
    q = (rank + 0.5) / n_pairs
    delta = 4.5 * math.sqrt(q * (1.0 - q) / size) + 2.0 / size
    i_lo = math.floor((q - delta) * size)
    i_hi = math.ceil((q + delta) * size)
    kth = [k for k in (i_lo, i_hi) if 0 <= k < size]
    part = np.partition(sample, kth) if kth else sample
    lo = float(part[i_lo]) if i_lo >= 0 else 0.0
    hi = float(part[i_hi]) if i_hi < size else math.inf
    return lo, hi


def _selection_rule(nv: int, w: int, q: float, conv: Convention):
    """(ksel, n_pairs, rank): the pairs j − i ≥ ksel sampled and the 0-based rank of ε among
    them; rank −1 means ε = 0 (one of the N zero self-distances)."""
    if conv.rate_selection == "ceil_pairs":
        ksel = max(w, 1)
        n_pairs = (nv - ksel) * (nv - ksel + 1) // 2
        n_zero = nv if w == 0 else 0            # w = 0: the pairs i <= j, see conventions.py
        k1 = math.ceil(q * (n_pairs + n_zero))  # 1-based rank
        return ksel, n_pairs, (k1 - n_zero - 1 if k1 > n_zero else -1)
    ksel = 1                                    # pyunicorn: sorted N² distances
    n_pairs = nv * (nv - 1) // 2
    k0 = int(q * (nv * nv - 1))                 # 0-based index; each pair appears twice
    return ksel, n_pairs, ((k0 - nv) // 2 if k0 >= nv else -1)


def _pack_threshold(x, m, tau, metric, kpack, thr, bits, ws):
    """bits (upper triangle, j − i ≥ kpack) = [s ≤ thr]."""
    _pack(x, m, tau, metric, kpack, math.nextafter(thr, math.inf), thr, False, bits, ws.none,
          ws.dbuf, ws.sbuf, ws.dw, ws.cw)


def _rate_bits(x, m, tau, metric, w, q, conv: Convention, ws, *, force_fallback=False):
    """(upper-triangle bits, ε, T) for a fixed recurrence rate (exact selection).

    One pass marks the pairs below the sampled bracket as recurrent and the ones inside it as
    candidates; the rank-th value is selected exactly among the candidates. If the rank is not
    inside the bracket, or the result would move pairs across its edges, the exact histogram
    selection runs instead and a second pass builds R.
    """
    nv = x.shape[0] - (m - 1) * tau
    words = (nv + 63) // 64
    kpack = max(w, 1)
    ksel, n_pairs, rank = _selection_rule(nv, w, q, conv)
    strict = conv.rate_strict

    def eps_of(s):
        return math.sqrt(s) if metric == 0 else s

    bits = np.zeros((nv, words), dtype=np.uint64)
    if rank < 0:
        s_star = 0.0
    else:
        lo, hi = _bracket(x, m, tau, metric, ksel, rank, n_pairs)
        if force_fallback:
            lo, hi = 0.0, -1.0
        cbits = np.zeros((nv, words), dtype=np.uint64)
        _pack(x, m, tau, metric, ksel, lo, hi, True, bits, cbits, ws.dbuf, ws.sbuf, ws.dw, ws.cw)
        n_below = int(np.bitwise_count(bits).sum())
        n_cand = int(np.bitwise_count(cbits).sum())
        if n_below <= rank < n_below + n_cand and n_cand <= max(_COLLECT_CAP, n_pairs // 8):
            vals = np.empty(n_cand)
            idx = np.empty(n_cand, dtype=np.int64)
            _collect(x, m, tau, metric, cbits, vals, idx)
            s_star = float(np.partition(vals, rank - n_below)[rank - n_below])
            thr = _test_threshold(eps_of(s_star), metric, strict)
            # every s < lo is marked: right if they all pass; nothing above hi may pass
            if thr <= hi and (n_below == 0 or math.nextafter(lo, -math.inf) <= thr):
                _set_selected(bits, vals, idx, nv, thr)
                if kpack > ksel:
                    _clear_band(bits, nv, kpack)
                return bits, eps_of(s_star), thr
        else:
            hist = np.zeros(_NBINS, dtype=np.int64)
            s_star = _select_hist(x, m, tau, metric, ksel, rank, 0.0, _sq_bound(x, m, metric),
                                  hist, ws.dbuf, ws.sbuf)
        bits[:] = 0
    thr = _test_threshold(eps_of(s_star), metric, strict)
    _pack_threshold(x, m, tau, metric, kpack, thr, bits, ws)
    return bits, eps_of(s_star), thr


def build_bits(x, m, tau, threshold, metric_name, w, conv: Convention):
    """(bits, ε) of R^w for a prepared series (validated, z-scored if asked)."""
    metric = _METRIC_CODE[metric_name]
    if not math.isfinite(_sq_bound(x, m, metric)):
        raise ValueError("x spans too wide a range: distances between delay vectors overflow "
                         "float64 (normalize the series)")
    nv = x.shape[0] - (m - 1) * tau
    ws = _Workspace(x.shape[0], nv)
    if isinstance(threshold, FixedThreshold):
        eps = threshold.eps
        thr = _test_threshold(eps, metric, conv.eps_strict)
        bits = np.zeros((nv, (nv + 63) // 64), dtype=np.uint64)
        _pack_threshold(x, m, tau, metric, max(w, 1), thr, bits, ws)
    else:
        bits, eps, thr = _rate_bits(x, m, tau, metric, w, threshold.rate, conv, ws)
    _symmetrize(bits, nv)
    if (w == 0 or conv.loi == "always") and thr >= 0.0:      # d_ii = 0 passes the test
        _set_loi(bits, nv)
    return bits, float(eps)


def recurrence_matrix(x, m: int, tau: int, threshold, metric: str = "euclidean",
                      theiler: int = 1, convention="crp", normalize: bool | None = None
                      ) -> RecurrenceMatrix:
    """The recurrence matrix R^w of ``x`` (docs/rqa.md §1) and the ε used.

    ``threshold`` is :class:`FixedThreshold` or :class:`FixedRecurrenceRate`; ``metric`` one of
    "euclidean", "max", "manhattan"; ``theiler`` the window w (1 removes the LOI);
    ``convention`` "crp", "pyunicorn" or a :class:`~bearing_app.Convention`; ``normalize``
    None for the convention's default (crp: z-score, pyunicorn: none), or True/False.
    """
    conv = as_convention(convention)
    threshold = as_threshold(threshold)
    metric = _check_metric(metric)
    x, m, tau, n_vec, normalize = prepare_series(x, m, tau, normalize, conv)
    w = check_theiler(theiler, n_vec)
    bits, eps = build_bits(x, m, tau, threshold, metric, w, conv)
    bits.flags.writeable = False
    return RecurrenceMatrix(bits=bits, n=n_vec, eps=eps, m=m, tau=tau, threshold=threshold,
                            metric=metric, theiler=w, convention=conv, normalize=normalize)


def matrix_from_dense(R, theiler, conv: Convention) -> RecurrenceMatrix:
    """Validate a caller's 0/1 square symmetric matrix and apply the Theiler window."""
    arr = np.asarray(R)
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1]:
        raise ValueError(f"R must be a square matrix, got shape {arr.shape}")
    n = arr.shape[0]
    if n < 2:
        raise ValueError(f"R must be at least 2×2, got {n}×{n}")
    if arr.dtype != np.bool_:
        if not np.all((arr == 0) | (arr == 1)):
            raise ValueError("R must contain only 0 and 1 (or be boolean)")
    dense = np.ascontiguousarray(arr.astype(np.uint8))
    if not np.array_equal(dense, dense.T):
        bad = np.argwhere(dense != dense.T)[0]
        raise ValueError(f"R must be symmetric; R[{bad[0]}, {bad[1]}] != R[{bad[1]}, {bad[0]}]")
    w = check_theiler(theiler, n)
    bits = np.zeros((n, (n + 63) // 64), dtype=np.uint64)
    _pack_dense(dense, bits)
    if w >= 1 and conv.loi == "theiler":
        for i in range(n):
            bits[i, i >> 6] &= ~(_ONE << np.uint64(i & 63))
    if w >= 2:
        _clear_band(bits, n, w)
    bits.flags.writeable = False
    return RecurrenceMatrix(bits=bits, n=n, eps=math.nan, m=None, tau=None, threshold=None,
                            metric=None, theiler=w, convention=conv, normalize=None)
