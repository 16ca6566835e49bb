"""Line histograms and recurrence-time statistics of a bit-set recurrence matrix (docs/rqa.md §2, §3).

All kernels read R (N rows × ⌈N/64⌉ uint64 words, see :mod:`bearing_app.recurrence._bitset`); R is
symmetric, so the runs of a column are the runs of the row with the same index.

* :func:`diagonal_histogram` — P(l), the number of diagonal lines (maximal runs of 1 along
  j − i = const) of length l, over both triangles; the LOI counts only when asked. One pass over
  the rows of the upper triangle: a line starts at (i, j) when R_{i−1,j−1} = 0 and ends when
  R_{i+1,j+1} = 0, both found for 64 columns at a time with shifted words; only start and end
  bits are visited (a run-length table indexed by the offset k = j − i). Lines cut by the border
  count as ordinary lines.
* :func:`vertical_statistics` — in one pass over the rows (= columns):
  P(v) (vertical lines); T1 sums (per column, the recurrent rows r_1 < r_2 < … give
  Σ (r_{k+1} − r_k) = r_last − r_first over n − 1 gaps); T2 sums (restart rows of the runs that
  begin after a 0, i.e. not in row 0: Σ of their differences); and one white-line histogram:
  "rpde" — in R with the main diagonal set to 1, the white runs not touching the top or bottom
  border, histogram of d = run length + 1 (docs/rqa.md §2 RTE); "white" — every white run (maximal
  run of 0) in R, those touching the borders included, histogram of the length (docs/rqa.md §3).
* :func:`diagonal_segments`, :func:`column_segments` — the lines and intervals themselves, as
  (row, column, length): the diagonal ones from the histogram's own pass, the column ones from
  the run finder of the vertical statistics (for :mod:`.structures`).
"""

from __future__ import annotations

import numba
import numpy as np
from numba import boolean, int64, uint64, void

from . import _parallel
from ._bitset import _ALL, _BITS_RO, _ONE, _ZERO, ctz, popcount

__all__ = ["diagonal_histogram", "vertical_statistics", "count_bits", "diagonal_segments",
           "column_segments", "WHITE_RPDE", "WHITE_ALL", "WHITE_NONE", "COLUMN_VERTICAL",
           "COLUMN_GAPS", "COLUMN_RESTARTS", "COLUMN_RPDE", "COLUMN_WHITE"]

_S63 = np.uint64(63)

#: white-line histogram modes of :func:`vertical_statistics` (NONE: no white histogram)
WHITE_RPDE = 0
WHITE_ALL = 1
WHITE_NONE = 2

#: the structures of :func:`column_segments` (docs/rqa.md §2, §3): vertical lines; the gaps
#: between successive recurrent rows (T1); between successive restarts (T2, "crp"); the inner
#: white runs with the LOI set, as d = run + 1 (RTE, "crp"); every white run (T2, RTE, "pyunicorn")
COLUMN_VERTICAL, COLUMN_GAPS, COLUMN_RESTARTS, COLUMN_RPDE, COLUMN_WHITE = range(5)


@numba.njit(int64(int64[:, ::1], int64, int64, int64, int64), cache=True, nogil=True)
def _put(seg, found, row, col, length):
    """Write a segment at index ``found`` if seg has room; return found + 1."""
    if found < seg.shape[0]:
        seg[found, 0] = row
        seg[found, 1] = col
        seg[found, 2] = length
    return found + 1


@numba.njit(int64(_BITS_RO, int64, boolean, int64[::1], int64[::1], int64, int64[:, ::1]),
            cache=True, nogil=True)
def _diagonal_hist(bits, n, include_loi, hist, start, lmin, seg):
    """P(l) into hist; the lines of length ≥ lmin of the upper triangle and the LOI are also
    written to seg (row, column, length of their first point) while it has room. Returns how
    many such lines there are (the mirror images of the off-LOI lines not counted)."""
    nwords = bits.shape[1]
    found = 0
    for i in range(n - 1):
        w0 = (i + 1) >> 6
        for wi in range(w0, nwords):
            cur = bits[i, wi]
            if wi == w0:
                cur &= _ALL << np.uint64((i + 1) & 63)          # columns j > i only
            if cur == _ZERO:
                continue
            prev = _ZERO                                         # bit j: R[i-1, j-1]
            if i > 0:
                prev = bits[i - 1, wi] << _ONE
                if wi > 0:
                    prev |= bits[i - 1, wi - 1] >> _S63
            nxt = bits[i + 1, wi] >> _ONE                        # bit j: R[i+1, j+1]
            if wi + 1 < nwords:
                nxt |= bits[i + 1, wi + 1] << _S63
            starts = cur & ~prev
            ends = cur & ~nxt
            events = starts | ends
            while events != _ZERO:
                b = ctz(events)
                bit = _ONE << np.uint64(b)
                events &= events - _ONE
                k = wi * 64 + b - i
                if starts & bit:
                    start[k] = i
                if ends & bit:
                    length = i - start[k] + 1
                    hist[length] += 2                             # and its mirror image
                    if length >= lmin:
                        found = _put(seg, found, start[k], start[k] + k, length)
    if include_loi:
        run = 0
        for i in range(n + 1):
            if i < n and (bits[i, i >> 6] >> np.uint64(i & 63)) & _ONE:
                run += 1
            elif run:
                hist[run] += 1
                if run >= lmin:
                    found = _put(seg, found, i - run, i - run, run)
                run = 0
    return found


def diagonal_histogram(bits: np.ndarray, n: int, include_loi: bool) -> np.ndarray:
    """P(l) for l = 0..N (P(0) = 0) of an N×N symmetric bit-set matrix."""
    hist = np.zeros(n + 1, dtype=np.int64)
    _diagonal_hist(bits, n, include_loi, hist, np.zeros(n, dtype=np.int64), n + 1, _NO_SEGMENTS)
    return hist


_NO_SEGMENTS = np.zeros((0, 3), dtype=np.int64)


@numba.njit(uint64(_BITS_RO, int64, int64, int64), cache=True, nogil=True)
def _word(bits, i, wi, force):
    """Word wi of row i, with bit ``force`` set when force ≥ 0; 0 past the last word."""
    if wi >= bits.shape[1]:
        return _ZERO
    w = bits[i, wi]
    if force >= 0 and (force >> 6) == wi:
        w |= _ONE << np.uint64(force & 63)
    return w


@numba.njit(int64(_BITS_RO, int64, int64, int64[::1], int64[::1]), cache=True, nogil=True)
def _row_runs(bits, i, force, rs, re):
    """Runs of 1 in row i (bit ``force`` set if ≥ 0): starts in rs, inclusive ends in re."""
    ns = 0
    ne = 0
    carry = _ZERO                      # bit 63 of the previous word
    cur = _word(bits, i, 0, force)
    for wi in range(bits.shape[1]):
        nxt = _word(bits, i, wi + 1, force)
        if cur != _ZERO:
            starts = cur & ~((cur << _ONE) | carry)
            ends = cur & ~((cur >> _ONE) | (nxt << _S63))
            while starts != _ZERO:
                rs[ns] = wi * 64 + ctz(starts)
                starts &= starts - _ONE
                ns += 1
            while ends != _ZERO:
                re[ne] = wi * 64 + ctz(ends)
                ends &= ends - _ONE
                ne += 1
        carry = cur >> _S63
        cur = nxt
    return ns


@numba.njit(void(_BITS_RO, int64, int64, int64, int64, int64[::1], int64[::1], int64[::1],
                 int64[::1], int64[::1]), cache=True, nogil=True)
def _vertical(bits, n, r0, r1, white_mode, vhist, whist, sums, rs, re):
    """Rows (= columns) r0..r1−1; sums = [T1 gap sum, T1 gap count, T2 restart-gap sum, T2
    restart-gap count]."""
    for i in range(r0, r1):
        nr = _row_runs(bits, i, -1, rs, re)
        if nr > 0:
            count = 0
            for r in range(nr):
                length = re[r] - rs[r] + 1
                vhist[length] += 1
                count += length
            sums[0] += re[nr - 1] - rs[0]
            sums[1] += count - 1
            first = 0 if rs[0] > 0 else 1            # a run starting in row 0 is no restart
            if nr - first >= 1:
                sums[2] += rs[nr - 1] - rs[first]
                sums[3] += nr - first - 1
        if white_mode == WHITE_ALL:
            if nr == 0:
                whist[n] += 1
            else:
                if rs[0] > 0:
                    whist[rs[0]] += 1
                for r in range(nr - 1):
                    whist[rs[r + 1] - re[r] - 1] += 1
                if re[nr - 1] < n - 1:
                    whist[n - 1 - re[nr - 1]] += 1
        elif white_mode == WHITE_RPDE:
            nr = _row_runs(bits, i, i, rs, re)       # main diagonal set to 1
            for r in range(nr - 1):                   # inner white runs: d = length + 1
                whist[rs[r + 1] - re[r]] += 1


@numba.njit(int64(_BITS_RO, int64, int64, int64, int64[:, ::1], int64[::1], int64[::1]),
            cache=True, nogil=True)
def _column_segments(bits, n, kind, min_length, seg, rs, re):
    """The column structures of :data:`COLUMN_KINDS` ``kind`` with length ≥ min_length, found
    by the run finder of :func:`_vertical` (:func:`_row_runs`; row i's runs are column i's):
    written to seg (row, column, length) while it has room. Returns how many there are."""
    found = 0
    for i in range(n):
        nr = _row_runs(bits, i, i if kind == COLUMN_RPDE else -1, rs, re)
        if kind == COLUMN_VERTICAL:
            for r in range(nr):
                if re[r] - rs[r] + 1 >= min_length:
                    found = _put(seg, found, rs[r], i, re[r] - rs[r] + 1)
        elif kind == COLUMN_GAPS:                    # successive recurrent rows (T1)
            for r in range(nr):
                if min_length <= 1:
                    for row in range(rs[r], re[r]):
                        found = _put(seg, found, row, i, 1)
                if r + 1 < nr and rs[r + 1] - re[r] >= min_length:
                    found = _put(seg, found, re[r], i, rs[r + 1] - re[r])
        elif kind == COLUMN_RESTARTS:                # successive restarts (T2, "crp")
            first = 0 if nr == 0 or rs[0] > 0 else 1
            for r in range(first, nr - 1):
                if rs[r + 1] - rs[r] >= min_length:
                    found = _put(seg, found, rs[r], i, rs[r + 1] - rs[r])
        elif kind == COLUMN_RPDE:                    # inner white runs, LOI set (RTE, "crp")
            for r in range(nr - 1):
                if rs[r + 1] - re[r] >= min_length:
                    found = _put(seg, found, re[r], i, rs[r + 1] - re[r])
        else:                                        # every white run (T2, RTE "pyunicorn")
            lo = 0
            for r in range(nr + 1):
                hi = rs[r] if r < nr else n
                if hi - lo >= max(min_length, 1):
                    found = _put(seg, found, lo, i, hi - lo)
                if r < nr:
                    lo = re[r] + 1
    return found


def column_segments(bits: np.ndarray, n: int, kind: int, min_length: int) -> np.ndarray:
    """The (row, column, length) rows of :func:`_column_segments`, all of them (two passes:
    count, then write)."""
    rs, re = np.empty(n // 2 + 1, dtype=np.int64), np.empty(n // 2 + 1, dtype=np.int64)
    count = _column_segments(bits, n, kind, min_length, _NO_SEGMENTS, rs, re)
    seg = np.empty((count, 3), dtype=np.int64)
    _column_segments(bits, n, kind, min_length, seg, rs, re)
    return seg


def diagonal_segments(bits: np.ndarray, n: int, include_loi: bool, lmin: int) -> np.ndarray:
    """The (row, column, length) of the first point of every diagonal line of length ≥ lmin
    found by the histogram's own pass (:func:`_diagonal_hist`): the upper triangle's lines,
    then the LOI's if included. Mirror images are not repeated."""
    hist = np.zeros(n + 1, dtype=np.int64)
    count = _diagonal_hist(bits, n, include_loi, hist, np.zeros(n, dtype=np.int64), lmin,
                           _NO_SEGMENTS)
    seg = np.empty((count, 3), dtype=np.int64)
    hist[:] = 0
    _diagonal_hist(bits, n, include_loi, hist, np.zeros(n, dtype=np.int64), lmin, seg)
    return seg


def vertical_statistics(bits: np.ndarray, n: int, white_mode: int):
    """(P(v), white histogram, [T1 sum, T1 count, T2 sum, T2 count]) of a symmetric bit-set R.

    The rows are independent: with threads (:mod:`._parallel`) each takes a contiguous range
    and its own histograms, added as integers afterwards (the same result for any count)."""
    nthreads = _parallel.threads_for(n)
    cuts = [n * t // nthreads for t in range(nthreads + 1)]
    parts = [(cuts[t], cuts[t + 1], np.zeros(n + 1, dtype=np.int64),
              np.zeros(n + 2, dtype=np.int64), np.zeros(4, dtype=np.int64))
             for t in range(nthreads)]

    def job(r0, r1, vhist, whist, sums):
        _vertical(bits, n, r0, r1, white_mode, vhist, whist, sums,
                  np.empty(n // 2 + 1, dtype=np.int64), np.empty(n // 2 + 1, dtype=np.int64))

    _parallel.run(job, parts)
    vhist, whist, sums = parts[0][2:]
    for part in parts[1:]:
        vhist += part[2]
        whist += part[3]
        sums += part[4]
    return vhist, whist, sums


@numba.njit(int64(_BITS_RO), cache=True, nogil=True)
def _count_bits(bits):
    c = 0
    for i in range(bits.shape[0]):
        for wi in range(bits.shape[1]):
            c += popcount(bits[i, wi])
    return c


def count_bits(bits: np.ndarray) -> int:
    """K = the set bits of a bit-set (no temporary array: ``np.bitwise_count`` would allocate
    one byte per word)."""
    return int(_count_bits(bits))
