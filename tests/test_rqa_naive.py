"""The line histograms, recurrence times and 13 measures against tests/naive.py (docs/rqa.md §2, §3).

Integers (histograms, Lmax, Vmax) must be equal; floats agree to 1e-12 (summation order of the
entropies and means differs). Many seeded signals — random, periodic, noisy, chaotic (logistic,
Lorenz, Rössler), quantised, and a short bearing acceleration — both conventions, several m, τ,
Theiler windows, lmin/vmin and both threshold rules.
"""

import math

import numpy as np
import pytest

import bearing_app as ba
from bearing_app.recurrence.measures import rqa
import naive
from bearing_app.recurrence.lines import WHITE_ALL, WHITE_RPDE, diagonal_histogram, vertical_statistics
from bearing_app.recurrence.network import degrees_and_triangles
from rqa_signals import SIGNALS

METRICS = ["euclidean", "max", "manhattan"]


def _as_array(hist_dict, n):
    out = np.zeros(n + 1, dtype=np.int64)
    for length, count in hist_dict.items():
        out[length] = count
    return out


def _close(a, b):
    if math.isnan(b):
        return math.isnan(a)
    return abs(a - b) <= 1e-12 * max(1.0, abs(b))


def _cases():
    rng = np.random.default_rng(777)
    names = list(SIGNALS)
    out = []
    for k in range(54):
        rate = float(rng.choice([0.02, 0.05, 0.1, 0.25]))
        out.append(dict(
            name=names[k % len(names)], n=int(rng.integers(50, 170)),
            m=int(rng.integers(1, 6)), tau=int(rng.integers(1, 5)), metric=METRICS[k % 3],
            theiler=int(rng.choice([0, 1, 1, 2, 4])), convention=("crp", "pyunicorn")[k % 2],
            lmin=int(rng.choice([1, 2, 2, 3])), vmin=int(rng.choice([1, 2, 2, 3])),
            rate=rate if k % 5 else None, eps=0.9 if k % 5 == 0 else None))
    return out


def _naive_matrix(x, c):
    kw = dict(metric=c["metric"], theiler=c["theiler"], convention=c["convention"])
    if c["eps"] is not None:
        return naive.rqa_recurrence_matrix(x, c["m"], c["tau"], eps=c["eps"], **kw)
    return naive.rqa_recurrence_matrix(x, c["m"], c["tau"], rate=c["rate"], **kw)


def _threshold(c):
    return ba.FixedThreshold(c["eps"]) if c["eps"] is not None else \
        ba.FixedRecurrenceRate(c["rate"])


CASES = _cases()
IDS = ["{name}-{convention}-{metric}-m{m}t{tau}w{theiler}l{lmin}v{vmin}".format(**c)
       for c in CASES]


@pytest.mark.parametrize("c", CASES, ids=IDS)
def test_13_measures_equal_naive(c):
    x = SIGNALS[c["name"]](c["n"])
    rec, eps = _naive_matrix(x, c)
    want = naive.rqa_measures(rec, theiler=c["theiler"], lmin=c["lmin"], vmin=c["vmin"],
                              convention=c["convention"])
    got = rqa(x, m=c["m"], tau=c["tau"], threshold=_threshold(c), metric=c["metric"],
                 theiler=c["theiler"], lmin=c["lmin"], vmin=c["vmin"],
                 convention=c["convention"])
    assert got.eps == eps
    for key in ("Lmax", "Vmax"):
        assert got[key] == want[key], key
    bad = {k: (got[k], want[k]) for k in ba.MEASURES if not _close(got[k], want[k])}
    assert not bad


@pytest.mark.parametrize("c", CASES[::3], ids=IDS[::3])
def test_rqa_from_matrix_equals_naive(c):
    x = SIGNALS[c["name"]](c["n"])
    rec, _ = _naive_matrix(x, c)
    want = naive.rqa_measures(rec, theiler=c["theiler"], lmin=c["lmin"], vmin=c["vmin"],
                              convention=c["convention"])
    got = ba.rqa_from_matrix(rec, lmin=c["lmin"], vmin=c["vmin"], theiler=c["theiler"],
                             convention=c["convention"])
    assert math.isnan(got.eps) and got.settings is None
    bad = {k: (got[k], want[k]) for k in ba.MEASURES if not _close(got[k], want[k])}
    assert not bad


@pytest.mark.parametrize("c", CASES[::2], ids=IDS[::2])
def test_histograms_and_time_sums_equal_naive(c):
    x = SIGNALS[c["name"]](c["n"])
    rec, _ = _naive_matrix(x, c)
    rm = ba.rqa_from_matrix(rec, theiler=c["theiler"], convention=c["convention"]).recurrence
    n = rm.n
    for include_loi in (False, True):
        assert np.array_equal(diagonal_histogram(rm.bits, n, include_loi),
                              _as_array(naive.rqa_diagonal_lines(rec, include_loi), n))
    vhist, whist, sums = vertical_statistics(rm.bits, n, WHITE_ALL)
    assert np.array_equal(vhist, _as_array(naive.rqa_vertical_lines(rec), n))
    assert np.array_equal(whist[:n + 1], _as_array(naive.rqa_white_vertical_lines(rec), n))
    # T1 and T2 as the pooled gap sums the kernels return
    if sums[1]:
        assert sums[0] / sums[1] == naive.rqa_T1(rec)
    else:
        assert math.isnan(naive.rqa_T1(rec))
    if sums[3]:
        assert sums[2] / sums[3] == naive.rqa_T2_crp(rec)
    else:
        assert math.isnan(naive.rqa_T2_crp(rec))
    k, a3, _, _ = naive.rqa_network(rec)
    deg, tri = degrees_and_triangles(rm.bits, n)
    assert np.array_equal(deg, k) and np.array_equal(tri, a3)


def test_rpde_histogram_equals_naive_definition():
    """The d = white run + 1 histogram behind RTE, checked run by run."""
    x = SIGNALS["noisy_sine"](140)
    rec, _ = naive.rqa_recurrence_matrix(x, 3, 2, rate=0.08)
    rm = ba.rqa_from_matrix(rec).recurrence
    _, dhist, _ = vertical_statistics(rm.bits, rm.n, WHITE_RPDE)
    r1 = rec.copy()
    np.fill_diagonal(r1, 1)
    want = np.zeros_like(dhist)
    for j in range(rm.n):
        col = r1[:, j]
        ones = np.flatnonzero(col)
        for a, b in zip(ones, ones[1:]):
            if b - a > 1:                     # an inner white run of length b − a − 1
                want[b - a] += 1
    assert np.array_equal(dhist, want)


@pytest.fixture(scope="module")
def bearing_signal():
    return np.array(ba.simulate(ba.ModelParams(), ba.SimConfig(n_samples=220)).ax)


@pytest.mark.parametrize("convention", ["crp", "pyunicorn"])
def test_bearing_signal_equals_naive(bearing_signal, convention):
    rec, eps = naive.rqa_recurrence_matrix(bearing_signal, 5, 5, rate=0.05,
                                           convention=convention)
    want = naive.rqa_measures(rec, convention=convention)
    got = rqa(bearing_signal, convention=convention)
    assert got.eps == eps
    bad = {k: (got[k], want[k]) for k in ba.MEASURES if not _close(got[k], want[k])}
    assert not bad
