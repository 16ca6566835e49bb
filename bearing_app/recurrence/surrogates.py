"""Surrogate series: iterative amplitude-adjusted Fourier transform (iAAFT), docs/rqa.md §5.

An iAAFT surrogate (Schreiber & Schmitz, Phys. Rev. Lett. 77, 635, 1996) has exactly the values
of the original series (the sorted arrays are identical) and nearly its power spectrum, with
everything else randomised. A quantity of the original outside the range of its surrogates is
therefore more than the linear correlations and the value distribution can explain: nonlinear
structure.

Algorithm, per surrogate: start from a random permutation of x; repeat (1) replace the Fourier
amplitudes by those of x, keeping the phases, (2) rank-order: give the values of x the ranks of
the result. Stop when the ranks no longer change (a fixed point) or after ``max_iter`` rounds;
the surrogate returned is the rank-ordered series of the last round, so its values are always
exactly those of x and only its spectrum carries the remaining error.

The surrogates are iterated in blocks of rows, one block per thread (scipy's FFT and the numba
kernels release the GIL; rows are independent, so the split does not change a bit), each block
as one array: one batched real FFT per round, and rows that have converged drop out. The
rank-ordering re-sorts each row starting from the previous round's order: after the first
rounds only a few ranks change per round, so an insertion sort over that nearly sorted row costs
O(n + moves) instead of a full O(n log n) argsort. A row whose order moved a lot is sorted afresh
until it settles, so the early rounds do not pay for a failed insertion sort first. Seeded
through :class:`numpy.random.Generator`, so the same ``seed`` gives the same surrogates bit for
bit.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import boolean, float64, int64

from .._validation import check_finite_array, check_int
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
    max_iter : rounds of amplitude adjustment at most, 1 … 100 000 (a surrogate usually reaches
        its fixed point in a few dozen rounds; one that has not is still value-exact)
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
    from scipy import fft

    n = x.shape[0]
    xs = np.sort(x)
    amp = np.abs(fft.rfft(x))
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
    from scipy import fft

    n = xs.shape[0]
    active = np.arange(out.shape[0])
    resort = np.ones(out.shape[0], dtype=np.bool_)   # the row's order moved a lot last round
    changed = np.empty(out.shape[0], dtype=np.bool_)
    for _ in range(max_iter):
        spec = fft.rfft(out[active], axis=1)
        _adjust_amplitudes(spec, amp)
        y = fft.irfft(spec, n, axis=1)
        # NumPy's argsort is SIMD-vectorised, ~3× numba's: rows to sort afresh are sorted here
        full = np.argsort(y[resort[active]], axis=1)
        _rank_order(y, active, order, xs, out, resort, full, changed)
        active = active[changed[:active.size]]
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


@numba.njit(int64(float64[::1], int64[::1], int64), cache=True, nogil=True)
def _insertion_sort(z, o, budget):
    """Sort ``z`` in place carrying ``o`` along; give up after ``budget`` moves (then ``z`` and
    ``o`` are partly sorted and the caller sorts afresh). Returns the moves made."""
    moves = 0
    for j in range(1, z.shape[0]):
        v = z[j]
        oj = o[j]
        k = j - 1
        while k >= 0 and z[k] > v:
            z[k + 1] = z[k]
            o[k + 1] = o[k]
            k -= 1
            moves += 1
        z[k + 1] = v
        o[k + 1] = oj
        if moves > budget:
            break
    return moves


@numba.njit(int64(int64[::1], int64[::1], int64[::1]), cache=True, nogil=True)
def _take_order(o, new, pos):
    """``o`` ← ``new``; returns Spearman's footrule between them, Σ|j − old position of new[j]|,
    which bounds the inversions (an insertion sort's moves) within a factor 2 (Diaconis &
    Graham 1977)."""
    n = o.shape[0]
    for j in range(n):
        pos[o[j]] = j
    footrule = 0
    for j in range(n):
        footrule += abs(j - pos[new[j]])
        o[j] = new[j]
    return footrule


@numba.njit(numba.void(float64[:, ::1], int64[::1], int64[:, ::1], float64[::1], float64[:, ::1],
                       boolean[::1], int64[:, ::1], boolean[::1]), cache=True, nogil=True)
def _rank_order(y, active, order, xs, out, resort, full, changed):
    """For the r-th active row i: ``order[i]`` ← argsort(y[r]), ``out[i]`` ← the sorted values
    xs placed by that order, ``changed[r]`` ← whether the order moved. A row flagged
    ``resort[i]`` takes the next row of ``full`` (its argsort); the others are sorted by an
    insertion sort from their previous order, O(n + moves). ``resort[i]`` is then set for the
    next round when the order moved by more than the insertion sort's budget."""
    n = y.shape[1]
    budget = 8 * n
    z = np.empty(n)
    pos = np.empty(n, dtype=np.int64)
    f = 0
    for r in range(active.shape[0]):
        i = active[r]
        o = order[i]
        if resort[i]:
            moved = _take_order(o, full[f], pos)
            f += 1
        else:
            for j in range(n):
                z[j] = y[r, o[j]]
            moved = _insertion_sort(z, o, budget)
            if moved > budget:                     # rare: it moved more than the last round
                moved = _take_order(o, np.argsort(y[r]), pos)
        resort[i] = moved > budget
        changed[r] = moved > 0
        for j in range(n):
            out[i, o[j]] = xs[j]


def spectrum_error(x, s) -> float:
    """Relative L2 distance of the Fourier amplitudes of ``s`` from those of ``x``:
    ‖|F s| − |F x|‖ / ‖|F x|‖ (the quantity iAAFT drives down)."""
    from scipy import fft

    ax = np.abs(fft.rfft(np.asarray(x, dtype=float)))
    a_s = np.abs(fft.rfft(np.asarray(s, dtype=float), axis=-1))
    return float(np.max(np.linalg.norm(a_s - ax, axis=-1)) / math.sqrt(float(np.sum(ax * ax))))


def _warm() -> None:
    iaaft(np.sin(np.arange(64) * 0.3) + 0.01 * np.arange(64), 2, seed=0, max_iter=3)
