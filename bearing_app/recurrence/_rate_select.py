"""The exact fixed-rate ε: the rank-r pair distance without storing the M distances (private).

The rule (docs/rqa.md §1, §3; the convention's part in :mod:`.conventions`): for a fixed
recurrence rate q, ε = the ⌈q·M⌉-th smallest pair distance ("crp", then d ≤ ε) or
sorted(all N² distances)[int(q·(N² − 1))] ("pyunicorn", then d < ε). :func:`_selection_rule`
turns that into a 0-based rank r among the pairs j − i ≥ ksel (rank −1: ε = 0, one of the N zero
self-distances). Values are in the pass domain s of :mod:`._distances` (squared for Euclidean).

The algorithm (:func:`_rate_bits`), O(N²·m) with the constant of one or two passes:

1. Sample — :func:`_bracket`: a deterministic uniform random sample of pair distances
   (:func:`~._distances._sample_sq`, fixed seed) gives a bracket [lo, hi] of ±3 binomial
   standard deviations around the target quantile, and the number of pairs expected inside;
   with few pairs (≤ 40 000) the bracket is [0, bound], i.e. every pair is collected.
2. A small bracket (≤ 2²¹ pairs expected, 32 MB): one SPLIT pass (:mod:`._rowpass`) sets the
   bits of the pairs below lo and collects (value, pair) of those inside; the exact counts tell
   whether rank r is inside. If it is, the rank-(r − below) value among them is selected
   exactly (``np.partition``) and :func:`_set_selected` sets the bits of the collected pairs
   that pass the test. R is then complete — unless the test with the selected ε would move
   pairs across the bracket's edges (ties at them): then ε stands and a threshold pass
   rebuilds R.
3. A big bracket (long signals): :func:`_histogram_select` — a HIST pass counts the pairs
   below lo and histograms those inside over ~expected/16 bins (at most 65 536); the bin that
   holds rank r, a few hundred pairs, is then the bracket of a SPLIT pass as in 2. No memory
   beyond R and the bin is needed.
4. Fallback — if the rank is not inside the bracket (a sampling miss, or a huge tie group):
   :func:`_select_hist`, an exact multi-level histogram selection (65 536 bins per level, with
   a monotone binning :func:`_bin`; then a pass collecting the one bin that holds rank r, or a
   narrower level) finds the value, and a threshold pass builds R.

Either way ε equals the value a full sort gives (tests/test_recurrence.py checks this against
np.sort, through both paths). Only the speed depends on the sample.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import float64, int64, uint64, void

from ._bitset import _ONE, _clear_band
from ._distances import _X, _diag_sq, _sample_sq, _sq_bound, _test_threshold
from ._rowpass import HIST, SPLIT, pack_threshold, row_pass
from .conventions import Convention

_NBINS = 65536
_SAMPLE_MIN = 8192
_DIRECT_PAIRS = 40_000      # below this many pairs, collect them all and select directly
_COLLECT_CAP = 1 << 18      # collect a bin of at most this many pairs
_ONE_PASS = 1 << 21         # a bracket expected to hold at most this many: one pass (32 MB)
_SEED = 0x2545F4914F6CDD1D
#: The bracket's half-width in binomial standard deviations. Narrower brackets collect fewer
#: pairs (each costs a recomputed distance, ~17 ns) but miss more often (then the exact fallback,
#: ~3× the whole selection). At 3: P(miss) = 0.27 % (2 of 960 windows of the bearing's sweep
#: grid), 0.15 ms saved of ~1.7 ms at N = 1500 against 4.5, at an expected cost of 0.015 ms.
_SIGMAS = 3.0


# ----------------------------------------------------------------------------------------------
# Kernels
# ----------------------------------------------------------------------------------------------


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


def _bracket(x, m, tau, metric, ksel, rank, n_pairs, bound):
    """(lo, hi, expected): a bracket of s likely to hold the rank-th smallest pair value, and
    the number of pairs expected inside it.

    From a deterministic uniform sample of the pair distances: ±:data:`_SIGMAS` binomial standard
    deviations around the target quantile; for few pairs [0, bound] (collect them all). Only the
    speed depends on this: the caller checks the rank against the exact counts of the pass.
    """
    if n_pairs <= _DIRECT_PAIRS:
        return 0.0, bound, n_pairs
    size = max(_SAMPLE_MIN, min(1 << 16, n_pairs // 100))
    sample = np.empty(size)
    _sample_sq(x, m, tau, metric, ksel, _SEED, sample)
    q = (rank + 0.5) / n_pairs
    delta = _SIGMAS * math.sqrt(q * (1.0 - q) / size) + 2.0 / size
    i_lo = math.floor((q - delta) * size)
    i_hi = math.ceil((q + delta) * size)
    kth = [k for k in (i_lo, i_hi) if 0 <= k < size]
    part = np.partition(sample, kth) if kth else sample
    lo = float(part[i_lo]) if i_lo >= 0 else 0.0
    hi = float(part[i_hi]) if i_hi < size else bound
    expected = (min(i_hi, size) - max(i_lo, 0) + 1) / size * n_pairs
    return lo, hi, int(expected)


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


def _split(x, m, tau, metric, ksel, lo, hi, rank, cap, bits, thr_of):
    """One SPLIT pass: bits = [s < lo] and the pairs in [lo, hi] collected; if the rank-th
    value is among them, select it, set the collected pairs that pass its test and return
    (s*, T). None if the rank is not inside, the collection overflowed, or the test with the
    selected value would move pairs across the bracket's edges (ties at them); the bits are
    then partly set."""
    res = row_pass(x, m, tau, metric, ksel, lo, hi, SPLIT, bits, cap=cap)
    if not (res.complete and res.below <= rank < res.below + res.n_in):
        return None
    s_star = float(np.partition(res.vals, rank - res.below)[rank - res.below])
    thr = thr_of(s_star)
    # every s < lo is set: right if they all pass; nothing above hi may pass
    if thr > hi or (res.below > 0 and math.nextafter(lo, -math.inf) > thr):
        return None
    _set_selected(bits, res.vals, res.idx, x.shape[0] - (m - 1) * tau, thr)
    return s_star, thr


def _histogram_select(x, m, tau, metric, ksel, rank, lo, hi, expected, bits, thr_of):
    """Two passes for a big bracket: a HIST pass over ~expected/16 bins of [lo, hi] finds the
    bin holding the rank; a SPLIT pass on that bin builds R and collects the bin. Returns
    (s*, T), or the value s* alone (bits cleared) when R must be rebuilt, or None if the rank
    is not inside [lo, hi]."""
    nbins = int(min(_NBINS, max(64, expected // 16)))
    edges = np.linspace(lo, hi, nbins + 1)
    edges[-1] = hi
    res = row_pass(x, m, tau, metric, ksel, lo, hi, HIST, bits, edges=edges)
    if not res.below <= rank < res.below + res.n_in:
        return None
    r = rank - res.below
    cum = np.cumsum(res.hist)
    b = int(np.searchsorted(cum, r, side="right"))
    r -= int(cum[b - 1]) if b else 0
    blo = float(edges[b])
    bhi = hi if b == nbins - 1 else math.nextafter(float(edges[b + 1]), -math.inf)
    count = int(res.hist[b])
    if count <= _COLLECT_CAP:
        got = _split(x, m, tau, metric, ksel, blo, bhi, rank, count, bits, thr_of)
        if got is not None:
            return got
        bits[:] = 0
    hist = np.zeros(_NBINS, dtype=np.int64)
    nv = x.shape[0] - (m - 1) * tau
    return _select_hist(x, m, tau, metric, ksel, r, blo, bhi, hist, np.empty(x.shape[0]),
                        np.empty(nv))


def _rate_bits(x, m, tau, metric, w, q, conv: Convention, *, force_fallback=False):
    """(upper-triangle bits, ε, T) for a fixed recurrence rate (exact selection).

    A sample gives a bracket of the rank-th value. If the bracket holds few pairs, one SPLIT
    pass sets the pairs below it and collects those inside, where the value is selected;
    otherwise a HIST pass narrows the bracket to one bin of a fine histogram first. If the rank
    falls outside (a sampling miss), or ties at an edge would move pairs across it, the exact
    multi-level histogram selection finds the value and a threshold pass builds R.
    """
    nv = x.shape[0] - (m - 1) * tau
    kpack = max(w, 1)
    ksel, n_pairs, rank = _selection_rule(nv, w, q, conv)
    strict = conv.rate_strict

    def eps_of(s):
        return math.sqrt(s) if metric == 0 else s

    def thr_of(s):
        return _test_threshold(eps_of(s), metric, strict)

    bits = np.zeros((nv, (nv + 63) // 64), dtype=np.uint64)
    got = None
    if rank < 0:
        got = 0.0
    elif not force_fallback:
        bound = _sq_bound(x, m, metric)
        lo, hi, expected = _bracket(x, m, tau, metric, ksel, rank, n_pairs, bound)
        if expected <= _ONE_PASS:
            got = _split(x, m, tau, metric, ksel, lo, hi, rank, int(expected * 1.25) + 4096,
                         bits, thr_of)
        else:
            got = _histogram_select(x, m, tau, metric, ksel, rank, lo, hi, expected, bits,
                                    thr_of)
    if got is None:
        bits[:] = 0
        hist = np.zeros(_NBINS, dtype=np.int64)
        got = _select_hist(x, m, tau, metric, ksel, rank, 0.0, _sq_bound(x, m, metric),
                           hist, np.empty(x.shape[0]), np.empty(nv))
    if isinstance(got, tuple):
        s_star, thr = got
        if kpack > ksel:
            _clear_band(bits, nv, kpack)
        return bits, eps_of(s_star), thr
    thr = thr_of(got)
    pack_threshold(x, m, tau, metric, kpack, thr, bits)
    return bits, eps_of(got), thr
