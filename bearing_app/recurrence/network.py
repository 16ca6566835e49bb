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

Kernel: for each edge (v, u), v < u (the set bits of the upper triangle), |N(v) ∩ N(u)| =
popcount(row_v & row_u) over the nonzero words of row v, minus the LOI bits if the matrix has
them; it is added to t_v and t_u. No dense matrix products: at most K/2 · ⌈N/64⌉ word ANDs, far
fewer when the recurrences of a row cluster (as they do along lines).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import int64, void

from ._bitset import _ALL, _BITS_RO, _ONE, _ZERO, ctz, popcount

__all__ = ["degrees_and_triangles", "clustering", "transitivity"]


@numba.njit(void(_BITS_RO, int64, int64[::1], int64[::1], int64[::1], int64[:, ::1]),
            cache=True, nogil=True)
def _network(bits, n, deg, tri, loi, nz):
    """deg, tri as in the module docstring. Work arrays: loi (the LOI bit of each row) and nz
    (row v: the indices of its nonzero words, terminated by −1), so that each edge ANDs only
    the words where row v has bits (or, when most words in that span are nonzero, the whole
    span in one vectorised loop)."""
    nwords = bits.shape[1]
    for v in range(n):
        loi[v] = int64((bits[v, v >> 6] >> np.uint64(v & 63)) & _ONE)
        c = 0
        k = 0
        for wi in range(nwords):
            w = bits[v, wi]
            if w != _ZERO:
                c += popcount(w)
                nz[v, k] = wi
                k += 1
        nz[v, k] = -1
        deg[v] = c - loi[v]
        tri[v] = 0
    for v in range(n):
        count = 0
        while nz[v, count] >= 0:
            count += 1
        if count == 0:
            continue
        last = nz[v, count - 1]
        dense_row = 2 * count > last - nz[v, 0] + 1
        w0 = (v + 1) >> 6
        for wi in range(w0, nwords):
            word = bits[v, wi]
            if wi == w0:
                word &= _ALL << np.uint64((v + 1) & 63)
            while word != _ZERO:
                u = wi * 64 + ctz(word)
                word &= word - _ONE
                common = 0
                if dense_row:                      # contiguous, vectorised AND + popcount
                    for t in range(nz[v, 0], last + 1):
                        common += popcount(bits[v, t] & bits[u, t])
                else:
                    k = 0
                    while nz[v, k] >= 0:
                        t = nz[v, k]
                        common += popcount(bits[v, t] & bits[u, t])
                        k += 1
                common -= loi[v] + loi[u]          # v and u themselves are not neighbours
                tri[v] += common
                tri[u] += common


def degrees_and_triangles(bits: np.ndarray, n: int):
    """(k, t) with k_v the degree and t_v = (A³)_vv of A = R without its diagonal."""
    deg = np.empty(n, dtype=np.int64)
    tri = np.empty(n, dtype=np.int64)
    loi = np.empty(n, dtype=np.int64)
    nz = np.empty((n, bits.shape[1] + 1), dtype=np.int64)      # ≤ 320 KB at N = 1500
    _network(bits, n, deg, tri, loi, nz)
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
