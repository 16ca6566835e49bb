"""Recurrence matrices (docs/rqa.md §1, §3): the kernels against full-sort references.

* small N: R and ε equal tests/naive.py (dense distances, full sort) exactly, for both
  conventions, the three metrics, fixed ε and fixed rate, several m, τ and Theiler windows;
* N = 1500: the exact ⌈q·M⌉-th-smallest selection equals np.sort of all pair values, through the
  sampled-bracket path, the histogram-bin path and the multi-level fallback, on tie-heavy
  quantised signals too;
* the squared-threshold equivalence, the bit primitives, the LOI rules, storage details.
"""

import math

import numpy as np
import pytest

import bearing_app as ba
import naive
from bearing_app.recurrence import _distances as dist
from bearing_app.recurrence import _rate_select as rs
from bearing_app.recurrence import matrix as rc
from bearing_app.recurrence._bitset import ctz, popcount, transpose64
from bearing_app.recurrence.conventions import CRP, PYUNICORN
from rqa_signals import SIGNALS

METRICS = ["euclidean", "max", "manhattan"]


def _cases():
    rng = np.random.default_rng(20240601)
    names = list(SIGNALS)
    out = []
    for k in range(48):
        out.append(dict(
            name=names[k % len(names)], n=int(rng.integers(40, 150)),
            m=int(rng.integers(1, 6)), tau=int(rng.integers(1, 4)), metric=METRICS[k % 3],
            theiler=int(rng.choice([0, 1, 2, 5])), convention=("crp", "pyunicorn")[k % 2],
            rate=float(rng.uniform(0.01, 0.3)) if k % 4 else None,
            eps=float(rng.uniform(0.2, 1.5)) if k % 4 == 0 else None))
    return out


@pytest.mark.parametrize("case", _cases(), ids=lambda c: "{name}-{convention}-{metric}-w{theiler}"
                         "-{kind}".format(kind="eps" if c["eps"] else "rate", **c))
def test_matrix_and_eps_equal_naive(case):
    x = SIGNALS[case["name"]](case["n"])
    if case["eps"] is not None:
        threshold = ba.FixedThreshold(case["eps"])
        want, want_eps = naive.rqa_recurrence_matrix(
            x, case["m"], case["tau"], eps=case["eps"], metric=case["metric"],
            theiler=case["theiler"], convention=case["convention"])
    else:
        threshold = ba.FixedRecurrenceRate(case["rate"])
        want, want_eps = naive.rqa_recurrence_matrix(
            x, case["m"], case["tau"], rate=case["rate"], metric=case["metric"],
            theiler=case["theiler"], convention=case["convention"])
    rm = ba.recurrence_matrix(x, case["m"], case["tau"], threshold, metric=case["metric"],
                              theiler=case["theiler"], convention=case["convention"])
    assert rm.eps == want_eps
    assert rm.matrix.dtype == np.bool_
    assert np.array_equal(rm.matrix, want.astype(bool))
    assert rm.recurrence_count == int(want.sum())


@pytest.mark.parametrize("normalize", [True, False])
@pytest.mark.parametrize("convention", ["crp", "pyunicorn"])
def test_normalize_switch_equals_naive(convention, normalize):
    x = SIGNALS["two_tone"](90) * 5.0 + 3.0
    want, want_eps = naive.rqa_recurrence_matrix(x, 3, 2, eps=0.8, convention=convention,
                                                 normalize=normalize)
    rm = ba.recurrence_matrix(x, 3, 2, ba.FixedThreshold(0.8), convention=convention,
                              normalize=normalize)
    assert rm.normalize is normalize
    assert np.array_equal(rm.matrix, want.astype(bool))


def test_normalize_default_per_convention():
    x = SIGNALS["white"](60)
    assert ba.recurrence_matrix(x, 2, 1, ba.FixedThreshold(1.0)).normalize is True
    assert ba.recurrence_matrix(x, 2, 1, ba.FixedThreshold(1.0),
                                convention="pyunicorn").normalize is False


# --------------------------------------------------------------------------------------------
# Exact selection at the paper's size, against np.sort of every pair value
# --------------------------------------------------------------------------------------------

N_BIG = 1520


def _big_signals():
    return {
        "noisy_sine": SIGNALS["noisy_sine"](N_BIG),
        "lorenz": SIGNALS["lorenz"](N_BIG),
        "quantised": SIGNALS["quantised"](N_BIG),                    # massive ties
        "coarse_sine": np.round(4.0 * np.sin(np.arange(N_BIG) * 0.1)),  # ties, periodic
    }


BIG = _big_signals()


def _expected_upper(x, m, tau, metric_name, w, q, conv):
    """ε by a full sort (docs/rqa.md §1 / §3) and the upper-triangle pairs that recur."""
    nv = len(x) - (m - 1) * tau
    ksel = max(w, 1) if conv is CRP else 1
    i, j, s = naive.rqa_pair_values(x, m, tau, metric_name, ksel)
    order = np.sort(s)
    if conv is CRP:
        n_zero = nv if w == 0 else 0
        k1 = math.ceil(q * (len(s) + n_zero))
        s_star = 0.0 if k1 <= n_zero else order[k1 - n_zero - 1]
    else:
        full = np.sort(np.concatenate([np.zeros(nv), s, s]))
        s_star = full[int(q * (nv * nv - 1))]
    eps = math.sqrt(s_star) if metric_name == "euclidean" else s_star
    d = np.sqrt(s) if metric_name == "euclidean" else s
    rec = (d <= eps) if conv is CRP else (d < eps)
    keep = rec & (j - i >= max(w, 1))
    return eps, set(zip(i[keep].tolist(), j[keep].tolist()))


@pytest.mark.parametrize("path", ["bracket", "bin", "histogram"])
@pytest.mark.parametrize("metric", METRICS)
@pytest.mark.parametrize("name", list(BIG))
def test_exact_selection_equals_full_sort(name, metric, path, monkeypatch):
    """Three paths: one pass over a sampled bracket; a histogram pass narrowing the bracket
    to one bin first (the long-signal path, forced here); the exact multi-level fallback."""
    x = BIG[name]
    m, tau, w, q = 5, 5, 1, 0.05
    want_eps, want_pairs = _expected_upper(x, m, tau, metric, w, q, CRP)
    if path == "bin":
        monkeypatch.setattr(rs, "_ONE_PASS", 0)
    bits, eps, _ = rs._rate_bits(x, m, tau, dist.METRIC_CODE[metric], w, q, CRP,
                                 force_fallback=path == "histogram")
    assert eps == want_eps
    dense = np.unpackbits(bits.view(np.uint8), bitorder="little").reshape(len(bits), -1)
    ii, jj = np.nonzero(dense[:, :len(bits)])
    assert set(zip(ii.tolist(), jj.tolist())) == want_pairs


@pytest.mark.parametrize("q, w", [(0.05, 0), (0.2, 3), (0.01, 7)])
@pytest.mark.parametrize("convention", [CRP, PYUNICORN], ids=["crp", "pyunicorn"])
def test_exact_selection_rules_and_windows(convention, q, w):
    x = BIG["noisy_sine"][:900]
    want_eps, want_pairs = _expected_upper(x, 3, 4, "euclidean", w, q, convention)
    rm = ba.recurrence_matrix(x, 3, 4, ba.FixedRecurrenceRate(q), theiler=w,
                              convention=convention, normalize=False)
    assert rm.eps == want_eps
    upper = np.triu(rm.matrix, 1)
    ii, jj = np.nonzero(upper)
    assert set(zip(ii.tolist(), jj.tolist())) == want_pairs
    assert np.array_equal(rm.matrix, rm.matrix.T)


def test_fixed_rate_hits_target_exactly_without_ties():
    x = BIG["lorenz"]
    rm = ba.recurrence_matrix(x, 5, 5, ba.FixedRecurrenceRate(0.05))
    n = rm.n
    n_pairs = (n - 1) * n // 2
    assert rm.recurrence_count == 2 * math.ceil(0.05 * n_pairs)


# --------------------------------------------------------------------------------------------
# Threshold equivalence and bit primitives
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("strict", [False, True])
def test_squared_threshold_is_equivalent_to_sqrt_test(strict):
    rng = np.random.default_rng(5)
    eps_values = list(np.exp(rng.uniform(-300, 300, 300))) + [1e-320, 5e-324, 1.0, 2.0, 0.1,
                                                              1.5e154, 1e300]
    for eps in eps_values:
        t = dist.squared_threshold(float(eps), strict)
        # doubles around the boundary and around eps²
        probes = {t}
        for base in (t, eps * eps if eps < 1e154 else 1.7e308):
            v = base
            for _ in range(4):
                v = math.nextafter(v, math.inf)
                probes.add(v)
            v = base
            for _ in range(4):
                v = math.nextafter(v, -math.inf)
                probes.add(v)
        for s in probes:
            if s < 0 or math.isinf(s):
                continue
            passes = math.sqrt(s) < eps if strict else math.sqrt(s) <= eps
            assert (s <= t) == passes, (eps, s, t)


def test_squared_threshold_edge_values():
    assert dist.squared_threshold(0.0, strict=True) == -1.0
    assert dist.squared_threshold(0.0, strict=False) == 0.0


def test_bit_primitives():
    rng = np.random.default_rng(9)
    words = rng.integers(0, 2**63, size=2000, dtype=np.int64).view(np.uint64) * np.uint64(3)
    for w in list(words) + [np.uint64(0), np.uint64(1), np.uint64(2**63), ~np.uint64(0)]:
        assert popcount(w) == bin(int(w)).count("1")
        want = (int(w) & -int(w)).bit_length() - 1 if int(w) else 64
        assert ctz(w) == want
    block = rng.integers(0, 2**63, size=64, dtype=np.int64).view(np.uint64) ^ np.uint64(2**63)
    dense = np.unpackbits(block.view(np.uint8), bitorder="little").reshape(64, 64)
    t = block.copy()
    transpose64(t)
    assert np.array_equal(np.unpackbits(t.view(np.uint8), bitorder="little").reshape(64, 64),
                          dense.T)


# --------------------------------------------------------------------------------------------
# LOI rules and storage
# --------------------------------------------------------------------------------------------


def test_loi_rules():
    x = SIGNALS["white"](80)
    rate = ba.FixedRecurrenceRate(0.1)
    diag = lambda **kw: np.diag(ba.recurrence_matrix(x, 2, 1, rate, **kw).matrix)  # noqa: E731
    assert not diag(theiler=1).any()                        # crp, w ≥ 1: LOI removed
    assert diag(theiler=0).all()                            # crp, w = 0: LOI kept
    assert diag(theiler=1, convention="pyunicorn").all()    # pyunicorn: always kept
    assert diag(theiler=4, convention="pyunicorn").all()
    rm = ba.recurrence_matrix(x, 2, 1, rate, theiler=4, convention="pyunicorn")
    assert not np.any(rm.matrix[np.abs(np.subtract.outer(np.arange(rm.n), np.arange(rm.n))) - 2
                                == 1])                      # band |i − j| = 3 < 4 is cleared


def test_pyunicorn_rate_below_one_over_n_gives_eps_zero_and_empty_matrix():
    x = SIGNALS["white"](60)                                # N = 59, q·(N² − 1) < N
    rm = ba.recurrence_matrix(x, 2, 1, ba.FixedRecurrenceRate(0.01), convention="pyunicorn")
    want, want_eps = naive.rqa_recurrence_matrix(x, 2, 1, rate=0.01, convention="pyunicorn")
    assert rm.eps == want_eps == 0.0
    assert not rm.matrix.any() and not want.any()


def test_matrix_is_read_only_and_bits_are_compact():
    rm = ba.recurrence_matrix(SIGNALS["sine"](200), 2, 3, ba.FixedRecurrenceRate(0.05))
    assert rm.matrix.flags.writeable is False
    assert rm.bits.flags.writeable is False
    assert rm.bits.dtype == np.uint64 and rm.bits.shape == (rm.n, (rm.n + 63) // 64)
    assert np.array_equal(rm.matrix, rm.matrix.T)
    assert np.array_equal(np.asarray(rm), rm.matrix)
    with pytest.raises(ValueError):
        rm.matrix[0, 0] = True


def test_read_only_input_signal_is_accepted():
    traj = ba.simulate(ba.ModelParams(), ba.SimConfig(n_samples=300))
    assert traj.ax.flags.writeable is False
    rm = ba.recurrence_matrix(traj.ax, 5, 5, ba.FixedRecurrenceRate(0.05))
    want, want_eps = naive.rqa_recurrence_matrix(np.array(traj.ax), 5, 5, rate=0.05)
    assert rm.eps == want_eps
    assert np.array_equal(rm.matrix, want.astype(bool))


def test_threshold_rules_are_frozen_values():
    assert ba.FixedThreshold(0.5) == ba.FixedThreshold(0.5)
    assert hash(ba.FixedRecurrenceRate(0.05)) == hash(ba.FixedRecurrenceRate(0.05))
    with pytest.raises(AttributeError):
        ba.FixedThreshold(0.5).eps = 1.0


@pytest.mark.parametrize("n, f", [(10, 1), (10, 3), (64, 2), (65, 4), (130, 7), (300, 300)])
def test_block_counts_equal_sums_over_the_dense_blocks(n, f):
    """RecurrenceMatrix.block_counts (counted from the bit-set) against plain sums over the
    blocks of the unpacked matrix, border blocks included."""
    x = np.sin(np.arange(n + 8) * 0.37) + 0.3 * np.cos(np.arange(n + 8) * 1.91)
    rec = rc.recurrence_matrix(x, 3, 4, ba.FixedRecurrenceRate(0.2), theiler=1)
    assert rec.n == n
    dense = np.asarray(rec.matrix, dtype=np.int64)
    k = math.ceil(n / f)
    ref = np.array([[dense[a * f:(a + 1) * f, b * f:(b + 1) * f].sum() for b in range(k)]
                    for a in range(k)])
    got = rec.block_counts(f)
    assert got.dtype == np.uint32 and got.shape == (k, k)
    np.testing.assert_array_equal(got, ref)
    assert int(got.sum()) == rec.recurrence_count


def test_block_counts_rejects_a_block_size_outside_1_to_n():
    rec = rc.recurrence_matrix(np.sin(np.arange(40) * 0.5), 2, 1, ba.FixedThreshold(0.5))
    for bad in (0, rec.n + 1):
        with pytest.raises(ValueError, match="f"):
            rec.block_counts(bad)


@pytest.mark.parametrize("window", [(0, 301, 0, 301), (10, 70, 130, 190), (63, 65, 1, 300),
                                    (5, 280, 7, 200), (300, 301, 300, 301)])
def test_window_is_a_slice_of_r_and_its_density_the_block_means_of_that_slice(window):
    """R[r0:r1, c0:c1] from the bit-set's rows and words; its block density the block means of
    that slice (f from its longer side, border blocks by their true size)."""
    n = 301
    x = np.sin(np.arange(n + 8) * 0.37) + 0.2 * np.cos(np.arange(n + 8) * 1.3)
    rec = rc.recurrence_matrix(x, 3, 4, ba.FixedRecurrenceRate(0.1))
    dense = np.asarray(rec.matrix)
    r0, r1, c0, c1 = window
    sub = dense[r0:r1, c0:c1]
    got = rec.window(*window)
    assert got.dtype == np.bool_ and np.array_equal(got, sub)
    img, f = rc.block_density(rec, 100, window)
    assert f == -(-max(sub.shape) // 100)
    ref = np.array([[sub[a * f:(a + 1) * f, b * f:(b + 1) * f].mean()
                     for b in range(-(-sub.shape[1] // f))] for a in range(-(-sub.shape[0] // f))])
    np.testing.assert_allclose(img, ref, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(rc.block_density(dense, 100, window)[0], img)
    with pytest.raises(ValueError, match="r1"):
        rec.window(10, 10, 0, 5)


@pytest.mark.parametrize("n,max_px", [(90, 100), (90, 40), (301, 100), (257, 64)])
def test_block_density_is_the_recurrent_fraction_of_each_block(n, max_px):
    """Border blocks by their true size; the same from the bit-set and from the dense array."""
    x = np.sin(np.arange(n + 8) * 0.37) + 0.2 * np.cos(np.arange(n + 8) * 1.3)
    rec = rc.recurrence_matrix(x, 3, 4, ba.FixedRecurrenceRate(0.1))
    dense = np.asarray(rec.matrix)
    img, f = rc.block_density(rec, max_px)
    assert f == -(-n // max_px)
    k = -(-n // f)
    ref = np.array([[dense[a * f:(a + 1) * f, b * f:(b + 1) * f].mean() for b in range(k)]
                    for a in range(k)])
    np.testing.assert_allclose(img, ref, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(rc.block_density(dense, max_px)[0], img)
