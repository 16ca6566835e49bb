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

All surrogates are iterated together as one (S, n) array (one batched real FFT per round; rows
that have converged drop out). The rank-ordering re-sorts each row starting from the previous
round's order: after the first rounds only a few ranks change per round, so an insertion sort
over that nearly sorted row costs O(n + moves) instead of a full O(n log n) argsort (a row whose
order moved too much falls back to the full sort). Seeded through :class:`numpy.random.Generator`, so the
same ``seed`` gives the same surrogates bit for bit.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import boolean, float64, int64

from .._validation import check_finite_array
from .settings import SURROGATE_SPECS

__all__ = ["iaaft", "check_seed", "check_surrogate_count", "spectrum_error"]


def check_seed(seed) -> int:
    """A seed: an integer in [0, 2**63 − 1]."""
    return SURROGATE_SPECS["seed"].check("seed", seed)


def check_surrogate_count(name: str, n) -> int:
    return SURROGATE_SPECS["n_surrogates"].check(name, n)


def iaaft(x, n_surrogates: int = 19, *, seed: int = 0, max_iter: int = 1000) -> np.ndarray:
    """``n_surrogates`` iAAFT surrogates of the 1-D series ``x``, as an (S, n) float64 array.

    Parameters
    ----------
    x : finite 1-D series, at least 4 values, not constant
    n_surrogates : S, 0 … 10 000 (0 gives an empty (0, n) array)
    seed : integer in [0, 2**63 − 1]; the same seed gives the same surrogates
    max_iter : rounds of amplitude adjustment at most, 1 … 100 000 (a surrogate usually reaches
        its fixed point in a few dozen rounds; one that has not is still value-exact)
    """
    x = check_finite_array("x", x, min_len=4)
    n_sur = check_surrogate_count("n_surrogates", n_surrogates)
    seed = check_seed(seed)
    max_iter = SURROGATE_SPECS["max_iter"].check("max_iter", max_iter)
    if np.all(x == x[0]):
        raise ValueError("x is constant: a surrogate of a constant series is the series itself")
    return _iaaft(x, n_sur, np.random.default_rng(seed), max_iter)


def _iaaft(x: np.ndarray, n_sur: int, rng: np.random.Generator, max_iter: int) -> np.ndarray:
    from scipy import fft

    n = x.shape[0]
    xs = np.sort(x)
    amp = np.abs(fft.rfft(x))
    out = np.empty((n_sur, n))
    if n_sur == 0:
        return out
    order = np.argsort(rng.random((n_sur, n)), axis=1)   # a uniform random permutation per row
    rows = np.arange(n_sur)[:, None]
    out[rows, order] = xs
    active = np.arange(n_sur)
    for _ in range(max_iter):
        s = out[active]
        spec = fft.rfft(s, axis=1)
        mag = np.abs(spec)
        spec *= np.divide(amp, mag, out=np.ones_like(mag), where=mag > 0)
        y = fft.irfft(spec, n, axis=1)
        sub = order[active]
        changed = np.empty(active.size, dtype=np.bool_)
        _rank_order(y, sub, xs, s, changed)
        order[active] = sub
        out[active] = s
        active = active[changed]
        if active.size == 0:
            break
    return out


@numba.njit(numba.void(float64[:, ::1], int64[:, ::1], float64[::1], float64[:, ::1],
                       boolean[::1]), cache=True, nogil=True)
def _rank_order(y, order, xs, out, changed):
    """Per row i: ``order[i]`` ← argsort(y[i]) (updated from its previous value), ``out[i]`` ←
    the values xs (sorted) placed by that order, ``changed[i]`` ← whether the order moved."""
    n_rows, n = y.shape
    budget = 8 * n
    for i in range(n_rows):
        o = order[i]
        z = np.empty(n)
        for j in range(n):
            z[j] = y[i, o[j]]
        moves = 0
        for j in range(1, n):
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
        if moves > budget:
            full = np.argsort(y[i])
            for j in range(n):
                o[j] = full[j]
        changed[i] = moves > 0
        for j in range(n):
            out[i, o[j]] = xs[j]


def spectrum_error(x, s) -> float:
    """Relative L2 distance of the Fourier amplitudes of ``s`` from those of ``x``:
    ‖|F s| − |F x|‖ / ‖|F x|‖ (the quantity iAAFT drives down)."""
    from scipy import fft

    ax = np.abs(fft.rfft(np.asarray(x, dtype=float)))
    a_s = np.abs(fft.rfft(np.asarray(s, dtype=float), axis=-1))
    return float(np.max(np.linalg.norm(a_s - ax, axis=-1)) / math.sqrt(float(np.sum(ax * ax))))
