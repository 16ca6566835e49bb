"""Properties (hypothesis): symmetry, ranges, the fixed-rate target, invariances, time reversal."""

import math

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import bearing_app as ba
import naive
from bearing_app.recurrence.lines import WHITE_ALL, diagonal_histogram, vertical_statistics
from bearing_app.recurrence.measures import rqa

SETTINGS = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])
metrics = st.sampled_from(["euclidean", "max", "manhattan"])
conventions = st.sampled_from(["crp", "pyunicorn"])


@st.composite
def series(draw, min_n=12, max_n=90):
    """Floats with many exact ties (small integers mixed with arbitrary values)."""
    n = draw(st.integers(min_n, max_n))
    elem = st.one_of(st.integers(-4, 4).map(float),
                     st.floats(-50, 50, allow_nan=False, allow_infinity=False))
    return np.array(draw(st.lists(elem, min_size=n, max_size=n)))


@st.composite
def embedding(draw, n):
    m = draw(st.integers(1, 4))
    tau = draw(st.integers(1, 3))
    assume((m - 1) * tau < n - 3)
    n_vec = n - (m - 1) * tau
    theiler = draw(st.integers(0, min(3, n_vec - 1)))
    return m, tau, theiler


def _nonconstant(x):
    return np.ptp(x) > 0


def _same(a, b):
    return all((math.isnan(a[k]) and math.isnan(b[k])) or a[k] == b[k] for k in ba.MEASURES)


@SETTINGS
@given(data=st.data(), metric=metrics, convention=conventions,
       rate=st.floats(0.01, 0.6), use_eps=st.booleans())
def test_symmetric_and_ratios_in_unit_interval(data, metric, convention, rate, use_eps):
    x = data.draw(series())
    assume(_nonconstant(x))
    m, tau, w = data.draw(embedding(len(x)))
    threshold = ba.FixedThreshold(rate * 3) if use_eps else ba.FixedRecurrenceRate(rate)
    res = rqa(x, m=m, tau=tau, threshold=threshold, metric=metric, theiler=w,
              convention=convention)
    R = res.recurrence.matrix
    assert np.array_equal(R, R.T)
    for key in ("RR", "DET", "LAM", "Clust", "Trans"):
        v = res[key]
        assert math.isnan(v) or 0.0 <= v <= 1.0, (key, v)


@SETTINGS
@given(data=st.data(), metric=metrics, convention=conventions, rate=st.floats(0.01, 0.5))
def test_fixed_rate_selects_the_defined_rank_with_ties(data, metric, convention, rate):
    """K counts exactly the pairs with d ≤ ε (crp) or d < ε (pyunicorn), and ε is the rank the
    rule names: fewer than k pairs below it, at least k up to it (ties included)."""
    x = data.draw(series(max_n=60))
    assume(_nonconstant(x))
    m, tau, w = data.draw(embedding(len(x)))
    rm = ba.recurrence_matrix(x, m, tau, ba.FixedRecurrenceRate(rate), metric=metric,
                              theiler=w, convention=convention, normalize=False)
    n = rm.n
    emb = naive.rqa_embed(x, m, tau)
    d = np.array([naive.rqa_distance(emb[i], emb[j], metric)
                  for i in range(n) for j in range(n) if j - i >= max(w, 1)])
    upper = int(np.triu(rm.matrix, max(w, 1)).sum())
    if convention == "crp":
        pairs = len(d) + (n if w == 0 else 0)
        k = math.ceil(rate * pairs)
        below = np.count_nonzero(d < rm.eps) + (n if w == 0 and rm.eps > 0 else 0)
        upto = np.count_nonzero(d <= rm.eps) + (n if w == 0 else 0)
        assert below < k <= upto
        assert upper == np.count_nonzero(d <= rm.eps)
    else:
        assert upper == np.count_nonzero(d < rm.eps)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(40, 160), m=st.integers(1, 4),
       tau=st.integers(1, 3), metric=st.sampled_from(["euclidean", "manhattan"]),
       rate=st.floats(0.01, 0.5), convention=conventions)
def test_fixed_rate_hits_target_within_one_pair(seed, n, m, tau, metric, rate, convention):
    """Continuous data (no ties): crp gives RR = ⌈qM⌉/M exactly (within one pair of q);
    pyunicorn's index rule gives K = k0 or k0 − 1 with k0 = int(q·(N² − 1)) (every pair counts
    twice in the N² list), i.e. within 2 + q entries (one and a half pairs) of q·N²."""
    x = np.random.default_rng(seed).standard_normal(n)
    res = rqa(x, m=m, tau=tau, threshold=ba.FixedRecurrenceRate(rate), metric=metric,
              convention=convention)
    n_vec = res.recurrence.n
    if convention == "crp":
        n_pairs = (n_vec - 1) * n_vec // 2
        assert abs(res["RR"] - rate) < 1.0 / n_pairs
        assert res.recurrence.recurrence_count == 2 * math.ceil(rate * n_pairs)
    else:
        k0 = int(rate * (n_vec * n_vec - 1))
        K = res.recurrence.recurrence_count
        if k0 < n_vec:                       # ε is one of the N zero self-distances
            assert res.eps == 0.0 and K == 0
        else:
            assert K in (k0 - 1, k0)
            assert abs(K - rate * n_vec ** 2) <= 2.0 + rate + 1e-9


@SETTINGS
@given(data=st.data(), metric=metrics, convention=conventions, rate=st.floats(0.02, 0.5),
       shift=st.integers(-1000, 1000), power=st.integers(-10, 10))
def test_fixed_rate_invariant_to_exact_shift_and_scale(data, metric, convention, rate, shift,
                                                       power):
    """x → 2^p·x + b is exact for small-integer series: R and every measure stay identical."""
    n = data.draw(st.integers(12, 80))
    x = np.array(data.draw(st.lists(st.integers(-20, 20), min_size=n, max_size=n)), float)
    assume(_nonconstant(x))
    m, tau, w = data.draw(embedding(n))
    y = x * 2.0 ** power + shift
    kw = dict(m=m, tau=tau, threshold=ba.FixedRecurrenceRate(rate), metric=metric,
              theiler=w, convention=convention, normalize=False)
    a, b = rqa(x, **kw), rqa(y, **kw)
    assert np.array_equal(a.recurrence.matrix, b.recurrence.matrix)
    assert b.eps == a.eps * 2.0 ** power
    assert _same(a, b)


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(0.5, 4.0), shift=st.floats(-10, 10),
       rate=st.floats(0.02, 0.5), metric=metrics)
def test_crp_zscore_makes_fixed_threshold_invariant_too(seed, scale, shift, rate, metric):
    """With crp's z-score even a fixed ε is invariant to x → a·x + b (continuous data)."""
    x = np.random.default_rng(seed).standard_normal(120)
    kw = dict(m=3, tau=2, threshold=ba.FixedThreshold(0.2 + rate), metric=metric)
    a, b = rqa(x, **kw), rqa(scale * x + shift, **kw)
    assert np.array_equal(a.recurrence.matrix, b.recurrence.matrix)


@st.composite
def symmetric_matrix(draw):
    n = draw(st.integers(2, 40))
    p = draw(st.floats(0.0, 1.0))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    upper = np.triu(rng.random((n, n)) < p, 1)
    diag = np.diag(rng.random(n) < draw(st.floats(0.0, 1.0)))
    return (upper | upper.T | diag).astype(np.uint8)


@SETTINGS
@given(R=symmetric_matrix(), convention=conventions, w=st.integers(0, 3),
       lmin=st.integers(1, 3), vmin=st.integers(1, 3))
def test_line_histograms_and_measures_unchanged_by_time_reversal(R, convention, w, lmin,
                                                                 vmin):
    assume(w <= len(R) - 1)
    flipped = R[::-1, ::-1].copy()
    a = ba.rqa_from_matrix(R, lmin=lmin, vmin=vmin, theiler=w, convention=convention)
    b = ba.rqa_from_matrix(flipped, lmin=lmin, vmin=vmin, theiler=w, convention=convention)
    n = a.recurrence.n
    for loi in (False, True):
        assert np.array_equal(diagonal_histogram(a.recurrence.bits, n, loi),
                              diagonal_histogram(b.recurrence.bits, n, loi))
    va, wa, sa = vertical_statistics(a.recurrence.bits, n, WHITE_ALL)
    vb, wb, sb = vertical_statistics(b.recurrence.bits, n, WHITE_ALL)
    assert np.array_equal(va, vb) and np.array_equal(wa, wb)
    assert sa[0] == sb[0] and sa[1] == sb[1]                       # T1 sums
    # T2 (restart times) is not symmetric in time by definition; everything else is
    for key in ba.MEASURES:
        if key in ("T2",) and convention == "crp":
            continue
        va_, vb_ = a[key], b[key]
        assert (math.isnan(va_) and math.isnan(vb_)) or abs(va_ - vb_) <= 1e-12, key


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(20, 120), m=st.integers(1, 4),
       tau=st.integers(1, 3), rate=st.floats(0.02, 0.5))
def test_reversed_series_gives_reversed_matrix_under_max_norm(seed, n, m, tau, rate):
    """Reversing x reverses each delay vector's coordinates; the max norm does not depend on
    their order, so R of the reversed series is R flipped on both axes, bit for bit."""
    x = np.random.default_rng(seed).standard_normal(n)
    kw = dict(threshold=ba.FixedRecurrenceRate(rate), metric="max", normalize=False)
    a = ba.recurrence_matrix(x, m, tau, **kw)
    b = ba.recurrence_matrix(x[::-1].copy(), m, tau, **kw)
    assert np.array_equal(b.matrix, a.matrix[::-1, ::-1])
    assert np.array_equal(diagonal_histogram(a.bits, a.n, False),
                          diagonal_histogram(b.bits, b.n, False))
