"""Is a series of numbers a usable vibration record? The checks every analysis of a measured
signal runs before it looks at the samples (files: :func:`bearing_app.study.signals.load_signal`;
arrays: :func:`bearing_app.study.diagnose.diagnose`).

* :data:`FS_HZ` — the sampling rate's range: above 0 and at most 10 MHz (no accelerometer chain
  samples faster; a larger number is almost always samples per minute or a period typed as a rate).
* :func:`check_signal` — refuses, naming what is wrong: an empty, all-NaN or partly non-finite
  series, a constant one, one clipped at its extremes (flat tops: the sensor or the converter
  saturated, so the largest impacts are missing), or one shorter than the analysis needs.
* :func:`resolve_fs` — the sampling rate from the caller, the file, or both when they agree.
"""

from __future__ import annotations

import math

import numpy as np

from .._fields import FieldSpec

__all__ = ["FS_HZ", "check_signal", "resolve_fs", "clipped_fraction", "CLIP_FRACTION"]

FS_HZ = FieldSpec(0.0, 1e7, "Hz", "sampling rate of the signal", lo_open=True)

#: A signal is called clipped when more than this fraction of its samples sits at its maximum
#: or its minimum in runs of three or more equal samples. A sampled vibration touches its
#: extreme value once or twice; a saturated one stays there for whole impacts.
CLIP_FRACTION = 0.002


def clipped_fraction(x: np.ndarray) -> float:
    """Fraction of samples in runs of ≥ 3 equal samples at the series' maximum or minimum."""
    n = x.size
    if n < 3:
        return 0.0
    worst = 0
    for v in (np.max(x), np.min(x)):
        at = np.concatenate(([False], x == v, [False]))
        edges = np.flatnonzero(np.diff(at.astype(np.int8)))
        runs = edges[1::2] - edges[0::2]
        worst = max(worst, int(np.sum(runs[runs >= 3])))
    return worst / n


def check_signal(x, name: str = "signal", *, min_samples: int = 2) -> np.ndarray:
    """``x`` as a 1-D float64 array if it is a usable record; else a ValueError naming ``name``
    and what is wrong with it."""
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a 1-D array of numbers") from None
    if a.ndim != 1:
        raise ValueError(f"{name} has shape {a.shape}; a 1-D series of samples is needed")
    if a.size == 0:
        raise ValueError(f"{name} is empty (no samples)")
    bad = ~np.isfinite(a)
    if np.all(bad):
        raise ValueError(f"{name} has no finite sample (all {a.size} are NaN or inf)")
    if np.any(bad):
        raise ValueError(f"{name} contains NaN or inf ({int(bad.sum())} of {a.size} samples, "
                         f"first at index {int(np.flatnonzero(bad)[0])}); every sample must be "
                         "a finite number (cut the record or fill its gaps first)")
    if a.size < min_samples:
        raise ValueError(f"{name} has {a.size} samples; at least {min_samples} are needed")
    if np.max(a) == np.min(a):
        raise ValueError(f"{name} is constant (every sample is {a[0]:g}): no vibration in it")
    frac = clipped_fraction(a)
    if frac > CLIP_FRACTION:
        raise ValueError(f"{name} is clipped: {100 * frac:.2g} % of its samples sit at its "
                         f"maximum {np.max(a):g} or minimum {np.min(a):g} in flat runs (more "
                         f"than {100 * CLIP_FRACTION:g} %); the sensor or converter saturated, "
                         "so the impacts that tell clearances apart are cut off")
    return a


def resolve_fs(fs_hz, file_fs_hz, name: str = "signal") -> float:
    """The sampling rate: the given one, checked against :data:`FS_HZ` and against the file's
    (within 0.1 %) if it has one; the file's if none is given; else a ValueError."""
    if fs_hz is None:
        if file_fs_hz is None:
            raise ValueError(f"fs_hz is needed: {name} does not carry a sampling rate (a .wav "
                             "file or a CSV time column in seconds does)")
        return FS_HZ.check("fs_hz (from the file)", file_fs_hz)
    fs = FS_HZ.check("fs_hz", fs_hz)
    if file_fs_hz is not None and not math.isclose(fs, file_fs_hz, rel_tol=1e-3):
        raise ValueError(f"fs_hz = {fs:g} Hz disagrees with the file's sampling rate "
                         f"{file_fs_hz:g} Hz ({name}); leave fs_hz out or correct it")
    return fs
