"""η²'s uncertainty: its noise floor and its noncentral-F interval, checked by simulation."""

import math

import numpy as np
from scipy import stats

from bearing_app.recurrence.measures import MEASURES
from bearing_app.study.spread import eta2_interval, explained


def _windows(groups):
    """A windows table of one law whose DET values are ``groups`` (one array per RIC)."""
    ric = np.concatenate([np.full(g.size, float(i + 1)) for i, g in enumerate(groups)])
    vals = np.concatenate(groups)
    table = {"law": np.full(vals.size, "stepped"), "ric_um": ric}
    for m in MEASURES:
        table[m] = vals
    return table


def test_the_interval_covers_the_population_share_nine_times_in_ten():
    g, k, n = 10, 8, 80
    mu = np.linspace(-1, 1, g) * 0.6                 # σ = 1 within clearances
    lam = k * np.sum((mu - mu.mean()) ** 2)
    share = lam / (lam + n)                           # the population η², Steiger's λ/(λ + N)
    rng = np.random.default_rng(7)
    hits = 0
    reps = 400
    for _ in range(reps):
        groups = [rng.normal(m, 1.0, k) for m in mu]
        e = explained(_windows(groups), "DET", "stepped", k)
        hits += e.eta2_lo <= share <= e.eta2_hi
    # binomial sd at 0.9 and 400 draws is 0.015: ±3 sd
    assert 0.855 <= hits / reps <= 0.945, hits / reps


def test_the_noise_floor_is_the_mean_eta2_of_pure_noise():
    g, k = 12, 5
    rng = np.random.default_rng(3)
    etas = [explained(_windows([rng.normal(0, 1, k) for _ in range(g)]), "L", "stepped", k).eta2
            for _ in range(1500)]
    e = explained(_windows([rng.normal(0, 1, k) for _ in range(g)]), "L", "stepped", k)
    assert e.eta2_null == (g - 1) / (g * k - 1)
    se = np.std(etas) / math.sqrt(len(etas))
    assert abs(np.mean(etas) - e.eta2_null) < 4 * se


def test_the_bounds_put_the_observed_F_at_the_tails():
    df1, df2 = 49, 350
    n = df1 + df2 + 1
    for f in (1.8, 5.0, 40.0):
        lo, hi = eta2_interval(f, df1, df2)
        lam_lo, lam_hi = lo * n / (1 - lo), hi * n / (1 - hi)
        assert math.isclose(stats.ncf.sf(f, df1, df2, lam_lo), 0.05, rel_tol=1e-6)
        assert math.isclose(stats.ncf.cdf(f, df1, df2, lam_hi), 0.05, rel_tol=1e-6)
    # an F that chance alone reaches 1 time in 20 or more: the lower bound is 0
    assert eta2_interval(stats.f.ppf(0.9, df1, df2), df1, df2)[0] == 0.0
    assert eta2_interval(stats.f.ppf(0.01, df1, df2), df1, df2) == (0.0, 0.0)


def test_k_equal_one_leaves_the_interval_undefined():
    e = explained(_windows([np.array([1.0]), np.array([2.0])]), "DET", "stepped", 1)
    assert math.isnan(e.eta2) and math.isnan(e.eta2_lo) and math.isnan(e.eta2_null)
