"""The density and posterior of a diagnosis (bearing_app.study.reference, .diagnosis) on
synthetic ensembles with known answers, against scipy's multivariate normal and a naive
transcription of the pooled, shrunk covariance of docs/diagnose.md §3."""

import numpy as np
import pytest
from scipy.stats import multivariate_normal

from bearing_app.study.classes import CLEARANCE_CLASSES
from bearing_app.study.diagnosis import Diagnosis, posterior_summary
from bearing_app.study.reference import POOL_UM, SHRINK, Density, Reference

GRID = np.arange(1.0, 51.0, 1.0)
NAMES = ("a", "b", "c")


def _curves(r):
    """Three quantifiers whose means move with the clearance (one of them not monotonically)."""
    return np.stack([0.1 * r, np.sin(r / 8.0), 0.02 * (r - 25.0) ** 2 / 10], axis=-1)


def _reference(k=8, seed=0, sd=0.15):
    rng = np.random.default_rng(seed)
    mean = _curves(GRID)[:, None, :]
    vals = mean + sd * rng.standard_normal((GRID.size, k, 3))
    return Reference(GRID, vals, NAMES, {})


def _naive_ll(ref, y, g):
    """docs/diagnose.md §3 written out: standardise; pool the within-run scatter over ±POOL_UM
    and shrink it; a straight line through the run means for μ and the variance about it
    beyond Σ_w/K for B; then ∏_w N(y_w; m, Σ_w) integrated over m ~ N(μ, B + Σ_w/K), through
    the identity ∏ N(y_w; m, Σ) = N(ȳ; m, Σ/W) · ∏ N(y_w; ȳ, Σ) / N(ȳ; ȳ, Σ/W)."""
    flat = ref.values.reshape(-1, 3)
    mu0, sd0 = flat.mean(0), flat.std(0)
    z = (ref.values - mu0) / sd0
    k = z.shape[1]
    near = [i for i in range(GRID.size) if abs(GRID[i] - GRID[g]) <= POOL_UM]
    dev = np.concatenate([z[i] - z[i].mean(0) for i in near])
    sw = dev.T @ dev / (dev.shape[0] - len(near))
    sw = (1 - SHRINK) * sw + SHRINK * np.diag(np.diag(sw))
    x = GRID[near] - GRID[g]
    means = np.array([z[i].mean(0) for i in near])
    b = np.zeros(3)
    mu = np.zeros(3)
    for j in range(3):
        slope, icpt = np.polyfit(x, means[:, j], 1)
        mu[j] = icpt
        resid = means[:, j] - (icpt + slope * x)
        b[j] = max(np.sum(resid ** 2) / (len(near) - 2) - sw[j, j] / k, 0.0)
    yz = (y - mu0) / sd0
    w = yz.shape[0]
    ybar = yz.mean(0)
    ll = multivariate_normal(mu, sw / k + np.diag(b) + sw / w).logpdf(ybar)
    ll += sum(multivariate_normal(ybar, sw).logpdf(v) for v in yz)
    ll -= multivariate_normal(ybar, sw / w).logpdf(ybar)
    return ll


def test_log_likelihood_is_the_hierarchical_gaussian_written_out_with_scipy():
    ref = _reference()
    dens = Density(ref)
    y = _curves(np.array([17.3, 17.3, 17.3])) + np.array([[0.1], [-0.05], [0.2]])
    ll, q_mean, q_scatter = dens.score(dens.standardise(y))
    for g in (0, 5, 16, 30, 49):
        assert ll[g] == pytest.approx(_naive_ll(ref, y, g), rel=1e-9)
    assert q_mean.shape == q_scatter.shape == (GRID.size,)


def test_truth_inside_the_90_percent_interval_for_most_seeds():
    """Windows drawn from the ensemble's own law at clearances between grid points."""
    ref = _reference(k=8, seed=1)
    dens = Density(ref)
    prior = np.full(GRID.size, 1 / GRID.size)
    rng = np.random.default_rng(2)
    hits, n = 0, 60
    for _ in range(n):
        r = rng.uniform(5, 45)
        y = _curves(np.full(5, r)) + 0.15 * rng.standard_normal((5, 3))
        ll = dens.score(dens.standardise(y))[0]
        lo, hi = posterior_summary(GRID, ll, prior)["interval_um"]
        hits += lo <= r <= hi
    assert hits / n >= 0.75, hits


def test_in_range_for_the_ensembles_own_windows_and_not_for_a_foreign_signal():
    ref = _reference(k=8, seed=3)
    dens = Density(ref)
    rng = np.random.default_rng(4)
    prior = np.full(GRID.size, 1 / GRID.size)
    own = _curves(np.full(6, 30.0)) + 0.15 * rng.standard_normal((6, 3))
    foreign = own + np.array([0.0, 3.0, -2.0])        # far from every clearance's cloud
    kw = dict(window_rows={}, window_index=np.arange(6), n_dropped=0, block=3, window_s=0.1,
              p_in_range=1e-3)
    inputs = {"n_samples": 100, "fs_hz": 1000.0, "speed_rpm": 1.0, "load_n": 1.0,
              "bearing": "6309", "law": {"name": "constant"}}
    d_own = Diagnosis.from_scores(dens, own, prior, inputs, CLEARANCE_CLASSES, **kw)
    d_far = Diagnosis.from_scores(dens, foreign, prior, inputs, CLEARANCE_CLASSES, **kw)
    assert d_own.in_range and abs(d_own.map_um - 30) <= 2
    assert not d_far.in_range and "No clearance class is given" in d_far.summary()
    assert "C3" not in d_far.summary() and "C3" in d_own.summary()
    assert len(d_own.trend) == 2 and all(b["in_range"] for b in d_own.trend)
    # class mass = posterior mass of the class's range, computed here directly
    c3 = [c for c in CLEARANCE_CLASSES if c.name == "C3"][0]
    mask = (GRID >= c3.lo_um) & (GRID <= c3.hi_um)
    assert d_own.class_probability["C3"] == pytest.approx(d_own.posterior[mask].sum())


def test_a_measure_that_carries_no_information_gets_no_weight():
    rng = np.random.default_rng(5)
    vals = np.concatenate([_reference(seed=6).values[:, :, :2],
                           rng.standard_normal((GRID.size, 8, 1))], axis=2)  # c: pure noise
    dens = Density(Reference(GRID, vals, NAMES, {}))
    y = np.column_stack([_curves(np.full(5, 22.0))[:, :2], rng.standard_normal(5)])
    d = Diagnosis.from_scores(dens, y + 0.05 * rng.standard_normal(y.shape),
                              np.full(GRID.size, 1 / GRID.size),
                              {"n_samples": 1, "fs_hz": 1.0, "speed_rpm": 1, "load_n": 1,
                               "bearing": "6309", "law": {"name": "constant"}},
                              CLEARANCE_CLASSES, window_rows={}, window_index=np.arange(5),
                              n_dropped=0, block=7, window_s=0.1, p_in_range=1e-3)
    bits = d.measure_bits
    assert bits["c"] < bits["a"] and bits["c"] < bits["b"]


def test_posterior_summary_cells_and_flat_prior():
    grid = np.array([0.0, 1.0, 2.0, 3.0])
    s = posterior_summary(grid, np.array([-np.inf, 0.0, -np.inf, -np.inf]), np.full(4, 0.25))
    assert s["map_um"] == 1.0 and s["interval_um"] == (0.5, 1.5)
    s = posterior_summary(grid, np.zeros(4), np.full(4, 0.25))
    assert s["interval_um"] == (0.0, 3.0)
