"""iAAFT surrogates: the values exactly, the spectrum nearly, seeded (docs/rqa.md §5)."""

import numpy as np
import pytest

import bearing_app as ba
from bearing_app.recurrence.surrogates import spectrum_error
from tests import naive


def _ar2_squared(n=1520, seed=3):
    """A linear Gaussian AR(2) process seen through a monotone nonlinearity: the null
    hypothesis iAAFT is built for."""
    rng = np.random.default_rng(seed)
    e = rng.standard_normal(n + 200)
    y = np.zeros(n + 200)
    for t in range(2, n + 200):
        y[t] = 1.6 * y[t - 1] - 0.8 * y[t - 2] + e[t]
    y = y[200:]
    return np.sign(y) * y ** 2


def _bearing_window():
    p = ba.to_model(ba.OperatingPoint(ric_um=42), damping="stepped")
    return np.asarray(ba.simulate(p, ba.SimConfig(dt=0.2, n_samples=1520)).ax)


@pytest.mark.parametrize("make, tol", [(_ar2_squared, 0.03), (_bearing_window, 0.06)])
def test_values_exact_and_spectrum_close(make, tol):
    x = make()
    s = ba.iaaft(x, 9, seed=11)
    assert s.shape == (9, x.size)
    for row in s:
        np.testing.assert_array_equal(np.sort(row), np.sort(x))   # the same values, exactly
        assert not np.array_equal(row, x)
    # Tolerance: the relative L2 error of the Fourier amplitudes, ‖|Fs| − |Fx|‖/‖|Fx|‖, of the
    # worst of the nine. Measured at the fixed point: 1.2–2.0 % for the AR(2) case, 2.4–4.4 %
    # for the impacting bearing (a few large spikes: the values constrain the spectrum more);
    # a random shuffle is at 98 % and 122 %.
    assert spectrum_error(x, s) < tol
    shuffled = np.random.default_rng(0).permutation(x)
    assert spectrum_error(x, shuffled) > 5 * tol


def test_equals_the_plain_one_at_a_time_algorithm():
    x = _ar2_squared(400)
    for max_iter in (1, 7, 1000):
        np.testing.assert_array_equal(ba.iaaft(x, 4, seed=5, max_iter=max_iter),
                                      naive.iaaft(x, 4, seed=5, max_iter=max_iter))


def test_equals_the_plain_algorithm_on_a_bearing_window_for_any_number_of_threads():
    """1520 samples: the rows go through full sorts, failed and successful insertion sorts."""
    from bearing_app.recurrence import _parallel
    x = _bearing_window()
    want = naive.iaaft(x, 5, seed=2, max_iter=150)
    old = _parallel.set_threads(1)
    try:
        for threads in (1, 2, 3):
            _parallel.set_threads(threads)
            np.testing.assert_array_equal(ba.iaaft(x, 5, seed=2, max_iter=150), want)
            np.testing.assert_array_equal(ba.iaaft(x, 5, seed=2, max_iter=150, threads=threads),
                                          want)
    finally:
        _parallel.set_threads(old)


def test_seeded_reproducible_and_distinct():
    x = _ar2_squared(300)
    a, b, c = (ba.iaaft(x, 3, seed=s) for s in (1, 1, 2))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c) and not np.array_equal(a[0], a[1])
    assert ba.iaaft(x, 0, seed=1).shape == (0, 300)


@pytest.mark.parametrize("kw, fragment", [
    (dict(n_surrogates=-1), "n_surrogates = -1 is outside the allowed range [0, 10000]"),
    (dict(n_surrogates=2.5), "n_surrogates = 2.5 must be an integer"),
    (dict(seed=0.5), "seed = 0.5 must be an integer"),
    (dict(seed=-3), "seed = -3 is outside the allowed range"),
    (dict(max_iter=0), "max_iter = 0 is outside the allowed range [1, 100000]"),
    (dict(threads=0), "threads = 0 is outside the allowed range [1, 64]"),
    (dict(x=np.ones(50)), "x is constant"),
    (dict(x=[1.0, np.nan, 2.0, 3.0]), "x contains NaN"),
    (dict(x=[1.0, 2.0]), "at least 4 values"),
])
def test_bad_input(kw, fragment):
    args = {"x": _ar2_squared(100), "n_surrogates": 2, **kw}
    with pytest.raises(ValueError) as e:
        ba.iaaft(args.pop("x"), args.pop("n_surrogates"), **args)
    assert fragment in str(e.value)


def test_rank_order_is_the_stable_argsort_with_ties_zeros_and_near_ties():
    """The rank-ordering kernel against NumPy's stable argsort on rows built to hit its edge
    cases: exact ties, −0.0 beside +0.0, values a few ulps apart (equal high bits of the sort
    key), denormals, and both signs."""
    from bearing_app.recurrence.surrogates import _rank_order, _sort_keys
    rng = np.random.default_rng(7)
    n = 300
    tiny = np.array([0.0, -0.0, 5e-324, -5e-324, 1e-310, -1e-310])
    rows = [rng.standard_normal(n),
            rng.choice(np.array([-1.5, -0.0, 0.0, 2.0, 3.25]), n),
            1.0 + rng.integers(-40, 40, n) * np.finfo(float).eps,
            -1.0 + rng.integers(-40, 40, n) * np.finfo(float).eps,
            rng.choice(tiny, n),
            np.where(rng.random(n) < 0.5, rng.standard_normal(n), 0.0)]
    y = np.ascontiguousarray(rows)
    m = y.shape[0]
    xs = np.sort(rng.standard_normal(n))
    shift = (n - 1).bit_length()
    keys = np.empty((m, n))
    _sort_keys(y, y.view(np.int64), shift, keys.view(np.int64))
    keys.sort(axis=1)
    order = np.tile(np.arange(n), (m, 1))
    out = np.empty((m, n))
    changed = np.empty(m, dtype=np.bool_)
    _rank_order(keys.view(np.int64), y, shift, np.arange(m), order, xs, out, changed)
    want = np.argsort(y, axis=1, kind="stable")
    np.testing.assert_array_equal(order, want)
    for i in range(m):
        np.testing.assert_array_equal(out[i, want[i]], xs)
    assert changed.all()
