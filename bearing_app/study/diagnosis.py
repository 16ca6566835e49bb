"""The result of :func:`bearing_app.study.diagnose.diagnose`: the posterior over RIC and what
follows from it (docs/diagnose.md §4–5), with a one-paragraph summary and a JSON export.

The posterior uses the likelihood tempered by the reference's calibration
(:mod:`bearing_app.study.calibration`); :attr:`Diagnosis.log_likelihood` is the untempered one.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from .._io import atomic_write_text, json_text
from .._version import __version__

__all__ = ["Diagnosis", "posterior_summary", "CREDIBLE"]

#: Mass of the credible interval (central: 5 % of the posterior on either side).
CREDIBLE = 0.90


def posterior_summary(grid: np.ndarray, ll: np.ndarray, prior: np.ndarray) -> dict:
    """Posterior, MAP and central credible interval from log-likelihoods on a grid: the
    interval runs from the cell of the grid clearance where the posterior's cumulative mass
    reaches 5 % to the cell where it reaches 95 %, a cell reaching half-way to the neighbours."""
    top = np.max(ll)
    if not np.isfinite(top):
        return {"posterior": np.zeros_like(grid), "map_um": math.nan,
                "interval_um": (math.nan, math.nan)}
    w = prior * np.exp(ll - top)
    post = w / w.sum()
    cdf = np.cumsum(post)
    tail = (1.0 - CREDIBLE) / 2
    i_lo = min(int(np.searchsorted(cdf, tail)), grid.size - 1)
    i_hi = min(int(np.searchsorted(cdf, 1.0 - tail)), grid.size - 1)
    # each grid clearance stands for the cell half-way to its neighbours (the grid's ends stay)
    edges = np.concatenate(([grid[0]], 0.5 * (grid[1:] + grid[:-1]), [grid[-1]]))
    return {"posterior": post, "map_um": float(grid[int(np.argmax(post))]),
            "interval_um": (float(edges[i_lo]), float(edges[i_hi + 1]))}


def _fit_p(q_mean: float, q_scatter: float, n_windows: int, n_measures: int) -> float:
    """p-value of the fit at the best clearance: twice the smaller of two upper-tail χ² tests
    (Bonferroni), the record's mean (d degrees of freedom) and its windows' scatter about that
    mean (d(W − 1)). A record more regular than the simulated windows is not refused: the
    reference's windows start sooner after the run-in than a record usually does."""
    from scipy.stats import chi2
    if n_windows == 0 or not (math.isfinite(q_mean) and math.isfinite(q_scatter)):
        return 0.0
    p = float(chi2.sf(q_mean, n_measures))
    dof = (n_windows - 1) * n_measures
    if dof > 0:
        p = min(p, float(chi2.sf(q_scatter, dof)))
    return min(1.0, 2.0 * p)


def _kl_bits(p: np.ndarray, q: np.ndarray) -> float:
    m = p > 0
    with np.errstate(divide="ignore"):
        return float(np.sum(p[m] * (np.log2(p[m]) - np.log2(np.maximum(q[m], 1e-300)))))


@dataclass(frozen=True, eq=False)
class Diagnosis:
    """Posterior over the grid of clearances and its summaries.

    ``class_probability`` is the posterior mass of each class's RIC range; the classes overlap,
    so these need not add up to 1. ``measure_bits[name]`` is how far (Kullback–Leibler, bits)
    the posterior moves when that quantifier is left out: the measures that carried the
    decision have the largest values. ``in_range`` is False when the windows are farther from
    the best clearance's density than its own windows would be (χ² test, ``fit_p`` below
    ``p_threshold``); then no clearance is claimed and :meth:`summary` gives no class.
    """

    inputs: dict
    grid_um: np.ndarray = field(repr=False)
    posterior: np.ndarray = field(repr=False)
    log_likelihood: np.ndarray = field(repr=False)
    map_um: float
    interval_um: tuple[float, float]
    class_probability: dict
    measure_bits: dict
    in_range: bool
    fit_p: float
    p_threshold: float
    n_windows: int
    n_dropped: int
    window_s: float
    windows: dict = field(repr=False)
    trend: list = field(repr=False)
    classes: tuple = field(repr=False)
    notes: tuple = ()
    #: λ of the tempered likelihood and how it was found (Calibration.to_dict), or None
    calibration: dict | None = None
    #: the reference's curves: {quantifier: (mean, sd) over its windows per grid clearance}
    reference: dict = field(default_factory=dict, repr=False)

    @classmethod
    def from_scores(cls, density, yq, prior, inputs, classes, *, window_rows, window_index,
                    n_dropped, block, window_s, p_in_range, calibration=None,
                    block_calibration=None) -> "Diagnosis":
        grid = density.ref.grid_um
        yz = density.standardise(yq)
        notes = [f"{n} is constant over the reference and was left out" for n in density.dropped]
        lam = 1.0 if calibration is None else calibration.for_windows(yz.shape[0])
        if calibration is not None and calibration.held_out and not calibration.reached:
            notes.append(f"the posterior could not be calibrated: even tempered by λ = {lam:.3g} "
                         f"its 90 % interval held only {100 * calibration.coverage:.0f} % of the "
                         "reference's own held-out runs, so it is too narrow")
        ll, q_m, q_s = density.score(yz)
        best = posterior_summary(grid, lam * ll, prior)
        d = len(density.names)
        if yz.shape[0] == 0:
            notes.append("no window of the record could be analysed")
        i_best = int(np.argmax(ll)) if np.any(np.isfinite(ll)) else 0
        fit_p = _fit_p(float(q_m[i_best]), float(q_s[i_best]), yz.shape[0], d)
        post = best["posterior"]
        probs = {c.name: float(np.sum(post[(grid >= c.lo_um) & (grid <= c.hi_um)]))
                 for c in classes}
        bits = {}
        for j, name in enumerate(density.names):
            if d == 1:
                bits[name] = math.nan
                continue
            ll_j = density.score(yz, [c for c in range(d) if c != j])[0]
            bits[name] = _kl_bits(post, posterior_summary(grid, lam * ll_j, prior)["posterior"])
        lam_b = 1.0 if block_calibration is None else block_calibration.for_windows(block)
        trend = _trend(density, yz, prior, window_index, block, window_s, p_in_range, lam_b)
        cal = None if calibration is None else {**calibration.to_dict(), "applied": lam,
                                                "record_windows": int(yz.shape[0])}
        return cls(inputs=inputs, grid_um=grid, posterior=post, log_likelihood=ll,
                   map_um=best["map_um"], interval_um=best["interval_um"],
                   class_probability=probs, measure_bits=bits,
                   in_range=bool(yz.shape[0] > 0 and fit_p >= p_in_range), fit_p=fit_p,
                   p_threshold=p_in_range, n_windows=int(yz.shape[0]), n_dropped=n_dropped,
                   window_s=window_s, windows=window_rows, trend=trend, classes=tuple(classes),
                   notes=tuple(notes), calibration=cal, reference=_curves(density))

    def measures_by_weight(self) -> list[tuple[str, float]]:
        return sorted(((k, v) for k, v in self.measure_bits.items() if math.isfinite(v)),
                      key=lambda kv: -kv[1])

    def summary(self) -> str:
        """One paragraph: the record, the answer (or why there is none), and how sure it is."""
        i = self.inputs
        lo, hi = self.grid_um[0], self.grid_um[-1]
        head = (f"The record ({i['n_samples'] / i['fs_hz']:.3g} s, {self.n_windows} windows of "
                f"{1e3 * self.window_s:.3g} ms, {i['speed_rpm']:.6g} rpm, {i['load_n']:.4g} N, "
                f"bearing {i['bearing']}, {i['law']['name']} damping)")
        if self.n_windows == 0:
            return (f"{head} could not be compared with the simulated bearing: the RQA of none "
                    "of its windows could be computed. No clearance class is given."
                    + self._notes())
        if not self.in_range:
            return (f"{head} resembles no simulated clearance between {lo:g} and {hi:g} µm: even "
                    f"at the closest, {self.map_um:g} µm, its windows lie farther from the "
                    f"simulated ones than those lie from each other (χ² test p = "
                    f"{self.fit_p:.2g} < {self.p_threshold:g}). No clearance class is given; check "
                    "the speed, the load, the units and the bearing, or the record is not the "
                    "kind of vibration this model makes." + self._notes())
        top = ", ".join(f"{k} ({v:.2g} bits)" for k, v in self.measures_by_weight()[:3])
        cls = ", ".join(f"{c.name} ({c.lo_um:g}–{c.hi_um:g} µm) {100 * self.class_probability[c.name]:.0f} %"
                        for c in self.classes)
        return (f"{head} resembles the simulated bearing at RIC {self.map_um:g} µm (most probable "
                f"on a grid of {lo:g}–{hi:g} µm; 90 % credible interval {self.interval_um[0]:g}–"
                f"{self.interval_um[1]:g} µm). Class probabilities: {cls} (the classes overlap, "
                f"so these need not add up to 100 %). The measures that carried the decision: "
                f"{top}. The windows fit the simulated ones as well as those fit each other "
                f"(χ² test p = {self.fit_p:.2g} ≥ {self.p_threshold:g}); the posterior is "
                "conditional on the model, the given speed, load and damping law"
                + self._calibration_text() + "." + self._notes())

    def _calibration_text(self) -> str:
        c = self.calibration
        if not c or not c["held_out"]:
            return ""
        return (f", and its likelihood is tempered by λ = {c['applied']:.3g} so that the 90 % "
                f"intervals of the reference's own held-out runs held their clearance "
                f"{100 * c['coverage']:.0f} % of the time (untempered: "
                f"{100 * c['coverage_untempered']:.0f} %)")

    def _notes(self) -> str:
        extra = list(self.notes)
        if self.n_dropped:
            extra.append(f"{self.n_dropped} window(s) could not be analysed and were left out")
        return "" if not extra else " Notes: " + "; ".join(extra) + "."

    def to_dict(self) -> dict:
        return {"version": __version__, "inputs": self.inputs,
                "result": {"in_range": self.in_range, "fit_p": self.fit_p,
                           "p_threshold": self.p_threshold,
                           "map_um": self.map_um if self.in_range else None,
                           "closest_um": self.map_um,
                           "interval_um": list(self.interval_um) if self.in_range else None,
                           "class_probability": self.class_probability if self.in_range else None,
                           "measure_bits": self.measure_bits, "n_windows": self.n_windows,
                           "n_dropped": self.n_dropped, "window_s": self.window_s,
                           "notes": list(self.notes), "calibration": self.calibration,
                           "summary": self.summary()},
                "grid_um": self.grid_um.tolist(), "posterior": self.posterior.tolist(),
                "windows": {k: np.asarray(v).tolist() for k, v in self.windows.items()},
                "trend": self.trend}

    def to_json(self, path=None) -> str:
        """JSON with every input, the result, the posterior and each window's quantifiers."""
        text = json_text(self.to_dict())
        if path is not None:
            atomic_write_text(path, text)
        return text


def _curves(density) -> dict:
    """Mean and standard deviation of each compared quantifier over the reference's windows,
    per grid clearance (in the quantifier's own units): the sweep curves a record is read on."""
    out = {}
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)       # a clearance of no valid window
        for j, name in enumerate(density.ref.names):
            v = density.ref.values[:, :, j]
            out[name] = (np.nanmean(v, axis=1), np.nanstd(v, axis=1))
    return out


def _trend(density, yz, prior, window_index, block, window_s, p_in_range, lam=1.0) -> list:
    """Per block of ``block`` consecutive windows: its own MAP, interval and fit, with times."""
    n = yz.shape[0]
    if n < 2 * block:
        return []
    out = []
    grid = density.ref.grid_um
    for b in range(n // block):
        sl = slice(b * block, (b + 1) * block)
        ll, q_m, q_s = density.score(yz[sl])
        s = posterior_summary(grid, lam * ll, prior)
        i_best = int(np.argmax(ll))
        p = _fit_p(float(q_m[i_best]), float(q_s[i_best]), block, len(density.names))
        idx = window_index[sl]
        out.append({"t_start_s": float(idx[0] * window_s), "t_end_s": float((idx[-1] + 1) * window_s),
                    "map_um": s["map_um"], "interval_um": list(s["interval_um"]),
                    "fit_p": p, "in_range": bool(p >= p_in_range)})
    return out
