"""The "pyunicorn" convention against pyunicorn 1.0 itself (docs/rqa.md §3, rule by rule).

pyunicorn's RecurrencePlot converts its input to float32 before embedding, so the signals here
are float32-representable (``float32_exact``); then R must be identical. pyunicorn adds 1e-8 to
every denominator: where a ratio is undefined it returns 0 (we return NaN, asserted below), and
elsewhere it differs by ~1e-8/denominator, hence rel=1e-7 (abs=1e-9 for entropies of a single
length, 0 for us, ~1e-10 for pyunicorn). Lmax/Vmax are compared exactly.
"""

import math
import warnings

import numpy as np
import pytest

import bearing_app as ba
from bearing_app.recurrence.measures import rqa
from rqa_signals import SIGNALS, float32_exact

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from pyunicorn.timeseries import RecurrenceNetwork, RecurrencePlot

PYU_METRIC = {"euclidean": "euclidean", "max": "supremum", "manhattan": "manhattan"}
QUIET = 10        # silence_level: no progress prints


def _pyunicorn(x, m, tau, metric, **threshold):
    kw = dict(dim=m, tau=tau, metric=PYU_METRIC[metric], normalize=False,
              silence_level=QUIET, **threshold)
    return RecurrencePlot(x, **kw), RecurrenceNetwork(x, **kw)


def _theirs(rp, rn, lmin, vmin):
    return {
        "RR": rp.recurrence_rate(), "DET": rp.determinism(lmin), "L": rp.average_diaglength(lmin),
        "Lmax": rp.max_diaglength(), "ENTR": rp.diag_entropy(lmin), "LAM": rp.laminarity(vmin),
        "TT": rp.trapping_time(vmin), "Vmax": rp.max_vertlength(),
        "T2": rp.mean_recurrence_time(), "RTE": rp.white_vert_entropy(),
        "Clust": rn.global_clustering(), "Trans": rn.transitivity(),
    }


CASES = [
    # name, n, m, tau, metric, rate, lmin, vmin
    ("white", 200, 3, 2, "euclidean", 0.07, 2, 2),
    ("white", 160, 2, 1, "max", 0.01, 2, 2),            # isolated nodes: C_v = 0 where k < 2
    ("noisy_sine", 220, 3, 3, "manhattan", 0.1, 2, 3),
    ("sine", 180, 2, 4, "euclidean", 0.05, 3, 2),
    ("logistic", 200, 2, 1, "euclidean", 0.05, 2, 2),
    ("logistic", 100, 3, 2, "euclidean", 0.02, 2, 2),   # no vertical line ≥ 2: TT undefined
    ("logistic", 100, 1, 1, "euclidean", 0.005, 2, 2),  # q·(N² − 1) < N: ε = 0, R empty
    ("lorenz", 250, 3, 2, "max", 0.05, 2, 2),
    ("roessler", 240, 4, 2, "euclidean", 0.08, 2, 2),
    ("two_tone", 200, 5, 5, "manhattan", 0.05, 2, 2),
    ("quantised", 150, 2, 1, "euclidean", 0.2, 2, 2),  # ties at ε
]


def _check(ours, theirs):
    for key, want in theirs.items():
        got = ours[key]
        if key in ("Lmax", "Vmax"):
            assert got == want, key
        elif math.isnan(got) and key in ("Clust", "Trans"):
            assert math.isnan(want), (key, want)          # igraph: NaN, no fudge term
        elif math.isnan(got):
            # undefined ratio: pyunicorn's 1e-8 fudge makes it 0 (conventions.py)
            assert want == 0.0, (key, want)
        else:
            assert got == pytest.approx(want, rel=1e-7, abs=1e-9), key


@pytest.mark.parametrize("theiler", [0, 1])
@pytest.mark.parametrize("case", CASES, ids=[f"{c[0]}-{c[4]}-q{c[5]}" for c in CASES])
def test_fixed_rate_equals_pyunicorn(case, theiler):
    name, n, m, tau, metric, rate, lmin, vmin = case
    x = float32_exact(SIGNALS[name](n))
    rp, rn = _pyunicorn(x, m, tau, metric, recurrence_rate=rate)
    ours = rqa(x, m=m, tau=tau, threshold=ba.FixedRecurrenceRate(rate), metric=metric,
               theiler=theiler, lmin=lmin, vmin=vmin, convention="pyunicorn")
    assert np.array_equal(ours.recurrence.matrix, rp.R.astype(bool))
    dist = rp.distance_matrix(PYU_METRIC[metric])
    assert ours.eps == RecurrencePlot.threshold_from_recurrence_rate(dist, rate)
    _check(ours, _theirs(rp, rn, lmin, vmin))


@pytest.mark.parametrize("eps", [0.3, 0.8])
@pytest.mark.parametrize("metric", list(PYU_METRIC))
def test_fixed_threshold_equals_pyunicorn(metric, eps):
    x = float32_exact(SIGNALS["noisy_sine"](200))
    rp, rn = _pyunicorn(x, 3, 2, metric, threshold=eps)
    ours = rqa(x, m=3, tau=2, threshold=ba.FixedThreshold(eps), metric=metric,
               convention="pyunicorn")
    assert np.array_equal(ours.recurrence.matrix, rp.R.astype(bool))
    _check(ours, _theirs(rp, rn, 2, 2))


def test_edge_cases_above_are_exercised():
    """The logistic cases have TT undefined with Vmax = 1 < vmin, and ε = 0 with R empty."""
    x = float32_exact(SIGNALS["logistic"](100))
    ours = rqa(x, m=3, tau=2, threshold=ba.FixedRecurrenceRate(0.02), convention="pyunicorn")
    assert math.isnan(ours["TT"]) and ours["Vmax"] == 1.0
    same_matrix_crp = ba.rqa_from_matrix(ours.recurrence.matrix, theiler=0)
    assert same_matrix_crp["Vmax"] == 0.0          # crp: no vertical line reaches vmin
    empty = rqa(x, m=1, tau=1, threshold=ba.FixedRecurrenceRate(0.005), convention="pyunicorn")
    assert empty.eps == 0.0 and not empty.recurrence.matrix.any()


def test_bearing_signal_at_paper_settings_equals_pyunicorn():
    ax = ba.simulate(ba.ModelParams(), ba.SimConfig(n_samples=1520)).ax
    x = float32_exact(ax)
    rp, rn = _pyunicorn(x, 5, 5, "euclidean", recurrence_rate=0.05)
    ours = rqa(x, convention="pyunicorn")
    assert np.array_equal(ours.recurrence.matrix, rp.R.astype(bool))
    _check(ours, _theirs(rp, rn, 2, 2))
