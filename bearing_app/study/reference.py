"""The reference ensemble of a diagnosis and its density in quantifier space (docs/diagnose.md §3).

* :func:`build_reference` — :func:`bearing_app.study.sweep.sweep` with ``windows = K`` over the
  clearance grid at one bearing, speed, load and damping law: K consecutive RQA windows per
  clearance from one run after one transient, cached like every sweep.
* :class:`Density` — the likelihood of a record's windows at each grid clearance, a
  hierarchical Gaussian in quantifier space standardised by the ensemble's mean and standard
  deviation. A record is one run: its W windows scatter about the run's own mean with the
  within-run covariance Σ_w(r), and a run's mean differs from the next run's (another
  transient, another stretch of the motion) with a between-run variance B(r). So

      ȳ ~ N(μ(r), B(r) + Σ_w(r)·(1/W + 1/K)),   y_w − ȳ ~ scatter of covariance Σ_w(r)

  where μ(r) is a local straight line through the reference's run means within ±:data:`POOL_UM`,
  B(r) (diagonal) the variance of those run means about the line beyond Σ_w/K, and Σ_w(r) the
  within-run covariance pooled over the same neighbourhood and shrunk by :data:`SHRINK` towards
  its diagonal (K windows alone cannot estimate a covariance of seven measures). More windows
  sharpen the record's mean but never below the run-to-run spread B: the posterior does not
  collapse onto one grid clearance because a record is long.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..recurrence.measures import MEASURES
from .presets import DEFAULT_DIAGNOSE_WINDOWS, DIAGNOSE_WINDOWS

__all__ = ["DEFAULT_MEASURES", "DEFAULT_WINDOWS", "POOL_UM", "SHRINK", "Reference", "Density",
           "build_reference", "check_measures", "QUANTIFIERS", "WINDOWS"]

#: Quantifiers a diagnosis may compare: the RQA measures and the window's RMS and peak (m/s²).
QUANTIFIERS = (*MEASURES, "rms_m_s2", "peak_m_s2")
#: The default set: the quantifiers that white sensor noise of 10 % RMS moves least, relative
#: to their spread over clearance (docs/diagnose.md §2); DET, L, ENTR, LAM move by 1–16 times
#: that spread, RR is fixed by the threshold.
DEFAULT_MEASURES = ("TT", "Vmax", "T1", "RTE", "Clust", "Trans", "rms_m_s2")
#: Windows per clearance in the reference (:mod:`bearing_app.study.presets`).
WINDOWS, DEFAULT_WINDOWS = DIAGNOSE_WINDOWS, DEFAULT_DIAGNOSE_WINDOWS
#: Half-width (µm) of the neighbourhood whose within-clearance scatter is pooled.
POOL_UM = 2.5
#: Weight of the diagonal in the shrunk covariance.
SHRINK = 0.3
#: Variance floor in standardised units (a measure constant near one clearance).
_VAR_FLOOR = 1e-4


def check_measures(names) -> tuple[str, ...]:
    if isinstance(names, str):
        names = (names,)
    names = tuple(names)
    bad = [n for n in names if n not in QUANTIFIERS or n == "RR"]
    if bad or not names:
        raise ValueError(f"measures = {list(names)!r}: each must be one of "
                         f"{', '.join(q for q in QUANTIFIERS if q != 'RR')} (RR is fixed by "
                         "the threshold), at least one, none twice")
    if len(set(names)) != len(names):
        raise ValueError(f"measures = {list(names)!r} names a measure twice")
    return names


@dataclass(frozen=True, eq=False)
class Reference:
    """Quantifiers of the reference windows: ``values[g, k, j]`` for grid clearance g,
    window k, quantifier ``names[j]`` (NaN where the window failed)."""

    grid_um: np.ndarray
    values: np.ndarray
    names: tuple[str, ...]
    meta: dict


def build_reference(grid, law, base, sim, settings, bearing, k: int, names, *, cache="default",
                    workers=None, progress=None, nice: int = 0) -> Reference:
    """The sweep with ``windows = k`` at ``base`` (its ric and c replaced per grid clearance);
    ``progress(done, total)`` and ``nice`` as for the sweep."""
    from .sweep import sweep
    res = sweep(grid, laws=(law,), base=base, sim=sim, rqa=settings, bearing=bearing,
                windows=k, cache=cache, workers=workers, progress=progress, nice=nice)
    tab = res.windows
    g = len(res.columns["ric_um"])
    ok = np.asarray(tab["success"], dtype=bool).reshape(g, k)
    vals = np.stack([np.asarray(tab[n], dtype=float).reshape(g, k) for n in names], axis=2)
    vals = np.where(ok[:, :, None], vals, np.nan)
    return Reference(np.asarray(res.columns["ric_um"], dtype=float), vals, tuple(names),
                     dict(res.meta))


class Density:
    """The hierarchical Gaussian density of the module's description, per grid clearance."""

    def __init__(self, ref: Reference):
        self.ref = ref
        flat = ref.values.reshape(-1, ref.values.shape[2])
        center = np.nanmean(flat, axis=0)
        sd = np.nanstd(flat, axis=0)
        self.dropped = tuple(n for n, v in zip(ref.names, sd) if not v > 0)
        keep = np.array([v > 0 for v in sd])
        self.names = tuple(n for n, kp in zip(ref.names, keep) if kp)
        self.center, self.scale = center[keep], sd[keep]
        z = (ref.values[:, :, keep] - self.center) / self.scale
        finite = np.all(np.isfinite(z), axis=2)
        self.counts = np.sum(finite, axis=1)
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)    # a run of no valid window: NaN
            self.run_mean = np.nanmean(np.where(finite[:, :, None], z, np.nan), axis=1)
        self.valid = self.counts >= 2
        self.within = self._within(z, finite)
        self.mean, self.between = self._local_fit()

    def _near(self, i: int) -> np.ndarray:
        grid = self.ref.grid_um
        return (np.abs(grid - grid[i]) <= POOL_UM + 1e-9) & self.valid

    def _within(self, z, finite) -> np.ndarray:
        """Σ_w(r): the within-run scatter pooled over the neighbourhood, shrunk, floored."""
        g, _, d = z.shape
        dev = np.where(finite[:, :, None], z - self.run_mean[:, None, :], 0.0)
        scatter = np.einsum("gki,gkj->gij", dev, dev)
        out = np.empty((g, d, d))
        for i in range(g):
            near = self._near(i)
            dof = max(int(np.sum(self.counts[near]) - np.sum(near)), 1)
            s = scatter[near].sum(axis=0) / dof
            s = (1 - SHRINK) * s + SHRINK * np.diag(np.diag(s))
            s[np.diag_indices(d)] = np.maximum(np.diag(s), _VAR_FLOOR)
            out[i] = s
        return out

    def _local_fit(self) -> tuple[np.ndarray, np.ndarray]:
        """μ(r), the local straight line through the run means within ±POOL_UM, and the
        diagonal B(r): the variance of the run means about that line beyond what the K windows
        of a run explain (Σ_w/K), i.e. how much one run differs from the next."""
        grid = self.ref.grid_um
        g, d = self.run_mean.shape
        mean, between = np.full((g, d), np.nan), np.zeros((g, d))
        for i in np.flatnonzero(self.valid):
            near = np.flatnonzero(self._near(i))
            x = grid[near] - grid[i]
            m = self.run_mean[near]
            if near.size >= 3:
                a = np.column_stack([np.ones_like(x), x])
                coef, *_ = np.linalg.lstsq(a, m, rcond=None)
                resid = m - a @ coef
                mean[i] = coef[0]
                var = np.sum(resid ** 2, axis=0) / (near.size - 2)
                k = np.mean(self.counts[near])
                between[i] = np.maximum(var - np.diag(self.within[i]) / k, 0.0)
            else:
                mean[i] = self.run_mean[i]
        return mean, between

    def standardise(self, y: np.ndarray) -> np.ndarray:
        """Record windows (rows; columns in :attr:`names` order) in standardised units."""
        return (y - self.center) / self.scale

    def score(self, yz: np.ndarray, cols=None):
        """``(log-likelihood, q_mean, q_scatter)`` per grid clearance of the standardised
        windows ``yz`` (on the quantifier columns ``cols``, default all). Under the density
        q_mean is χ² with d degrees of freedom (the record's mean) and q_scatter χ² with
        d(W − 1) (its windows about their mean)."""
        cols = np.arange(yz.shape[1]) if cols is None else np.asarray(cols)
        g, w, d = self.mean.shape[0], yz.shape[0], len(cols)
        ll, q_m, q_s = np.full(g, -np.inf), np.full(g, np.inf), np.full(g, np.inf)
        if w == 0:
            return ll, q_m, q_s
        y = yz[:, cols]
        ybar = y.mean(axis=0)
        dev = y - ybar
        for i in np.flatnonzero(self.valid):
            sw = self.within[i][np.ix_(cols, cols)]
            sm = sw * (1.0 / w + 1.0 / self.counts[i]) + np.diag(self.between[i, cols])
            q_mean, logdet_m = _quad(sm, (ybar - self.mean[i, cols])[:, None])
            q_dev, logdet_w = _quad(sw, dev.T)
            ll[i] = -0.5 * (q_mean + logdet_m + (w - 1) * logdet_w + q_dev
                            + w * d * np.log(2 * np.pi) + d * np.log(w))
            q_m[i], q_s[i] = q_mean, q_dev
        return ll, q_m, q_s


def _quad(cov: np.ndarray, e: np.ndarray) -> tuple[float, float]:
    """(Σ_columns eᵀ cov⁻¹ e, log det cov) through a Cholesky factor."""
    chol = np.linalg.cholesky(cov)
    sol = np.linalg.solve(chol, e)
    return float(np.sum(sol * sol)), 2.0 * float(np.sum(np.log(np.diag(chol))))
