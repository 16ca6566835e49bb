"""Recurrence matrices R^w as bit-sets: the front ends and the bit-set kernels (docs/rqa.md §1).

Definitions (docs/rqa.md §1; the convention's rules in :mod:`bearing_app.recurrence.conventions`):

* distance between delay vectors v_i, v_j: Euclidean, maximum norm or Manhattan, summed in a
  fixed order (:mod:`._distances`);
* fixed ε: R_ij = [d_ij < ε] ("crp" and "pyunicorn");
* fixed recurrence rate q: ε = the ⌈q·M⌉-th smallest pair distance ("crp", then d ≤ ε) or
  sorted(all N² distances)[int(q·(N² − 1))] ("pyunicorn", then d < ε), selected exactly
  without storing the distances (:mod:`._rate_select`);
* Theiler window w: R^w_ij = 0 for |i − j| < w ("pyunicorn" keeps the LOI).

R is a bit-set: N rows × ⌈N/64⌉ uint64 words (bit j of row i = R_ij, :mod:`._bitset`), 288 KB
at N = 1500; the N×N bool ``RecurrenceMatrix.matrix`` is unpacked only when asked for. The
passes fill the upper triangle; :func:`symmetrize` mirrors it and :func:`_set_loi` adds the LOI.

The public front ends (:func:`recurrence_matrix`, :func:`matrix_from_dense`, and
:func:`bearing_app.recurrence.measures.rqa`) validate their inputs once; :func:`build_matrix`
and :func:`build_bits` below them, and the kernels, validate nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numba
import numpy as np
from numba import int64, types, uint8, uint32, uint64, void

from . import _parallel
from ._bitset import _BITS_RO, _ONE, _ZERO, _clear_band, ctz, transpose64
from ._distances import METRIC_CODE, _sq_bound, _test_threshold
from ._rate_select import _rate_bits
from ._rowpass import pack_threshold
from .lines import count_bits
from .._validation import check_choice, check_finite_array, check_int
from .conventions import METRICS, Convention, as_convention
from .embedding import check_embedding, zscore
from .settings import check_theiler
from .thresholds import FixedThreshold, Threshold, as_threshold

__all__ = [
    "RecurrenceMatrix",
    "recurrence_matrix",
    "METRICS",
]

_DENSE_RO = types.Array(uint8, 2, "C", readonly=True)


# ----------------------------------------------------------------------------------------------
# Kernels
# ----------------------------------------------------------------------------------------------


@numba.njit(void(uint64[:, ::1], int64, int64[::1]), cache=True, nogil=True)
def _symmetrize(bits, nv, groups):
    """R |= Rᵀ for the word columns of the given groups (8 consecutive words each), by 64×64
    block transposes of the upper triangle into the lower one.

    A group's blocks are taken one row of blocks at a time, so the 8 words it writes in a row
    share one cache line and the 8 × 64 rows it reads stay in cache. Only the words at or right
    of a row's own block are read and only those at or left of it written (the diagonal block
    by its own step), so groups can run in parallel."""
    nwords = bits.shape[1]
    blk = np.empty(64, dtype=np.uint64)
    for g in range(groups.shape[0]):
        b0 = groups[g]
        b1 = min(b0 + 8, nwords)
        for bj in range(b0, nwords):
            for bi in range(b0, min(b1, bj + 1)):
                for r in range(64):
                    row = bi * 64 + r
                    blk[r] = bits[row, bj] if row < nv else _ZERO
                transpose64(blk)
                for r in range(64):
                    row = bj * 64 + r
                    if row < nv:
                        bits[row, bi] |= blk[r]


def symmetrize(bits: np.ndarray, nv: int) -> None:
    """R |= Rᵀ (the upper triangle mirrored), on :func:`~._parallel.threads_for` threads."""
    groups = np.arange(0, bits.shape[1], 8, dtype=np.int64)
    nthreads = _parallel.threads_for(nv)
    _parallel.run(lambda g: _symmetrize(bits, nv, g),
                  [(np.ascontiguousarray(groups[t::nthreads]),) for t in range(nthreads)])


@numba.njit(void(uint64[:, ::1], int64), cache=True, nogil=True)
def _set_loi(bits, n):
    for i in range(n):
        bits[i, i >> 6] |= _ONE << np.uint64(i & 63)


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
# The matrix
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

    def window(self, r0: int, r1: int, c0: int, c1: int) -> np.ndarray:
        """R[r0:r1, c0:c1] as a bool array, unpacked from those rows and words of the bit-set
        only: a zoomed-in view of a large plot without the N×N array."""
        r0, c0 = check_int("r0", r0, 0, self.n - 1), check_int("c0", c0, 0, self.n - 1)
        r1, c1 = check_int("r1", r1, r0 + 1, self.n), check_int("c1", c1, c0 + 1, self.n)
        w0 = c0 // 64
        words = np.ascontiguousarray(self.bits[r0:r1, w0:-(-c1 // 64)], dtype="<u8")
        flat = np.unpackbits(words.view(np.uint8), axis=1, bitorder="little")
        return flat[:, c0 - 64 * w0:c1 - 64 * w0].view(np.bool_)

    @property
    def recurrence_count(self) -> int:
        """K = ΣR (both triangles, the LOI if present)."""
        return count_bits(self.bits)

    def __array__(self, dtype=None, copy=None):
        return self.matrix if dtype is None else self.matrix.astype(dtype)


def block_density(matrix, max_px: int, window=None) -> tuple[np.ndarray, int]:
    """A coarse picture of R for display: the fraction of recurrent pairs in each f×f block,
    f = ⌈N / max_px⌉, border blocks normalised by their true size (so the picture keeps the
    density of the full plot). Returns (k×k float64 array, row 0 = i = 0; f).

    ``matrix``: a :class:`RecurrenceMatrix` (blocks counted from the bit-set, no N×N array:
    2.7 ms at N = 1500 against 6 ms for unpacking and summing) or a 0/1 array.
    ``window`` (r0, r1, c0, c1): the picture of R[r0:r1, c0:c1] only, f = ⌈longer side /
    max_px⌉ (a zoomed-in view: one pixel per pair once the window is ≤ max_px wide)."""
    bitset = isinstance(matrix, RecurrenceMatrix)
    n = matrix.n if bitset else np.asarray(matrix).shape[0]
    max_px = check_int("max_px", max_px, 1)
    if window is not None:
        return _window_density(matrix, n, max_px, *window)
    f = max(1, math.ceil(n / max_px))
    if f == 1:
        return np.asarray(matrix.matrix if bitset else matrix, dtype=np.float64), 1
    k = math.ceil(n / f)
    sums = matrix.block_counts(f) if bitset else _block_sums(np.asarray(matrix), f, k)
    sizes = np.full(k, f, dtype=np.float64)
    sizes[-1] = n - (k - 1) * f
    return sums / np.outer(sizes, sizes), f


def _window_density(matrix, n: int, max_px: int, r0, r1, c0, c1) -> tuple[np.ndarray, int]:
    if isinstance(matrix, RecurrenceMatrix):
        sub = matrix.window(r0, r1, c0, c1)
    else:
        r0, c0 = check_int("r0", r0, 0, n - 1), check_int("c0", c0, 0, n - 1)
        r1, c1 = check_int("r1", r1, r0 + 1, n), check_int("c1", c1, c0 + 1, n)
        sub = np.asarray(matrix)[r0:r1, c0:c1]
    h, w = sub.shape
    f = max(1, math.ceil(max(h, w) / max_px))
    if f == 1:
        return np.asarray(sub, dtype=np.float64), 1
    kh, kw = -(-h // f), -(-w // f)
    padded = np.zeros((kh * f, kw * f), dtype=np.uint32)
    padded[:h, :w] = sub
    sums = padded.reshape(kh, f, kw, f).sum(axis=(1, 3))
    rows = np.minimum(f, h - f * np.arange(kh)).astype(np.float64)
    cols = np.minimum(f, w - f * np.arange(kw)).astype(np.float64)
    return sums / np.outer(rows, cols), f


def _block_sums(m: np.ndarray, f: int, k: int) -> np.ndarray:
    """The recurrent pairs per f×f block of a dense 0/1 matrix (k blocks per side)."""
    n = m.shape[0]
    u8 = m.view(np.uint8) if m.dtype == np.bool_ else m.astype(np.uint8)
    if k * f != n:
        u8 = np.pad(u8, ((0, k * f - n), (0, k * f - n)))
    # f strided slices per axis (numpy's reductions over a short axis are ~10× slower)
    cols = np.zeros((k * f, k), dtype=np.uint32)
    for r in range(f):
        cols += u8[:, r::f]
    sums = np.zeros((k, k), dtype=np.uint32)
    for r in range(f):
        sums += cols[r::f, :]
    return sums


# ----------------------------------------------------------------------------------------------
# Validation (the front ends)
# ----------------------------------------------------------------------------------------------


def _check_metric(metric) -> str:
    return check_choice("metric", metric, METRICS)


def prepare_series(x, m, tau, normalize, convention: Convention):
    """Validate x, m, τ; z-score if asked (None → convention default). Returns (x, m, τ, N, z)."""
    x = check_finite_array("x", x)
    m, tau, n_vec = check_embedding(x.shape[0], m, tau)
    if normalize is not None and not isinstance(normalize, (bool, np.bool_)):
        raise ValueError(f"normalize = {normalize!r} must be None, True or False")
    x, normalize = normalize_series(x, normalize, convention)
    return x, m, tau, n_vec, normalize


def normalize_series(x: np.ndarray, normalize, convention: Convention):
    """(x, z): x z-scored if ``normalize`` (None → the convention's default) says so; z the
    bool applied. ``normalize`` must already be None, True or False; x finite float64 (a
    constant x cannot be z-scored: ValueError)."""
    normalize = convention.zscore if normalize is None else bool(normalize)
    if normalize:
        x = zscore(x, convention.zscore_ddof)
    return x, normalize


def check_span(x: np.ndarray, m: int, metric_name: str) -> None:
    """Raise ValueError if the distances of the prepared series would overflow float64."""
    if not math.isfinite(_sq_bound(x, m, METRIC_CODE[metric_name])):
        raise ValueError("x spans too wide a range: distances between delay vectors overflow "
                         "float64 (normalize the series)")


# ----------------------------------------------------------------------------------------------
# Builders (no validation: the inputs are prepared and checked by a front end)
# ----------------------------------------------------------------------------------------------


def build_bits(x, m, tau, threshold: Threshold, metric_name: str, w: int, conv: Convention):
    """(bits, ε) of R^w for a prepared series (validated, z-scored if asked, span checked)."""
    metric = METRIC_CODE[metric_name]
    nv = x.shape[0] - (m - 1) * tau
    if isinstance(threshold, FixedThreshold):
        eps = threshold.eps
        thr = _test_threshold(eps, metric, conv.eps_strict)
        bits = np.zeros((nv, (nv + 63) // 64), dtype=np.uint64)
        pack_threshold(x, m, tau, metric, max(w, 1), thr, bits)
    else:
        bits, eps, thr = _rate_bits(x, m, tau, metric, w, threshold.rate, conv)
    symmetrize(bits, nv)
    if (w == 0 or conv.loi == "always") and thr >= 0.0:      # d_ii = 0 passes the test
        _set_loi(bits, nv)
    return bits, float(eps)


def build_matrix(x, m: int, tau: int, threshold: Threshold, metric_name: str, w: int,
                 conv: Convention, normalize: bool) -> RecurrenceMatrix:
    """The :class:`RecurrenceMatrix` of a prepared series; ``normalize`` is recorded only."""
    bits, eps = build_bits(x, m, tau, threshold, metric_name, w, conv)
    bits.flags.writeable = False
    return RecurrenceMatrix(bits=bits, n=bits.shape[0], eps=eps, m=m, tau=tau,
                            threshold=threshold, metric=metric_name, theiler=w, convention=conv,
                            normalize=normalize)


# ----------------------------------------------------------------------------------------------
# Front ends
# ----------------------------------------------------------------------------------------------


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
    check_span(x, m, metric)
    return build_matrix(x, m, tau, threshold, metric, w, conv, normalize)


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
