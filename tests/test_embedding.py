"""Delay embedding and z-score (docs/rqa.md §1) against tests/naive.py."""

import math

import numpy as np
import pytest

import bearing_app as ba
import naive
from bearing_app.recurrence.embedding import zscore
from rqa_signals import SIGNALS


@pytest.mark.parametrize("m, tau", [(1, 1), (2, 1), (3, 4), (5, 5), (7, 2)])
@pytest.mark.parametrize("name", ["white", "lorenz", "quantised"])
def test_embed_equals_naive(name, m, tau):
    x = SIGNALS[name](120)
    got = ba.embed(x, m, tau)
    want = naive.rqa_embed(x, m, tau)
    assert got.shape == (120 - (m - 1) * tau, m)
    assert got.dtype == np.float64
    assert np.array_equal(got, want)


def test_embed_forward_delays_by_hand():
    x = np.arange(10.0)
    e = ba.embed(x, 3, 2)            # v_i = (x_i, x_{i+2}, x_{i+4}), N = 10 − 4 = 6
    assert e.tolist() == [[0, 2, 4], [1, 3, 5], [2, 4, 6], [3, 5, 7], [4, 6, 8], [5, 7, 9]]


def test_embed_accepts_lists_and_read_only_arrays():
    x = np.linspace(0.0, 1.0, 30)
    x.flags.writeable = False
    assert np.array_equal(ba.embed(x, 2, 3), ba.embed(list(x), 2, 3))


@pytest.mark.parametrize("ddof", [0, 1])
@pytest.mark.parametrize("name", ["white", "random_walk", "logistic"])
def test_zscore_bitwise_equals_naive(name, ddof):
    x = SIGNALS[name](500) * 3.7 + 11.0
    got = zscore(x, ddof)
    assert np.array_equal(got, naive.rqa_zscore(x, ddof))
    assert abs(got.mean()) < 1e-12
    assert got.std(ddof=ddof) == pytest.approx(1.0, abs=1e-12)


def test_zscore_uses_matlab_std_for_crp():
    x = np.array([1.0, 2.0, 3.0, 4.0])
    z = zscore(x, 1)                       # std with n − 1: sqrt(5/3)
    assert z[0] == pytest.approx(-1.5 / math.sqrt(5.0 / 3.0), rel=1e-15)


def _fsum_cases():
    rng = np.random.default_rng(12)
    yield rng.standard_normal(1520)
    yield rng.standard_normal(1520) * 1e-300
    yield np.array([1e16, 1.0, -1e16, 1e-16, 3.0])           # cancellation
    yield np.array([1.0, 1e-16, 1e-16, 1e-16, 1e-16])        # rounding across partials
    yield np.array([1e308, 1e308, -1e308])                    # an intermediate overflow that
    yield np.array([1e100, 1.0, -1e100, 1e-100] * 50)         # ... and wide exponents
    yield (rng.standard_normal(3000) * 10.0 ** rng.integers(-300, 300, 3000))
    yield np.array([0.1] * 10)
    yield np.array([1.0, 2.0 ** -53, 2.0 ** -106])            # half-even correction
    yield np.array([1.0, -(2.0 ** -53), -(2.0 ** -106)])
    for _ in range(200):
        yield rng.standard_normal(rng.integers(1, 60)) * 10.0 ** rng.integers(-20, 20)


def test_exact_sum_is_math_fsum_bit_for_bit():
    from bearing_app.recurrence._fsum import exact_sum
    checked = 0
    for a in _fsum_cases():
        try:
            want = math.fsum(a.tolist())
        except OverflowError:              # CPython refuses an intermediate overflow
            assert exact_sum(a) == math.inf
            continue
        got = exact_sum(a)
        assert got == want and math.copysign(1, got) == math.copysign(1, want), (a[:5], got, want)
        checked += 1
    assert checked > 200
    assert math.isnan(exact_sum(np.array([1.0, np.nan])))
    assert exact_sum(np.array([1.0, np.inf])) == np.inf
