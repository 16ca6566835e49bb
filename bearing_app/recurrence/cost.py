"""What an RQA will cost before it runs: predicted seconds and bytes (docs/rqa.md §6).

:func:`rqa_cost` adds up the parts of docs/rqa.md §6 that the measures asked for need, each
as (a coefficient) × (its work count): pairs × (m + 2) for a distance pass, words N²/64 for the
mirror and the line passes, RR·N³/128 word operations for the network. The coefficients are
seconds per unit on one thread; the parts that run on threads are divided by the threads.

``bearing-app warmup`` calibrates them (:func:`calibrate`: each part timed once at N = 4000,
≈ 0.1 s) and stores them as JSON beside numba's cache of these kernels (``$NUMBA_CACHE_DIR``,
else ``bearing_app/recurrence/__pycache__``); uncalibrated, :data:`DEFAULT_COEFFS` (measured on
this project's 2-core machine) are used and ``RQACost.calibrated`` is False. A prediction is
an estimate: the network's real cost depends on how the recurrences cluster (docs/rqa.md §6).

:func:`check_memory` is what :func:`~.measures.rqa` calls first: a ValueError with the
predicted bytes and the machine's available memory when the first exceeds the second.
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _parallel
from .._validation import check_int
from .names import PARTS, check_measures

__all__ = ["rqa_cost", "RQACost", "calibrate", "check_memory", "available_memory"]

#: seconds per unit on one thread (this project's 2-core machine, numba 0.68, AVX-512)
DEFAULT_COEFFS = {"pass": 0.16e-9, "mirror": 6e-9, "diagonal": 2.5e-9, "vertical": 3.0e-9,
                  "network": 0.22e-9, "fixed": 0.5e-3}
_FILE = "rqa_cost.json"
_CHECK_ABOVE = 1 << 28        # bytes: smaller RQAs skip the memory check
_state = {"coeffs": None}


@dataclass(frozen=True)
class RQACost:
    """``seconds`` and ``bytes`` predicted, ``parts`` {part: seconds}, ``calibrated``."""

    seconds: float
    bytes: int
    parts: dict
    calibrated: bool


def _store() -> Path:
    import numba

    base = numba.config.CACHE_DIR or str(Path(__file__).parent / "__pycache__")
    return Path(base) / _FILE


def coefficients() -> tuple[dict, bool]:
    """(coefficients, calibrated): the stored calibration if there is a valid one, read once
    per process (a missing or invalid file too: looking for it on every call cost ~45 µs, 2 %
    of an RQA at N = 1500); :func:`calibrate` replaces it."""
    if _state["coeffs"] is None:
        found = (dict(DEFAULT_COEFFS), False)
        try:
            got = json.loads(_store().read_text())
            if set(got) == set(DEFAULT_COEFFS) and all(
                    isinstance(v, float) and 0 < v < 1 for v in got.values()):
                found = (got, True)
        except (OSError, ValueError):
            pass
        _state["coeffs"] = found
    coeffs, calibrated = _state["coeffs"]
    return dict(coeffs), calibrated


def rqa_cost(n: int, m: int = 5, tau: int = 5, measures=None, *, rr: float = 0.05,
             fixed_rate: bool = True) -> RQACost:
    """Predicted seconds and bytes of ``rqa`` on a series of n samples (docs/rqa.md §6).

    ``measures`` as for :func:`~.measures.rqa`; ``rr`` the recurrence rate the network's cost
    scales with (a fixed rate's q; for a fixed ε, a guess); ``fixed_rate`` whether ε is selected
    (FixedRecurrenceRate: one more pass for long signals)."""
    n = check_int("n", n, 2)
    m, tau = check_int("m", m, 1), check_int("tau", tau, 1)
    names = check_measures(measures)
    nv = n - (m - 1) * tau
    if nv < 2:
        raise ValueError(f"n = {n} leaves {nv} vectors with m = {m}, τ = {tau}: need ≥ 2")
    c, calibrated = coefficients()
    threads = _parallel.threads_for(nv)
    pairs, words = nv * nv / 2.0, nv * nv / 64.0
    passes = 1.0 if not fixed_rate else (1.3 if pairs * 0.008 <= 2 ** 21 else 2.3)
    parts = {"distances": passes * c["pass"] * pairs * (m + 2) / threads,
             "mirror": c["mirror"] * words / threads}
    for part in ("diagonal", "vertical", "network"):
        needs = PARTS[part]
        if any(k in needs for k in names):
            per = (c["network"] * rr * nv ** 3 / 128.0 if part == "network"
                   else c[part] * words)
            parts[part] = per / (1 if part == "diagonal" else threads)
    seconds = c["fixed"] + sum(parts.values())
    return RQACost(seconds, _bytes(n, nv, threads, fixed_rate), parts, calibrated)


def _bytes(n: int, nv: int, threads: int, fixed_rate: bool) -> int:
    """R, the fixed rate's collection buffers, the per-thread line counts and the series."""
    collect = 16 * threads * min(int(nv * nv / 2.0 * 0.01) + 4096, 2 ** 21) if fixed_rate else 0
    return int(nv * ((nv + 63) // 64) * 8 + collect + threads * 64 * nv + 32 * n)


def available_memory() -> int | None:
    """Bytes the machine can give now (MemAvailable), else its physical memory; None if
    unknown."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return None


def check_memory(n: int, m: int, tau: int, fixed_rate: bool) -> None:
    """ValueError if the predicted memory of an RQA exceeds what the machine has available
    (not asked below 256 MB: reading /proc/meminfo would cost more than the small RQA)."""
    nv = n - (m - 1) * tau
    need = _bytes(n, nv, _parallel.threads_for(nv), fixed_rate)   # the bytes need no timing
    if need < _CHECK_ABOVE:
        return
    have = available_memory()
    if have is not None and need > have:
        raise ValueError(f"len(x) = {n} gives N = {nv} vectors (m = {m}, τ = {tau}): the RQA "
                         f"would need {need / 1e9:.3g} GB (its recurrence matrix alone is N²/8 "
                         f"bytes), more than the {have / 1e9:.3g} GB this machine has available; "
                         "analyse a shorter window of the series")


def calibrate(n_vectors: int = 4000) -> dict:
    """Time each part once at ``n_vectors`` (a noisy two-tone series, m = 5, τ = 5, RR = 5 %),
    store
    the coefficients (atomically; nothing if the cache directory is not writable)."""
    from .._io import atomic_write_text
    from .lines import diagonal_histogram, vertical_statistics
    from .matrix import build_bits, symmetrize
    from .network import degrees_and_triangles
    from .conventions import CONVENTIONS
    from .thresholds import FixedRecurrenceRate, FixedThreshold

    m = tau = 5
    t = np.arange(n_vectors + (m - 1) * tau)
    # two incommensurate tones and noise: recurrences along broken lines, as in measured signals
    x = (np.sin(0.31 * t) + 0.4 * np.sin(0.077 * t + 1.0)
         + 0.2 * np.random.default_rng(1).standard_normal(t.shape[0]))
    x = (x - x.mean()) / x.std()
    conv = CONVENTIONS["crp"]
    threads = _parallel.threads_for(n_vectors)

    def timed(fn):                    # best of three: other work on the machine only adds
        fn()
        best = math.inf
        for _ in range(3):
            t0 = time.perf_counter()
            fn()
            best = min(best, time.perf_counter() - t0)
        return best

    _, eps = build_bits(x, m, tau, FixedRecurrenceRate(0.05), "euclidean", 1, conv)
    bits, _ = build_bits(x, m, tau, FixedThreshold(eps), "euclidean", 1, conv)
    pairs, words = n_vectors ** 2 / 2.0, n_vectors ** 2 / 64.0
    rr = float(np.bitwise_count(bits).sum()) / n_vectors ** 2
    t_build = timed(lambda: build_bits(x, m, tau, FixedThreshold(eps), "euclidean", 1, conv))
    scratch = bits.copy()
    t_mirror = timed(lambda: symmetrize(scratch, n_vectors))
    coeffs = {
        "pass": max(t_build - t_mirror, 1e-6) * threads / (pairs * (m + 2)),
        "mirror": t_mirror * threads / words,
        "diagonal": timed(lambda: diagonal_histogram(bits, n_vectors, False)) / words,
        "vertical": timed(lambda: vertical_statistics(bits, n_vectors, 0)) * threads / words,
        "network": timed(lambda: degrees_and_triangles(bits, n_vectors)) * threads
                   / (max(rr, 1e-3) * n_vectors ** 3 / 128.0),
        "fixed": DEFAULT_COEFFS["fixed"],
    }
    coeffs = {k: float(min(max(v, 1e-15), 0.5)) for k, v in coeffs.items()}
    _state["coeffs"] = (coeffs, True)
    try:
        _store().parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(_store(), json.dumps(coeffs, indent=1) + "\n")
    except OSError:
        pass
    return coeffs
