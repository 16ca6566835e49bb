"""Bit-set primitives for the recurrence kernels (private).

A recurrence matrix is stored as N rows × ⌈N/64⌉ uint64 words; bit j of row i (bit j % 64 of
word j // 64, least significant first) is R_ij. Bits past column N − 1 are always 0.

* ``_ONE``, ``_ZERO``, ``_ALL`` — the uint64 words 1, 0 and all ones; ``_BITS_RO`` — the numba
  type of a read-only bit-set (kernels take the caller's read-only arrays without copying).
  Defined here once for every kernel module.
* :func:`popcount` — SWAR population count (LLVM turns the pattern into ``popcnt`` /
  ``vpopcntq`` where the CPU has them).
* :func:`ctz` — index of the lowest set bit, as popcount((x & −x) − 1) (64 for x = 0).
* :func:`transpose64` — in-place transpose of a 64×64 bit block (Hacker's Delight §7-3, for
  least-significant-first columns).
* :func:`_clear_band` — clear the Theiler band 0 < |i − j| < w of a bit-set (used by the
  fixed-rate selection and by the matrix front end alike, hence here, below both).
"""

from __future__ import annotations

import numba
import numpy as np
from numba import int64, types, uint64, void

_M1 = np.uint64(0x5555555555555555)
_M2 = np.uint64(0x3333333333333333)
_M4 = np.uint64(0x0F0F0F0F0F0F0F0F)
_H01 = np.uint64(0x0101010101010101)
_ONE = np.uint64(1)
_ZERO = np.uint64(0)
_ALL = ~np.uint64(0)
_BITS_RO = types.Array(uint64, 2, "C", readonly=True)


@numba.njit(int64(uint64), cache=True, nogil=True)
def popcount(v):
    v = v - ((v >> _ONE) & _M1)
    v = (v & _M2) + ((v >> np.uint64(2)) & _M2)
    v = (v + (v >> np.uint64(4))) & _M4
    return int64((v * _H01) >> np.uint64(56))


@numba.njit(int64(uint64), cache=True, nogil=True)
def ctz(v):
    return popcount((v & (~v + _ONE)) - _ONE)


@numba.njit(void(uint64[::1]), cache=True, nogil=True)
def transpose64(a):
    """a[i] bit j ↔ a[j] bit i, for a block of 64 words."""
    j = 32
    mask = np.uint64(0x00000000FFFFFFFF)
    while j != 0:
        sj = np.uint64(j)
        k = 0
        while k < 64:
            t = ((a[k] >> sj) ^ a[k + j]) & mask
            a[k] ^= t << sj
            a[k + j] ^= t
            k = (k + j + 1) & ~j
        j >>= 1
        mask ^= mask << np.uint64(j)


@numba.njit(void(uint64[:, ::1], int64, int64), cache=True, nogil=True)
def _clear_band(bits, n, w):
    """Clear 0 < |i − j| < w (the LOI is left as it is)."""
    for i in range(n):
        for j in range(max(0, i - w + 1), min(n, i + w)):
            if j != i:
                bits[i, j >> 6] &= ~(_ONE << np.uint64(j & 63))
