"""The pass over all pairs, by row blocks: pack, collect or histogram the pair values (private).

One kernel, :func:`_rows`, visits the pairs (t, t + k), k ≥ kmin, of the row blocks it is given
and does one of three things with their values s (the pass domain of :mod:`._distances`):

* ``PACK`` — bit (t, t + k) = [s ≤ hi] (a threshold pass);
* ``SPLIT`` — bit = [s < lo]; the pairs with lo ≤ s ≤ hi are collected as (s, t·N + t + k)
  into the caller's arrays, up to their length (the count of all of them is returned);
* ``HIST`` — no bits: the count of s < lo, and a histogram of the s in [lo, hi] over the bins
  [e_b, e_{b+1}) of a sorted edge array (the last bin closed).

Why row blocks: from 3000 vectors on, a block of B = 256 rows is swept over all its diagonals, 64 at a time (the
pairs (t, t + k0 + b), b = 0..63 of row t are one word, built by vectorised compare/shift/or),
so the words written stay within B rows and each cache line of R is completed while it is
still in cache; a pass sweeping whole diagonals instead writes a stripe through all N rows per
64 diagonals and runs from memory once N·64 bytes exceed the cache (N ≳ 20 000: 3 ns per pair
instead of 0.5). Below, one block holds all rows: whole diagonals, the longest loops, and R
fits in cache anyway. The values are computed as in :func:`~._distances._diag_partial` (the same
operands, the same order), so every pass gets identical bits.

Threads (:mod:`._parallel`): the row blocks are dealt out round-robin (the upper triangle's rows
get shorter, so this balances the work); each thread writes only its own rows and its own
counts and collection buffers, which the driver adds or joins: identical results for any
number of threads.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import float64, int64, uint64, void

from . import _parallel
from ._bitset import _ONE, _ZERO, ctz, popcount
from ._distances import _X, _diag_partial, _pair_sq

PACK, SPLIT, HIST = 0, 1, 2
_BLOCK = 256


@numba.njit(int64(float64[::1], float64), cache=True, nogil=True)
def _bin_of(edges, v):
    """The largest b ≤ len(edges) − 2 with edges[b] ≤ v (v ≥ edges[0])."""
    a = 0
    b = edges.shape[0] - 1
    while b - a > 1:
        c = (a + b) >> 1
        if edges[c] <= v:
            a = c
        else:
            b = c
    return a


@numba.njit(void(uint64[:, ::1], int64, int64, int64, uint64[::1]), cache=True, nogil=True)
def _scatter(bits, r0, nt, k0, w):
    """OR word w[t] (bit b: pair (r0 + t, r0 + t + k0 + b)) into row r0 + t."""
    nwords = bits.shape[1]
    for t in range(nt):
        row = r0 + t
        col = row + k0
        wi = col >> 6
        sh = np.uint64(col & 63)
        bits[row, wi] |= w[t] << sh
        if sh != _ZERO and wi + 1 < nwords:
            bits[row, wi + 1] |= w[t] >> (np.uint64(64) - sh)


@numba.njit(void(_X, int64, int64, int64, int64, int64, int64, uint64[::1], float64, float64,
                 int64, float64[::1], int64[::1], float64[::1], int64[::1], int64[::1]),
            cache=True, nogil=True)
def _take(x, m, tau, metric, r0, nt, k0, c, lo, hi, mode, edges, hist, vals, idx, cnt):
    """The pairs marked in the inside words c (bit b of c[t]: pair (r0 + t, r0 + t + k0 + b)):
    their values are recomputed (:func:`~._distances._pair_sq`, the same value as the pass)
    and histogrammed (HIST) or collected (SPLIT, up to the buffers' length); cnt[0] counts
    them all."""
    nv = x.shape[0] - (m - 1) * tau
    cap = vals.shape[0]
    for t in range(nt):
        word = c[t]
        while word != _ZERO:
            j = r0 + t + k0 + ctz(word)
            word &= word - _ONE
            v = _pair_sq(x, m, tau, metric, r0 + t, j)
            if mode == HIST:
                hist[_bin_of(edges, v)] += 1
            else:
                got = cnt[0]
                if got < cap:
                    vals[got] = v
                    idx[got] = (r0 + t) * nv + j
            cnt[0] += 1


@numba.njit(void(_X, int64, int64, int64, int64, int64[::1], int64, float64, float64, int64,
                 uint64[:, ::1], float64[::1], int64[::1], float64[::1], int64[::1], int64[::1],
                 float64[::1], float64[::1], uint64[::1], uint64[::1]), cache=True, nogil=True)
def _rows(x, m, tau, metric, kmin, starts, bsize, lo, hi, mode, bits, edges, hist, vals, idx,
          cnt, dbuf, sbuf, wbuf, cbuf):
    """The row blocks [r0, r0 + bsize) with r0 in ``starts``; see the module docstring. SPLIT and
    HIST add to cnt[0] the pairs in [lo, hi] (all of them, also past the buffers) and to cnt[1]
    the pairs below lo. The words of the pairs below lo (wbuf) and inside (cbuf) are built by
    vectorised loops; only the few inside are visited one by one."""
    nv = x.shape[0] - (m - 1) * tau
    for bi in range(starts.shape[0]):
        r0 = starts[bi]
        r1 = min(r0 + bsize, nv)
        for k0 in range(kmin, nv - r0, 64):
            nt = min(r1, nv - k0) - r0
            w = wbuf[0:nt]
            c = cbuf[0:nt]
            for t in range(nt):
                w[t] = _ZERO
                c[t] = _ZERO
            for k in range(k0, min(k0 + 64, nv - r0)):
                ls = min(r1, nv - k) - r0
                _diag_partial(x, m, tau, metric, r0, ls, k, dbuf, sbuf)
                s = sbuf[0:ls]
                dl = dbuf[(m - 1) * tau:(m - 1) * tau + ls]
                b = np.uint64(k - k0)
                wk = wbuf[0:ls]
                ck = cbuf[0:ls]
                if metric == 1:
                    for t in range(ls):
                        s[t] = max(s[t], dl[t])
                    if mode == PACK:
                        for t in range(ls):
                            wk[t] |= np.uint64(s[t] <= hi) << b
                    else:
                        for t in range(ls):
                            v = s[t]
                            wk[t] |= np.uint64(v < lo) << b
                            ck[t] |= np.uint64((v >= lo) & (v <= hi)) << b
                elif mode == PACK:                   # the last coordinate added in the test
                    for t in range(ls):
                        wk[t] |= np.uint64((s[t] + dl[t]) <= hi) << b
                else:
                    for t in range(ls):
                        v = s[t] + dl[t]
                        wk[t] |= np.uint64(v < lo) << b
                        ck[t] |= np.uint64((v >= lo) & (v <= hi)) << b
            if mode != PACK:
                below = 0
                for t in range(nt):
                    below += popcount(w[t])
                cnt[1] += below
                _take(x, m, tau, metric, r0, nt, k0, c, lo, hi, mode, edges, hist, vals, idx,
                      cnt)
            if mode != HIST:
                _scatter(bits, r0, nt, k0, w)


class PassResult:
    """What a SPLIT or HIST pass returns: ``below`` (the pairs with s < lo), ``n_in`` (those
    in [lo, hi]), ``hist`` (HIST), ``vals``/``idx`` (SPLIT: the collected pairs, in no
    particular order; all of them if ``complete``)."""

    def __init__(self, hist, below, n_in, vals, idx, complete):
        self.hist, self.below, self.n_in = hist, below, n_in
        self.vals, self.idx, self.complete = vals, idx, complete


def row_pass(x, m, tau, metric, kmin, lo, hi, mode, bits, edges=None, cap=0):
    """Run :func:`_rows` over all row blocks on :func:`~._parallel.threads_for` threads; a
    :class:`PassResult` (None for PACK). ``cap``: the pairs each thread may collect (SPLIT)."""
    nv = x.shape[0] - (m - 1) * tau
    nthreads = _parallel.threads_for(nv)
    # one block of all rows below MIN_ROWS: whole diagonals, the longest vectorised loops
    bsize = _BLOCK if nv >= _parallel.MIN_ROWS else nv
    starts = np.arange(0, nv, bsize, dtype=np.int64)
    if edges is None:
        edges = np.zeros(2)
    parts = []
    for t in range(nthreads):
        parts.append(dict(
            starts=np.ascontiguousarray(starts[t::nthreads]),
            hist=np.zeros(edges.shape[0] - 1 if mode == HIST else 1, dtype=np.int64),
            vals=np.empty(cap), idx=np.empty(cap, dtype=np.int64),
            cnt=np.zeros(2, dtype=np.int64)))
    span = bsize + (m - 1) * tau

    def job(p):
        _rows(x, m, tau, metric, kmin, p["starts"], bsize, lo, hi, mode, bits, edges,
              p["hist"], p["vals"], p["idx"], p["cnt"], np.empty(span), np.empty(bsize),
              np.empty(bsize, dtype=np.uint64), np.empty(bsize, dtype=np.uint64))

    _parallel.run(job, [(p,) for p in parts])
    if mode == PACK:
        return None
    got = [int(p["cnt"][0]) for p in parts]
    below = sum(int(p["cnt"][1]) for p in parts)
    if mode == HIST:
        return PassResult(sum(p["hist"] for p in parts), below, sum(got), None, None, True)
    vals = np.concatenate([p["vals"][:min(c, cap)] for p, c in zip(parts, got)])
    idx = np.concatenate([p["idx"][:min(c, cap)] for p, c in zip(parts, got)])
    return PassResult(None, below, sum(got), vals, idx, max(got) <= cap)


def pack_threshold(x, m, tau, metric, kpack, thr, bits) -> None:
    """bits (upper triangle, j − i ≥ kpack) |= [s ≤ thr]."""
    row_pass(x, m, tau, metric, kpack, thr, thr, PACK, bits)
