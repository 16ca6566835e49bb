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
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..recurrence.measures import MEASURES

__all__ = ["summary", "explained", "explained_table", "Explained", "SUMMARY_STATS",
           "SURROGATE_STATS"]

SUMMARY_STATS = ("mean", "std", "q10", "q50", "q90")
SURROGATE_STATS = ("surr_q05", "surr_q95")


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

    def to_dict(self) -> dict:
        return {"measure": self.measure, "law": self.law, "eta2": self.eta2, "F": self.f,
                "p": self.p, "n_groups": self.n_groups, "n_obs": self.n_obs, "note": self.note}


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
    from scipy import stats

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
    if ss_total == 0.0:
        return Explained(measure, law, nan, nan, nan, len(groups), n_obs,
                         "undefined: the measure has the same value in every window")
    ss_between = float(sum(g.size * (g.mean() - grand) ** 2 for g in groups))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")    # zero within-group variance: F = inf, said below
        res = stats.f_oneway(*groups)
    note = "" if math.isfinite(res.statistic) else "no spread within clearances: F infinite"
    return Explained(measure, law, ss_between / ss_total, float(res.statistic),
                     float(res.pvalue), len(groups), n_obs, note)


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
