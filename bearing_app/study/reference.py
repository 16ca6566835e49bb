"""The reference ensemble of a diagnosis and its density in quantifier space (docs/diagnose.md §3).

* :func:`build_reference` — :func:`bearing_app.study.sweep.sweep` with ``windows = K`` over the
  clearance grid at one bearing, speed, load and damping law: K consecutive RQA windows per
  clearance from one run after one transient, cached like every sweep.
* :class:`Density` — the likelihood of a record's windows at each grid clearance. Quantifiers
  are standardised by the ensemble's mean and standard deviation over all its windows; at
  clearance r the windows are modelled as independent draws of a Gaussian with mean μ(r), the
  mean of the K reference windows at r, and covariance (1 + 1/K)·Σ(r), where Σ(r) is the
  within-clearance covariance pooled over the grid clearances within ±:data:`POOL_UM` of r and
  shrunk by :data:`SHRINK` towards its diagonal (K windows alone cannot estimate a covariance of
  seven measures); the factor 1 + 1/K carries the uncertainty of μ(r) itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..recurrence.measures import MEASURES

__all__ = ["DEFAULT_MEASURES", "DEFAULT_WINDOWS", "POOL_UM", "SHRINK", "Reference", "Density",
           "build_reference", "check_measures", "QUANTIFIERS"]

#: Quantifiers a diagnosis may compare: the RQA measures and the window's RMS and peak (m/s²).
QUANTIFIERS = (*MEASURES, "rms_m_s2", "peak_m_s2")
#: The default set: the quantifiers that white sensor noise of 10 % RMS moves least, relative
#: to their spread over clearance (docs/diagnose.md §2); DET, L, ENTR, LAM move by 1–16 times
#: that spread, RR is fixed by the threshold.
DEFAULT_MEASURES = ("TT", "Vmax", "T1", "RTE", "Clust", "Trans", "rms_m_s2")
#: Windows per clearance in the reference.
DEFAULT_WINDOWS = 8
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
                    workers=None) -> Reference:
    """The sweep with ``windows = k`` at ``base`` (its ric and c replaced per grid clearance)."""
    from .sweep import sweep
    res = sweep(grid, laws=(law,), base=base, sim=sim, rqa=settings, bearing=bearing,
                windows=k, cache=cache, workers=workers)
    tab = res.windows
    g = len(res.columns["ric_um"])
    ok = np.asarray(tab["success"], dtype=bool).reshape(g, k)
    vals = np.stack([np.asarray(tab[n], dtype=float).reshape(g, k) for n in names], axis=2)
    vals = np.where(ok[:, :, None], vals, np.nan)
    return Reference(np.asarray(res.columns["ric_um"], dtype=float), vals, tuple(names),
                     dict(res.meta))


class Density:
    """The Gaussian density of the module's description, for every grid clearance."""

    def __init__(self, ref: Reference):
        self.ref = ref
        flat = ref.values.reshape(-1, ref.values.shape[2])
        self.center = np.nanmean(flat, axis=0)
        sd = np.nanstd(flat, axis=0)
        self.dropped = tuple(n for n, v in zip(ref.names, sd) if not v > 0)
        keep = np.array([v > 0 for v in sd])
        self.names = tuple(n for n, kp in zip(ref.names, keep) if kp)
        self.center, self.scale = self.center[keep], sd[keep]
        z = (ref.values[:, :, keep] - self.center) / self.scale
        counts = np.sum(np.all(np.isfinite(z), axis=2), axis=1)
        with np.errstate(invalid="ignore"):
            self.mean = np.nanmean(np.where(np.isfinite(z), z, np.nan), axis=1)
        self.valid = counts >= 2
        self.cov = self._covariances(z, counts)

    def _covariances(self, z, counts) -> np.ndarray:
        g, _, d = z.shape
        dev = z - self.mean[:, None, :]
        dev = np.where(np.all(np.isfinite(dev), axis=2)[:, :, None], dev, 0.0)
        scatter = np.einsum("gki,gkj->gij", dev, dev)
        grid = self.ref.grid_um
        out = np.empty((g, d, d))
        for i in range(g):
            near = np.abs(grid - grid[i]) <= POOL_UM + 1e-9
            dof = max(int(np.sum(counts[near]) - np.sum(near & (counts > 0))), 1)
            s = scatter[near].sum(axis=0) / dof
            s = (1 - SHRINK) * s + SHRINK * np.diag(np.diag(s))
            s[np.diag_indices(d)] = np.maximum(np.diag(s), _VAR_FLOOR)
            out[i] = s * (1.0 + 1.0 / max(int(counts[i]), 1))
        return out

    def standardise(self, y: np.ndarray) -> np.ndarray:
        """Record windows (rows; columns in :attr:`names` order) in standardised units."""
        return (y - self.center) / self.scale

    def score(self, yz: np.ndarray, cols=None) -> tuple[np.ndarray, np.ndarray]:
        """``(log-likelihood per grid clearance, squared Mahalanobis distances (G, W))`` of the
        standardised windows ``yz``, on the quantifier columns ``cols`` (default all)."""
        cols = np.arange(yz.shape[1]) if cols is None else np.asarray(cols)
        g, w = self.mean.shape[0], yz.shape[0]
        ll = np.full(g, -np.inf)
        d2 = np.full((g, w), np.inf)
        for i in np.flatnonzero(self.valid):
            cov = self.cov[i][np.ix_(cols, cols)]
            e = yz[:, cols] - self.mean[i, cols]
            chol = np.linalg.cholesky(cov)
            sol = np.linalg.solve(chol, e.T)
            d2[i] = np.sum(sol * sol, axis=0)
            logdet = 2.0 * np.sum(np.log(np.diag(chol)))
            ll[i] = -0.5 * (np.sum(d2[i]) + w * (logdet + len(cols) * np.log(2 * np.pi)))
        return ll, d2
