"""Recurrence-network quantities: degrees and closed 3-walks (docs/rqa.md §2 Clust/Trans, §3).

The recurrence network has adjacency A = R with a zero diagonal (R^w for "crp", R − I for
"pyunicorn"). Everything the two clustering measures need is

* k_v = Σ_u A_uv (degree) and
* t_v = (A³)_vv = Σ_{u ∈ N(v)} |N(v) ∩ N(u)| (twice the number of triangles through v),

from which (Python, :func:`clustering` and :func:`transitivity`):

* "crp"  Clust = mean over the nodes with k_v ≥ 2 of t_v / (k_v(k_v − 1)); NaN if none;
          Trans = Σ t_v / Σ_v k_v²  (crqa's denominator Σ_ij (A²)_ij = Σ_v k_v²);
* "pyunicorn" Clust = (1/N) Σ_v C_v with C_v = 0 where k_v < 2 (igraph's local transitivity
          with NaN → 0, then the mean); Trans = Σ t_v / Σ_v k_v(k_v − 1) (igraph's
          transitivity_undirected: 3 × triangles / connected triples).
  Undefined ratios are NaN.

Kernel (:func:`_triangles`): for each edge (v, u), v < u (the set bits of the upper triangle),
|N(v) ∩ N(u)| = popcount(row_v & row_u) over the nonzero words of row v, minus the LOI bits if
the matrix has them; it is added to t_v and t_u. Only the nonzero words of row v are visited
(or, when most words of its span are nonzero, the whole span in one vectorised loop): at most
K/2 · ⌈N/64⌉ word ANDs (docs/rqa.md §6: O(RR·N³/128)), far fewer when the recurrences of a row
cluster along lines. Rows are dealt to threads (:mod:`._parallel`) in chunks of 64
consecutive rows (neighbouring rows share most of their neighbours' rows in cache); each
thread adds into its own t, and the parts are summed as integers: the same result for any
number of threads. (ANDing only the words right of v and splitting the count at u also gives
every triangle, with half the words; measured here it was 1.3× slower, its loops being
shorter and more often on the sparse path.)
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import int64, void

from . import _parallel
from ._bitset import _ALL, _BITS_RO, _ONE, _ZERO, ctz, popcount

__all__ = ["degrees_and_triangles", "clustering", "transitivity"]

_CHUNK = 64


@numba.njit(void(_BITS_RO, int64, int64[::1], int64[::1]), cache=True, nogil=True)
def _degrees(bits, n, deg, loi):
    """deg[v] = the set bits of row v without its LOI bit; loi[v] = that bit."""
    for v in range(n):
        loi[v] = int64((bits[v, v >> 6] >> np.uint64(v & 63)) & _ONE)
        c = 0
        for wi in range(bits.shape[1]):
            c += popcount(bits[v, wi])
        deg[v] = c - loi[v]


@numba.njit(void(_BITS_RO, int64, int64[::1], int64[::1], int64[::1]), cache=True, nogil=True)
def _row_triangles(bits, v, loi, tri, nz):
    """The edges (v, u), u > v: common = |N(v) ∩ N(u)| added to t_v and t_u."""
    nwords = bits.shape[1]
    k = 0
    for wi in range(nwords):
        if bits[v, wi] != _ZERO:
            nz[k] = wi
            k += 1
    if k == 0:
        return
    first = nz[0]
    last = nz[k - 1]
    dense = 2 * k > last - first + 1
    w0 = (v + 1) >> 6
    for wi in range(w0, nwords):
        word = bits[v, wi]
        if wi == w0:
            word &= _ALL << np.uint64((v + 1) & 63)
        while word != _ZERO:
            u = wi * 64 + ctz(word)
            word &= word - _ONE
            common = 0
            if dense:                          # contiguous, vectorised AND + popcount
                for t in range(first, last + 1):
                    common += popcount(bits[v, t] & bits[u, t])
            else:
                for f in range(k):
                    common += popcount(bits[v, nz[f]] & bits[u, nz[f]])
            common -= loi[v] + loi[u]          # v and u themselves are not neighbours
            tri[v] += common
            tri[u] += common


@numba.njit(void(_BITS_RO, int64, int64[::1], int64[::1], int64[::1], int64[::1]), cache=True,
            nogil=True)
def _triangles(bits, n, chunks, loi, tri, nz):
    """tri[x] += the closed 3-walks through x found from the rows of the chunks (64 rows each)."""
    for ci in range(chunks.shape[0]):
        for v in range(chunks[ci], min(chunks[ci] + _CHUNK, n)):
            _row_triangles(bits, v, loi, tri, nz)


def degrees_and_triangles(bits: np.ndarray, n: int):
    """(k, t) with k_v the degree and t_v = (A³)_vv of A = R without its diagonal."""
    deg = np.empty(n, dtype=np.int64)
    loi = np.empty(n, dtype=np.int64)
    _degrees(bits, n, deg, loi)
    nthreads = _parallel.threads_for(n)
    chunks = np.arange(0, n, _CHUNK, dtype=np.int64)
    parts = [(np.ascontiguousarray(chunks[t::nthreads]), np.zeros(n, dtype=np.int64))
             for t in range(nthreads)]

    def job(ch, tri):
        _triangles(bits, n, ch, loi, tri, np.empty(bits.shape[1] + 1, dtype=np.int64))

    _parallel.run(job, parts)
    tri = parts[0][1]
    for _, more in parts[1:]:
        tri += more
    return deg, tri


def clustering(deg: np.ndarray, tri: np.ndarray, rule: str) -> float:
    """Global clustering coefficient (see the module docstring for the two rules)."""
    ok = deg >= 2
    local = tri[ok] / (deg[ok] * (deg[ok] - 1.0))
    if rule == "mean_degree_ge_2":
        return float(local.mean()) if local.size else math.nan
    return float(local.sum() / deg.shape[0])


def transitivity(deg: np.ndarray, tri: np.ndarray, rule: str) -> float:
    """tr A³ over Σ k² ("sum_k_squared") or over Σ k(k − 1) ("connected_triples"); NaN if 0."""
    num = int(tri.sum())
    den = int((deg * deg).sum()) if rule == "sum_k_squared" else int((deg * (deg - 1)).sum())
    return num / den if den else math.nan
