"""The statistics behind the notebooks' verdicts on the paper's claims (numbers, no figures).

Each function reads one or two :class:`~bearing_app.study.sweep.SweepResult` objects — the
quantifiers over the clearance grid, per damping law — and returns plain numbers or a pandas
DataFrame. Two runs ``a`` and ``b`` of "the same" sweep (another window of the same steady
state) give the noise floor: only what both runs show is read as an effect of the clearance.

* :func:`pure_zones` — the parts of each clearance class that belong to no other class;
* :func:`replicate_agreement` — how much of a curve's variation over RIC survives a second run;
* :func:`level_changes` — class-to-class level changes that exceed the noise in both runs;
* :func:`roughness` — point-to-point jitter of a curve (does variable damping smooth it?);
* :func:`contrast` — two clearances side by side (the paper's Fig. 3/4 comparison);
* :func:`decision_scores` — the criteria of notebook 04, built from the functions above;
* :func:`sweep_from_frame` — a SweepResult from a table of its rows, so that all of this applies
  to a CSV export read back.

Plain NumPy and pandas: the plots of the same results are in :mod:`bearing_app.figures`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .classes import CLEARANCE_CLASSES
from .palette import PAPER_NINE

__all__ = ["PAPER_NINE", "pure_zones", "replicate_agreement", "level_changes", "roughness",
           "contrast", "decision_scores", "sweep_from_frame"]
# PAPER_NINE (from .palette) is the default measure set of every function here.


def pure_zones(step_um: float = 1.0) -> dict[str, tuple[float, float]]:
    """For each class, the (lo, hi) RIC range in µm covered by that class alone (Table II):
    C2 1–5, CN 12–17, C3 24–29, C4 37–51 — the clearances that name exactly one class.

    Computed on the grid lo, lo + step_um, …, hi of each class: the smallest and largest grid
    clearance r with #{classes containing r} = 1.
    """
    out = {}
    for c in CLEARANCE_CLASSES:
        grid = np.arange(c.lo_um, c.hi_um + 0.5 * step_um, step_um)
        own = [r for r in grid if sum(o.contains(r) for o in CLEARANCE_CLASSES) == 1]
        out[c.name] = (float(min(own)), float(max(own)))
    return out


def _aligned(a, b, law: str, measure: str):
    """The curves of ``measure`` for ``law`` in both runs, on their common RIC grid:
    (x, y_a, y_b); ValueError if the grids differ."""
    xa, ya = a.curve(law, measure)
    xb, yb = b.curve(law, measure)
    if xa.shape != xb.shape or not np.allclose(xa, xb):
        raise ValueError("the two sweeps must have the same clearance grid")
    return np.asarray(xa, float), np.asarray(ya, float), np.asarray(yb, float)


def replicate_agreement(a, b, measures: Sequence[str] = PAPER_NINE, laws=None):
    """How reproducible each curve is between two equivalent runs ``a`` and ``b``.

    For each law and measure, over the clearances where both runs are finite:
    ``reproducibility`` = 1 − σ²_noise / σ²_curve, where σ²_noise = mean((a − b)²)/2 is the
    variance a single run adds at a point and σ²_curve = (var(a) + var(b))/2 the variance of a
    run's values over RIC. 1 means the curve's shape is all signal, 0 means it is all noise
    (negative: the runs disagree more than the curve varies).
    ``noise`` = sqrt(σ²_noise), ``spread`` = sqrt(σ²_curve), in the measure's units.
    Returns a DataFrame with columns law, measure, noise, spread, reproducibility.
    """
    import pandas as pd
    laws = a.laws if laws is None else laws
    rows = []
    for law in laws:
        for m in measures:
            _, ya, yb = _aligned(a, b, law, m)
            ok = np.isfinite(ya) & np.isfinite(yb)
            ya, yb = ya[ok], yb[ok]
            s2 = float(np.mean((ya - yb) ** 2) / 2) if ya.size else math.nan
            v = float((ya.var() + yb.var()) / 2) if ya.size else math.nan
            rows.append({"law": law, "measure": m, "noise": math.sqrt(s2),
                         "spread": math.sqrt(v) if v == v else math.nan,
                         "reproducibility": 1 - s2 / v if v > 0 else math.nan})
    return pd.DataFrame(rows)


def _welch_t(u: np.ndarray, v: np.ndarray) -> float:
    """Welch's t of the step from sample ``u`` to sample ``v`` (NaNs dropped):
    t = (mean(v) − mean(u)) / sqrt(s²_u/n_u + s²_v/n_v), s² with ddof = 1.
    NaN if either sample has fewer than 2 values; ±inf (0 if the means are equal) when both
    samples are constant."""
    u, v = u[np.isfinite(u)], v[np.isfinite(v)]
    if u.size < 2 or v.size < 2:
        return math.nan
    se = math.sqrt(u.var(ddof=1) / u.size + v.var(ddof=1) / v.size)
    d = float(v.mean() - u.mean())
    if se == 0:
        return 0.0 if d == 0 else math.copysign(math.inf, d)
    return d / se


def _zone_step(x, y, lo_hi_1, lo_hi_2):
    """Mean of ``y`` in the two RIC zones [lo, hi] (NaN for an empty zone) and Welch's t of
    the step from the first to the second."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    u = y[(x >= lo_hi_1[0]) & (x <= lo_hi_1[1])]
    v = y[(x >= lo_hi_2[0]) & (x <= lo_hi_2[1])]
    mean_u = float(np.nanmean(u)) if u.size else math.nan
    mean_v = float(np.nanmean(v)) if v.size else math.nan
    return mean_u, mean_v, _welch_t(u, v)


def level_changes(a, b=None, measures: Sequence[str] = PAPER_NINE, laws=None, t_crit: float = 3.0):
    """Level changes between neighbouring pure class zones (C2→CN, CN→C3, C3→C4).

    The zones are those of :func:`pure_zones`. For each step, Welch's t of the two zones' values
    (t = Δmean / sqrt(s²₁/n₁ + s²₂/n₂)) is computed in run ``a`` and, if given, in the
    replicate ``b``. A change counts as *robust* when |t| > ``t_crit`` in every run, with the
    same sign. Returns a DataFrame with one row per (law, measure, step): the zone means of ``a``
    (columns ``<zone>_a``, and ``<zone>_b``), ``t_a`` (``t_b``) and the ``robust`` flag.
    """
    import pandas as pd
    zones = pure_zones()
    names = list(zones)
    laws = a.laws if laws is None else laws
    rows = []
    for law in laws:
        for m in measures:
            runs = [a.curve(law, m)] + ([b.curve(law, m)] if b is not None else [])
            for z1, z2 in zip(names[:-1], names[1:]):
                row = {"law": law, "measure": m, "step": f"{z1}→{z2}"}
                ts = []
                for tag, (x, y) in zip("ab", runs):
                    row[f"{z1}_{tag}"], row[f"{z2}_{tag}"], t = _zone_step(x, y, zones[z1],
                                                                           zones[z2])
                    row[f"t_{tag}"] = t
                    ts.append(t)
                row["robust"] = bool(all(np.isfinite(t) and abs(t) > t_crit for t in ts)
                                     and len({np.sign(t) for t in ts}) == 1)
                rows.append(row)
    return pd.DataFrame(rows)


def roughness(result, measure: str, law: str, *, ric_max_um: float = 44.0) -> float:
    """Median absolute change of ``measure`` between neighbouring clearances, RIC ≤ ric_max_um:
    median_k |y(r_(k+1)) − y(r_k)| over the finite differences.

    (Above 45 µm the paper's stepped law equals the constant one, so comparisons of smoothness
    stop at 44 µm by default.) NaN when no difference is finite.
    """
    x, y = result.curve(law, measure)
    x, y = np.asarray(x, float), np.asarray(y, float)
    sel = x <= ric_max_um
    d = np.abs(np.diff(y[sel]))
    d = d[np.isfinite(d)]
    return float(np.median(d)) if d.size else math.nan


def contrast(result, law: str, ric_um: Sequence[float] = (15.0, 42.0),
             columns: Sequence[str] = ("DET", "L", "LAM", "TT", "rms_m_s2", "peak_m_s2",
                                       "contact_loss")):
    """The rows of ``result`` at the given clearances for one law, as a small DataFrame indexed
    by RIC [µm], with the damping c̃ and ``columns`` (no statistic: the values as computed)."""
    df = result.to_pandas()
    df = df[df["law"] == law]
    out = df[df["ric_um"].isin(list(ric_um))][["ric_um", "c", *columns]]
    return out.set_index("ric_um")


def _value_at(res, law: str, col: str, r: float) -> float:
    """The value of ``col`` for ``law`` at RIC ``r`` µm (ValueError if r is not on the grid)."""
    x, y = res.curve(law, col)
    k = np.flatnonzero(np.isclose(x, r))
    if k.size == 0:
        raise ValueError(f"RIC {r:g} µm is not on the sweep's grid")
    return float(y[k[0]])


def _fig34(res, r_small: float, r_large: float):
    """The Fig. 3/4 contrast with stepped damping in one run: (holds, contact loss at r_small
    and r_large, RMS ratio large/small, L at r_small and r_large, (1 − DET) ratio large/small)."""
    def at(col, r):
        return _value_at(res, "stepped", col, r)
    cl_s, cl_l = at("contact_loss", r_small), at("contact_loss", r_large)
    rms = at("rms", r_large) / at("rms", r_small)
    l_s, l_l = at("L", r_small), at("L", r_large)
    iso = (1 - at("DET", r_large)) / max(1 - at("DET", r_small), 1e-12)
    ok = cl_s == 0 and cl_l > 0.05 and rms > 1.5 and l_s > l_l and iso > 1.5
    return ok, cl_s, cl_l, rms, l_s, l_l, iso


def decision_scores(a, b, *, r_small: float = 15.0, r_large: float = 42.0,
                    measures: Sequence[str] = PAPER_NINE) -> dict:
    """The operating-point criteria of notebook 04, from two equivalent sweeps ``a`` and ``b``
    (constant and stepped laws, the same grid; ``b`` another window of the same steady state).

    * ``fig34``: the paper's Fig. 3/4 contrast with stepped damping, in both runs — at
      ``r_small`` every sample has a ball in contact (contact loss = 0), at ``r_large`` more
      than 5 % have none, RMS(r_large)/RMS(r_small) > 1.5, the mean diagonal length L falls
      (L(r_small) > L(r_large)) and the fraction of recurrences off diagonal lines grows:
      (1 − DET(r_large)) / (1 − DET(r_small)) > 1.5 (``isolated_ratio``);
    * ``steps_stepped`` / ``steps_constant``: robust class-to-class level changes summed over
      the measures (:func:`level_changes` of a and b, at most 3 per measure);
    * ``repro_stepped`` / ``repro_constant``: median :func:`replicate_agreement` over measures;
    * ``smooth_ratio``: median over measures of roughness(stepped)/roughness(constant), RIC ≤ 44
      (:func:`roughness`, run a; measures whose ratio is not finite are left out).
    Also the run-``a`` values at the two clearances (contact loss, RMS ratio, DET, L).
    """
    ok_a, cl_s, cl_l, rms, l_s, l_l, iso = _fig34(a, r_small, r_large)
    ok_b = _fig34(b, r_small, r_large)[0]
    lc = level_changes(a, b, measures)
    rep = replicate_agreement(a, b, measures)
    ratios = [roughness(a, m, "stepped") / roughness(a, m, "constant") for m in measures]
    ratios = [r for r in ratios if np.isfinite(r)]
    return {
        "contact_loss_small": cl_s, "contact_loss_large": cl_l, "rms_ratio": rms,
        "DET_small": _value_at(a, "stepped", "DET", r_small),
        "DET_large": _value_at(a, "stepped", "DET", r_large),
        "L_small": l_s, "L_large": l_l, "isolated_ratio": iso,
        "fig34": bool(ok_a and ok_b),
        "steps_stepped": int(lc[(lc.law == "stepped") & lc.robust].shape[0]),
        "steps_constant": int(lc[(lc.law == "constant") & lc.robust].shape[0]),
        "repro_stepped": float(rep[rep.law == "stepped"].reproducibility.median()),
        "repro_constant": float(rep[rep.law == "constant"].reproducibility.median()),
        "smooth_ratio": float(np.median(ratios)) if ratios else math.nan,
    }


def sweep_from_frame(frame):
    """A :class:`~bearing_app.study.sweep.SweepResult` from a table of its rows (e.g. a CSV export
    read back, or one slice of stacked sweeps), so the statistics above apply to it: every
    column of ``frame`` becomes a column of the result, ``law`` as strings."""
    from .sweep import SweepResult
    cols = {k: np.asarray(frame[k].to_numpy()) for k in frame.columns}
    cols["law"] = np.asarray(frame["law"].astype(str).to_numpy())
    return SweepResult(cols, {})
