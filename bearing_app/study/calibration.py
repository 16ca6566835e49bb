"""The posterior of a diagnosis calibrated on its own reference (docs/diagnose.md §3.1).

The density of :mod:`bearing_app.study.reference` is built from estimates — a local line μ(r),
a run-to-run variance B(r) and a within-run covariance Σ_w(r), each from 8 windows × 11 runs —
and then used as if it were exact. Measured on the reference itself, the resulting 90 %
interval is far too narrow: a run held out of the reference and scored as a record is covered
by its interval only 30–51 % of the time, with no sensor noise and no resampling in the way.
The log-likelihood differences between neighbouring clearances are dominated by the noise of
those estimates (mostly Σ_w(r): the windows' scatter about their mean enters d·(W − 1) times).

The remedy here is a tempered likelihood, ``posterior ∝ prior · exp(λ · log L)`` with one
λ ∈ (0, 1] per reference and number of windows W, chosen by leave-one-run-out on the reference:
each interior clearance's run is removed, the density rebuilt from the others, the run's first
W windows scored as a record (its own clearance's log-likelihood, missing from the rebuilt
density, taken as the mean of its two neighbours'), and λ is the largest value of
:data:`TEMPERS` whose 90 % intervals cover the held-out clearance at least :data:`TARGET` of the
time. Nothing of any benchmark or test record enters the choice.

A record of more windows than the reference's K cannot be calibrated this way (no held-out run
is that long): it is tempered as K windows are, scaled by K/W, so its posterior is no sharper
than that of K windows — the conservative reading; the trend shows what a long record adds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .diagnosis import CREDIBLE, posterior_summary
from .reference import Density, Reference

__all__ = ["Calibration", "calibrate", "TEMPERS", "TARGET"]

#: The candidate tempers λ, from 1 (the density as it is) down to 0.01, geometrically spaced.
TEMPERS = tuple(float(t) for t in np.round(np.geomspace(1.0, 0.01, 31), 5))
#: Coverage of the nominal 90 % interval that λ must reach on the reference's held-out runs.
TARGET = CREDIBLE


@dataclass(frozen=True)
class Calibration:
    """λ for records of ``windows`` windows, with the leave-one-run-out coverage it reached
    (``coverage``) and that of the untempered density (``coverage_untempered``), over
    ``held_out`` runs. ``reached`` is False when even the smallest λ fell short of TARGET."""

    temper: float
    windows: int
    coverage: float
    coverage_untempered: float
    held_out: int
    reached: bool

    def for_windows(self, w: int) -> float:
        """λ for a record of ``w`` windows (scaled by windows/w beyond the calibrated count)."""
        return self.temper if w <= self.windows else self.temper * self.windows / w

    def to_dict(self) -> dict:
        return {"temper": self.temper, "windows": self.windows, "coverage": self.coverage,
                "coverage_untempered": self.coverage_untempered, "held_out": self.held_out,
                "target": TARGET, "reached": self.reached,
                "method": "leave-one-run-out on the reference (docs/diagnose.md §3.1)"}


def _held_out_hits(ref: Reference, i: int, w: int, tempers: np.ndarray) -> np.ndarray | None:
    """Per temper: does the 90 % interval of run ``i``'s first ``w`` windows, scored against the
    density without run ``i``, hold its clearance? None when the run has < 2 finite windows."""
    held = ref.values[i, :w]
    held = held[np.all(np.isfinite(held), axis=1)]
    if held.shape[0] < 2:
        return None
    values = ref.values.copy()
    values[i] = np.nan
    d = Density(Reference(ref.grid_um, values, ref.names, ref.meta))
    cols = [ref.names.index(n) for n in d.names]
    ll = d.score(d.standardise(held[:, cols]))[0]
    if not (np.isfinite(ll[i - 1]) and np.isfinite(ll[i + 1])):
        return None
    ll[i] = 0.5 * (ll[i - 1] + ll[i + 1])
    grid = ref.grid_um
    prior = np.full(grid.size, 1.0 / grid.size)
    r = grid[i]
    out = np.empty(tempers.size, dtype=bool)
    for k, lam in enumerate(tempers):
        lo, hi = posterior_summary(grid, lam * ll, prior)["interval_um"]
        out[k] = lo <= r <= hi
    return out


def _compute(ref: Reference, w: int) -> Calibration:
    tempers = np.asarray(TEMPERS)
    hits = [h for i in range(1, ref.grid_um.size - 1)
            if (h := _held_out_hits(ref, i, w, tempers)) is not None]
    if not hits:
        return Calibration(1.0, w, float("nan"), float("nan"), 0, False)
    cov = np.mean(np.array(hits), axis=0)
    ok = np.flatnonzero(cov >= TARGET)
    k = int(ok[0]) if ok.size else tempers.size - 1
    return Calibration(float(tempers[k]), w, float(cov[k]), float(cov[0]), len(hits),
                       bool(ok.size))


def calibrate(ref: Reference, n_windows: int, store=None) -> Calibration:
    """The :class:`Calibration` of ``ref`` for records of ``n_windows`` windows (at most the
    reference's K), cached in ``store`` (a ResultCache or None) under the reference's inputs."""
    w = int(max(2, min(n_windows, ref.values.shape[1])))
    if store is None:
        return _compute(ref, w)
    inputs = {"reference": ref.meta, "names": list(ref.names), "windows": w,
              "tempers": list(TEMPERS), "target": TARGET}

    def compute():
        c = _compute(ref, w)
        return ({"values": np.array([c.temper, c.coverage, c.coverage_untempered,
                                     c.held_out, c.reached], dtype=float)}, {})

    v = store.get_or_compute("diagnose-calibration", inputs, compute)["values"]
    return Calibration(float(v[0]), w, float(v[1]), float(v[2]), int(v[3]), bool(v[4]))
