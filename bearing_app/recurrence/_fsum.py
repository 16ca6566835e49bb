"""The correctly rounded sum of a float64 array in numba (private): what ``math.fsum`` returns,
bit for bit, without building a Python list (docs/rqa.md §1, the z-score)."""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import float64

from ._distances import _X

__all__ = ["exact_sum"]

#: Partials kept by :func:`_fsum`: non-overlapping doubles span at most 2098 bits, 53 each.
_PARTIALS = 64


def exact_sum(a: np.ndarray) -> float:
    """The correctly rounded sum of a float64 array, ``math.fsum``'s value; inf if it
    overflows (or the array holds ±inf), NaN for NaN in it."""
    a = np.ascontiguousarray(a, dtype=np.float64)
    got = _fsum(a)
    if math.isnan(got):                             # the kernel could not answer
        if not np.all(np.isfinite(a)):
            return float(np.sum(a))                 # inf or NaN, as numpy's sum says
        return math.fsum(a.tolist())
    return got


@numba.njit(float64(_X), cache=True, nogil=True)
def _fsum(x):
    """CPython's ``math.fsum`` (Modules/mathmodule.c): Shewchuk's exact partials, then their
    sum from the top, stopped when it becomes inexact, with the half-even correction across
    partials. inf if the partial sums of the finite x overflow; NaN when it cannot answer
    (±inf or NaN in x, or more partials than it keeps, which doubles cannot need)."""
    p = np.empty(_PARTIALS)
    n = 0
    for k in range(x.shape[0]):
        v = x[k]
        if not math.isfinite(v):
            return math.nan
        i = 0
        for j in range(n):
            y = p[j]
            if abs(v) < abs(y):
                v, y = y, v
            hi = v + y
            lo = y - (hi - v)
            if lo != 0.0:
                p[i] = lo
                i += 1
            v = hi
        n = i
        if v != 0.0:
            if not math.isfinite(v):
                return math.inf                     # the partial sums overflow
            if n == p.shape[0]:
                return math.nan
            p[n] = v
            n += 1
    hi = 0.0
    lo = 0.0
    if n > 0:
        n -= 1
        hi = p[n]
        while n > 0:
            v = hi
            n -= 1
            y = p[n]
            hi = v + y
            lo = y - (hi - v)
            if lo != 0.0:
                break
        if n > 0 and ((lo < 0.0 and p[n - 1] < 0.0) or (lo > 0.0 and p[n - 1] > 0.0)):
            y = lo * 2.0
            v = hi + y
            if y == v - hi:
                hi = v
    return hi
