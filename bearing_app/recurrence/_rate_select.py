"""The exact fixed-rate ε: the rank-r pair distance without storing the M distances (private).

The rule (docs/rqa.md §1, §3; the convention's part in :mod:`.conventions`): for a fixed
recurrence rate q, ε = the ⌈q·M⌉-th smallest pair distance ("crp", then d ≤ ε) or
sorted(all N² distances)[int(q·(N² − 1))] ("pyunicorn", then d < ε). :func:`_selection_rule`
turns that into a 0-based rank r among the pairs j − i ≥ ksel (rank −1: ε = 0, one of the N zero
self-distances). Values are in the pass domain s of :mod:`._distances` (squared for Euclidean).

The algorithm (:func:`_rate_bits`):

1. Sample — :func:`_bracket`: a deterministic uniform random sample of pair distances
   (:func:`~._distances._sample_sq`, fixed seed) gives a bracket [lo, hi] of ±4.5 binomial
   standard deviations around the target quantile; with few pairs (≤ 40 000) the bracket is
   [0, ∞), i.e. every pair is collected.
2. Bracket pass — one pass over all pairs (:func:`~._distances._pack`) sets the bits of the
   pairs below lo and marks the few inside the bracket as candidates; the exact counts tell
   whether rank r is inside the bracket. If it is, :func:`_collect` gathers the candidates'
   values, the rank-(r − below) value among them is selected exactly (``np.partition``), and
   :func:`_set_selected` sets the bits of the candidates that pass the test. R is then
   complete — unless the test with the selected ε would move pairs across the bracket's edges
   (ties at them): then ε stands and a plain threshold pass rebuilds R.
3. Histogram fallback — if the rank is not inside the bracket (a sampling miss, or a huge
   tie group), or the candidates are too many to collect: :func:`_select_hist`, an exact
   multi-level histogram selection (65 536 bins per level, with a monotone binning
   :func:`_bin`; then a pass collecting the one bin that holds rank r, or a narrower level)
   finds the value, and a plain threshold pass rebuilds R.

Either way ε equals the value a full sort gives (tests/test_recurrence.py checks this against
np.sort, through both paths). Only the speed depends on the sample.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import float64, int64, uint64, void

from ._bitset import _BITS_RO, _ONE, _ZERO, _clear_band, ctz
from ._distances import (_X, _Workspace, _diag_sq, _pack, _pack_threshold, _pair_sq,
                         _sample_sq, _sq_bound, _test_threshold)
from .conventions import Convention

_NBINS = 65536
_SAMPLE_MIN = 8192
_DIRECT_PAIRS = 40_000      # below this many pairs, collect them all and select directly
_COLLECT_CAP = 1 << 18      # collect a bin (or bracket) of at most this many pairs
_SEED = 0x2545F4914F6CDD1D


# ----------------------------------------------------------------------------------------------
# Kernels
# ----------------------------------------------------------------------------------------------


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


# ----------------------------------------------------------------------------------------------
# Driver
# ----------------------------------------------------------------------------------------------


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


def _rate_bits(x, m, tau, metric, w, q, conv: Convention, ws: _Workspace, *,
               force_fallback=False):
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
