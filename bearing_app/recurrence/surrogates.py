"""Surrogate series: iterative amplitude-adjusted Fourier transform (iAAFT), docs/rqa.md §5.

An iAAFT surrogate (Schreiber & Schmitz, Phys. Rev. Lett. 77, 635, 1996) has exactly the values
of the original series (the sorted arrays are identical) and nearly its power spectrum, with
everything else randomised. A quantity of the original outside the range of its surrogates is
therefore more than the linear correlations and the value distribution can explain: nonlinear
structure.

Algorithm, per surrogate: start from a random permutation of x; repeat (1) replace the Fourier
amplitudes by those of x, keeping the phases, (2) rank-order: give the values of x the ranks of
the result (equal values ranked by position, a stable sort). Stop when the ranks no longer
change (a fixed point) or after ``max_iter`` rounds; the surrogate returned is the rank-ordered
series of the last round, so its values are always exactly those of x and only its spectrum
carries the remaining error. Why no rule for cycles: a deterministic map of rank orders could
end in a cycle that never reaches a fixed point, but none was seen (docs/rqa.md §5: 437
surrogates of 22 windows of the default sweep, each to an exact fixed point in 33–1066
rounds), so the rule stays Schreiber & Schmitz's; ``max_iter`` bounds the rounds either way.

The surrogates are iterated in blocks of rows, one block per thread (NumPy's FFT and sort and
the numba kernels release the GIL; rows are independent, so the split does not change a bit),
each block as one array: one batched real FFT each way per round, written into buffers made
once, and rows that have converged drop out. The rank-ordering is one SIMD sort of float64 keys
per row: each value with the lowest mantissa bits replaced by its position, so the sorted keys
carry the order and the positions in one array (NumPy's argsort of float64 is ≈ 3× slower);
keys whose other bits are equal (values a few ulps apart) are then put in order of their values,
so the order is exactly the stable argsort's. Seeded through :class:`numpy.random.Generator`, so
the same ``seed`` gives the same surrogates bit for bit.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import boolean, float64, int64

from .._validation import check_finite_array, check_int
from .._priority import checkpoint
from ._parallel import get_threads, run
from .settings import SURROGATE_SPECS

__all__ = ["iaaft", "check_seed", "check_surrogate_count", "spectrum_error"]


def check_seed(seed) -> int:
    """A seed: an integer in [0, 2**63 − 1]."""
    return SURROGATE_SPECS["seed"].check("seed", seed)


def check_surrogate_count(name: str, n) -> int:
    return SURROGATE_SPECS["n_surrogates"].check(name, n)


def iaaft(x, n_surrogates: int = 19, *, seed: int = 0, max_iter: int = 1000,
          threads: int | None = None) -> np.ndarray:
    """``n_surrogates`` iAAFT surrogates of the 1-D series ``x``, as an (S, n) float64 array.

    Parameters
    ----------
    x : finite 1-D series, at least 4 values, not constant
    n_surrogates : S, 0 … 10 000 (0 gives an empty (0, n) array)
    seed : integer in [0, 2**63 − 1]; the same seed gives the same surrogates
    max_iter : rounds of amplitude adjustment at most, 1 … 100 000 (a surrogate reaches its fixed
        point in a few dozen to several hundred rounds; one that has not is still value-exact)
    threads : threads to iterate blocks of surrogates in, 1 … 64 (None: one per core, as
        :func:`~bearing_app.recurrence._parallel.get_threads`); the result does not depend on it.
        A caller that is itself one of several workers passes 1.
    """
    x = check_finite_array("x", x, min_len=4)
    n_sur = check_surrogate_count("n_surrogates", n_surrogates)
    seed = check_seed(seed)
    max_iter = SURROGATE_SPECS["max_iter"].check("max_iter", max_iter)
    threads = get_threads() if threads is None else check_int("threads", threads, 1, 64)
    if np.all(x == x[0]):
        raise ValueError("x is constant: a surrogate of a constant series is the series itself")
    return _iaaft(x, n_sur, np.random.default_rng(seed), max_iter, threads)


def _iaaft(x: np.ndarray, n_sur: int, rng: np.random.Generator, max_iter: int,
           threads: int) -> np.ndarray:
    n = x.shape[0]
    xs = np.sort(x)
    amp = np.abs(np.fft.rfft(x))
    out = np.empty((n_sur, n))
    if n_sur == 0:
        return out
    order = np.argsort(rng.random((n_sur, n)), axis=1)   # a uniform random permutation per row
    out[np.arange(n_sur)[:, None], order] = xs
    # rows are independent, so blocks of rows iterate in threads with the same result
    bounds = np.linspace(0, n_sur, min(threads, n_sur) + 1).astype(np.int64)
    run(_iterate, [(out[a:b], order[a:b], xs, amp, max_iter)
                   for a, b in zip(bounds[:-1], bounds[1:]) if b > a])
    return out


def _iterate(out: np.ndarray, order: np.ndarray, xs: np.ndarray, amp: np.ndarray,
             max_iter: int) -> None:
    """Iterate the rows of ``out`` (and their ``order``) in place until each is a fixed point
    or ``max_iter`` rounds have run."""
    n = xs.shape[0]
    shift = max(1, (n - 1).bit_length())       # low bits of a sort key that hold the position
    active = np.arange(out.shape[0])
    changed = np.empty(out.shape[0], dtype=np.bool_)
    keys = np.empty(out.shape)
    spec = np.empty((out.shape[0], n // 2 + 1), dtype=np.complex128)
    back = np.empty(out.shape)
    for _ in range(max_iter):
        checkpoint()    # a round is a piece of background work (bearing_app._priority)
        a = active.size
        rows = out if a == out.shape[0] else out[active]
        # numpy's FFT is scipy's pocketfft (the same bits) and writes into buffers made once;
        # scipy.fft allocates its results on every call and passes through scipy's Python
        # layer, and two threads gain less on it (benchmarks/windows.py prints both)
        s, y, k = spec[:a], back[:a], keys[:a]
        np.fft.rfft(rows, axis=1, out=s)
        _adjust_amplitudes(s, amp)
        np.fft.irfft(s, n, axis=1, out=y)
        _sort_keys(y, y.view(np.int64), shift, k.view(np.int64))
        # NumPy's SIMD sort (GIL released); on float64 it is ≈ 1.3× faster than on int64
        k.sort(axis=1)
        _rank_order(k.view(np.int64), y, shift, active, order, xs, out, changed)
        active = active[changed[:a]]
        if active.size == 0:
            break


@numba.njit(numba.void(numba.complex128[:, ::1], float64[::1]), cache=True, nogil=True)
def _adjust_amplitudes(spec, amp):
    """Each Fourier coefficient gets the original's amplitude and keeps its phase."""
    for i in range(spec.shape[0]):
        for j in range(spec.shape[1]):
            v = spec[i, j]
            # sqrt of the sum of squares, not abs(): numba's complex abs is a careful hypot,
            # ~5× slower, and these amplitudes are far from overflow
            a = math.sqrt(v.real * v.real + v.imag * v.imag)
            if a > 0.0:
                f = amp[j] / a
                spec[i, j] = complex(v.real * f, v.imag * f)


@numba.njit(numba.void(float64[:, ::1], int64[:, ::1], int64, int64[:, ::1]), cache=True,
            nogil=True)
def _sort_keys(y, bits, shift, keys):
    """``keys[r, j]`` (the bits of a float64 sort key): ``y[r, j]`` with the lowest ``shift``
    bits of its mantissa replaced by j. Sorted as floats, the keys follow the values except
    within a run of keys whose other bits are equal (values within ≈ 2^(shift − 52) of each
    other), and the low bits give the positions. ``bits`` is ``y`` viewed as int64. A finite
    ``y`` gives a finite key (the exponent is untouched), and no two keys of a row are equal."""
    low = (np.int64(1) << shift) - 1
    for r in range(y.shape[0]):
        for j in range(y.shape[1]):
            b = 0 if y[r, j] == 0.0 else bits[r, j]    # −0.0 is +0.0, as a float sort has it
            keys[r, j] = (b & ~low) | j


@numba.njit(numba.void(int64[::1], float64[::1], int64, int64, int64), cache=True, nogil=True)
def _sort_run(k, y, lo, hi, low):
    """Insertion-sort the keys ``k[lo:hi]`` (equal high bits) by (value ``y``, position)."""
    for a in range(lo + 1, hi):
        v = k[a]
        pv = v & low
        b = a - 1
        while b >= lo and (y[k[b] & low] > y[pv] or (y[k[b] & low] == y[pv] and
                                                      (k[b] & low) > pv)):
            k[b + 1] = k[b]
            b -= 1
        k[b + 1] = v


@numba.njit(numba.void(int64[:, ::1], float64[:, ::1], int64, int64[::1], int64[:, ::1],
                       float64[::1], float64[:, ::1], boolean[::1]), cache=True, nogil=True)
def _rank_order(keys, y, shift, active, order, xs, out, changed):
    """For the r-th active row i, given its keys (:func:`_sort_keys`) sorted as floats:
    ``order[i]`` ← the stable argsort of ``y[r]`` (ties by position), ``out[i]`` ← the sorted
    values xs placed by that order, ``changed[r]`` ← whether the order moved. A run of keys with
    equal high bits (rare) is first put in order of (value, position)."""
    n = y.shape[1]
    low = (np.int64(1) << shift) - 1
    for r in range(active.shape[0]):
        i = active[r]
        k = keys[r]
        o = order[i]
        row = out[i]
        moved = 0
        done = 0                                   # k[:done] is in its final order
        for j in range(n):
            if j >= done and j + 1 < n and (k[j + 1] & ~low) == (k[j] & ~low):
                done = j + 2
                while done < n and (k[done] & ~low) == (k[j] & ~low):
                    done += 1
                _sort_run(k, y[r], j, done, low)
            p = k[j] & low
            moved |= o[j] ^ p                      # branch-free: most positions move early on
            o[j] = p
            row[p] = xs[j]
        changed[r] = moved != 0


def spectrum_error(x, s) -> float:
    """Relative L2 distance of the Fourier amplitudes of ``s`` from those of ``x``:
    ‖|F s| − |F x|‖ / ‖|F x|‖ (the quantity iAAFT drives down)."""
    ax = np.abs(np.fft.rfft(np.asarray(x, dtype=float)))
    a_s = np.abs(np.fft.rfft(np.asarray(s, dtype=float), axis=-1))
    return float(np.max(np.linalg.norm(a_s - ax, axis=-1)) / math.sqrt(float(np.sum(ax * ax))))


def _warm() -> None:
    iaaft(np.sin(np.arange(64) * 0.3) + 0.01 * np.arange(64), 2, seed=0, max_iter=3)
