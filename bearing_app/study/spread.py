"""Statistics over the windows of a sweep: the per-point summary and how much is clearance.

* :func:`summary` — per (law, RIC) and measure, over the K windows: ``{m}_mean``, ``{m}_std``
  (sample standard deviation, ddof = 1: NaN for K = 1, where one window has no spread),
  ``{m}_q10``, ``{m}_q50``, ``{m}_q90`` (numpy's default linear quantiles); with surrogates,
  ``{m}_surr_q05`` and ``{m}_surr_q95`` over all K·S surrogate values of the point. NaN
  windows (a failed RQA) are left out (numpy's ``nan*`` functions).
* :func:`explained` — the share of a measure's variance over all windows of one law that lies
  between clearances: η² = SS_between / SS_total of the one-way ANOVA with the RIC as the
  factor, with its F statistic and p-value (``scipy.stats.f_oneway``). η² near 1: the curve's
  shape is clearance; near 0: it is window noise. For K = 1 there is no within-clearance
  variance to compare with, and the result is NaN with a note saying so.
* Its uncertainty: ``eta2_null`` = (G − 1)/(N − 1) is the mean η² of pure window noise with G
  clearances and N windows (η² is then Beta((G − 1)/2, (N − G)/2)), so an η² near it says
  nothing; ``eta2_lo``, ``eta2_hi`` are the 90 % confidence interval of the clearance's share
  in the population, λ/(λ + N), from the noncentral F distribution (Steiger, Psychol. Methods
  9, 164, 2004). That share excludes the noise floor, so the interval lies below the sample η²
  by about (1 − η²)(G − 1)/(N − 1). Like the p-value it assumes independent normal windows.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..recurrence.measures import MEASURES

__all__ = ["summary", "explained", "explained_table", "eta2_interval", "Explained",
           "SUMMARY_STATS", "SURROGATE_STATS"]

SUMMARY_STATS = ("mean", "std", "q10", "q50", "q90")
SURROGATE_STATS = ("surr_q05", "surr_q95")
#: The level of η²'s confidence interval.
LEVEL = 0.90


def _per_point(values: np.ndarray, n_points: int) -> np.ndarray:
    return np.asarray(values, dtype=float).reshape(n_points, -1)


def summary(points: Mapping[str, np.ndarray], windows: Mapping[str, np.ndarray],
            surrogates: Mapping[str, np.ndarray] | None) -> dict[str, np.ndarray]:
    """The summary table: law, ric_um, c, c_ns_m, n_windows, then the statistics per measure.

    ``windows`` (and ``surrogates``) are ordered point by point, each point's rows together.
    """
    n_pts = len(points["ric_um"])
    out: dict[str, np.ndarray] = {k: np.asarray(points[k]) for k in ("law", "ric_um", "c",
                                                                      "c_ns_m")}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)     # all-NaN points give NaN
        for m in MEASURES:
            w = _per_point(windows[m], n_pts)
            if m == MEASURES[0]:
                out["n_windows"] = np.sum(np.isfinite(w), axis=1)
            out[f"{m}_mean"] = np.nanmean(w, axis=1)
            out[f"{m}_std"] = (np.nanstd(w, axis=1, ddof=1) if w.shape[1] > 1
                               else np.full(n_pts, math.nan))
            for q in (10, 50, 90):
                out[f"{m}_q{q}"] = np.nanquantile(w, q / 100, axis=1)
            if surrogates is not None and len(surrogates[m]):
                s = _per_point(surrogates[m], n_pts)
                out[f"{m}_surr_q05"] = np.nanquantile(s, 0.05, axis=1)
                out[f"{m}_surr_q95"] = np.nanquantile(s, 0.95, axis=1)
    return out


@dataclass(frozen=True)
class Explained:
    """How much of one measure's spread over the windows of one law is clearance."""

    measure: str
    law: str
    eta2: float          # SS_between / SS_total
    f: float             # one-way ANOVA F statistic
    p: float             # its p-value
    n_groups: int        # clearances with at least one finite window
    n_obs: int           # finite windows used
    note: str = ""       # why a value is NaN, when it is
    eta2_lo: float = math.nan     # 90 % interval of the clearance's share (noncentral F)
    eta2_hi: float = math.nan
    eta2_null: float = math.nan   # (G − 1)/(N − 1): the mean η² of pure window noise

    def to_dict(self) -> dict:
        return {"measure": self.measure, "law": self.law, "eta2": self.eta2,
                "eta2_lo": self.eta2_lo, "eta2_hi": self.eta2_hi, "eta2_null": self.eta2_null,
                "F": self.f, "p": self.p, "n_groups": self.n_groups, "n_obs": self.n_obs,
                "note": self.note}


def _groups(windows: Mapping[str, np.ndarray], measure: str, law: str) -> list[np.ndarray]:
    sel = np.asarray(windows["law"]) == law
    ric = np.asarray(windows["ric_um"])[sel]
    vals = np.asarray(windows[measure], dtype=float)[sel]
    groups = []
    for r in dict.fromkeys(ric.tolist()):
        g = vals[(ric == r) & np.isfinite(vals)]
        if g.size:
            groups.append(g)
    return groups


def explained(windows: Mapping[str, np.ndarray], measure: str, law: str,
              n_windows: int) -> Explained:
    """η², F and p of ``measure`` against the clearance for ``law`` (module docstring)."""
    nan = math.nan
    if n_windows < 2:
        return Explained(measure, law, nan, nan, nan, 0, 0,
                         "undefined with one window per clearance (windows = 1): there is no "
                         "within-clearance spread to compare with; use windows ≥ 2")
    groups = _groups(windows, measure, law)
    n_obs = int(sum(g.size for g in groups))
    if len(groups) < 2 or n_obs <= len(groups):
        return Explained(measure, law, nan, nan, nan, len(groups), n_obs,
                         "undefined: fewer than two clearances, or no clearance with two "
                         "finite windows")
    allv = np.concatenate(groups)
    grand = allv.mean()
    ss_total = float(np.sum((allv - grand) ** 2))
    # the same value everywhere (RR under a fixed recurrence rate): the sums of squares are
    # rounding noise around a mean that is not exactly that value
    if np.all(allv == allv[0]) or ss_total <= allv.size * (1e-12 * abs(grand)) ** 2:
        return Explained(measure, law, nan, nan, nan, len(groups), n_obs,
                         "undefined: the measure has the same value in every window")
    ss_between = float(sum(g.size * (g.mean() - grand) ** 2 for g in groups))
    # imported here, not above: 1.6 CPU-s holding the GIL, which the server's first sweep at
    # one window (the app's default) would pay for η² it reports as undefined
    from scipy import stats

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")    # zero within-group variance: F = inf, said below
        res = stats.f_oneway(*groups)
    note = "" if math.isfinite(res.statistic) else "no spread within clearances: F infinite"
    lo, hi = (eta2_interval(float(res.statistic), len(groups) - 1, n_obs - len(groups))
              if math.isfinite(res.statistic) else (math.nan, math.nan))
    return Explained(measure, law, ss_between / ss_total, float(res.statistic),
                     float(res.pvalue), len(groups), n_obs, note, lo, hi,
                     (len(groups) - 1) / (n_obs - 1))


def eta2_interval(f: float, df1: int, df2: int, level: float = LEVEL) -> tuple[float, float]:
    """The confidence interval of η² from the noncentral F distribution (Steiger 2004): the
    noncentralities λ at which the observed F is at the upper and lower (1 − level)/2 tails,
    as η² = λ / (λ + N) with N = df1 + df2 + 1 observations. A bound whose λ would be below 0
    is 0 (the observed F is then in that tail even without any clearance effect)."""
    from scipy import optimize, stats

    n = df1 + df2 + 1
    tail = (1 - level) / 2

    def lam(p):                                   # λ with P(F′ ≤ f | λ) = p (decreasing in λ)
        def gap(x):
            return (stats.f.cdf(f, df1, df2) if x == 0 else stats.ncf.cdf(f, df1, df2, x)) - p
        if gap(0.0) <= 0:
            return 0.0
        top = max(10.0, 2.0 * f * df1)
        while gap(top) > 0:
            top *= 4.0
        return optimize.brentq(gap, 0.0, top, rtol=1e-10)

    lo, hi = lam(1 - tail), lam(tail)
    return lo / (lo + n), hi / (hi + n)


def explained_table(windows: Mapping[str, np.ndarray], laws, n_windows: int) -> list[Explained]:
    """:func:`explained` of all 13 measures for each law: law by law (in ``laws`` order), each
    law's measures by η², largest first (NaN last)."""
    rows = []
    for law in laws:
        block = [explained(windows, m, law, n_windows) for m in MEASURES]
        block.sort(key=lambda e: (not math.isfinite(e.eta2), -e.eta2 if math.isfinite(e.eta2)
                                  else 0.0))
        rows.extend(block)
    return rows
