"""Bad input is rejected with a ValueError that names the parameter, the value and the range."""

import math

import numpy as np
import pytest

import bearing_app as ba
from bearing_app.recurrence.measures import RQASettings, rqa

X = np.sin(np.arange(100) * 0.3)
RATE = ba.FixedRecurrenceRate(0.05)


def _raises(fragments, fn, *args, **kwargs):
    with pytest.raises(ValueError) as exc:
        fn(*args, **kwargs)
    msg = str(exc.value)
    for frag in fragments:
        assert frag in msg, (frag, msg)


@pytest.mark.parametrize("fn", [
    lambda **kw: rqa(X, **kw),
    lambda **kw: ba.recurrence_matrix(X, kw.pop("m", 5), kw.pop("tau", 5), RATE, **kw),
    lambda **kw: ba.embed(X, kw.pop("m", 5), kw.pop("tau", 5)),
], ids=["rqa", "recurrence_matrix", "embed"])
@pytest.mark.parametrize("kwargs, fragments", [
    (dict(m=0), ["m = 0", "[1, inf)"]),
    (dict(m=-3), ["m = -3", "[1, inf)"]),
    (dict(tau=0), ["tau = 0", "[1, inf)"]),
    (dict(m=2.5), ["m = 2.5", "integer"]),
    (dict(m=21, tau=5), ["(m - 1)*tau = (21 - 1)*5 = 100", "len(x) - 1 = 99",
                         "N = 0 vectors", "at least 2"]),
    (dict(m=12, tau=9), ["(m - 1)*tau = (12 - 1)*9 = 99", "len(x) - 1 = 99", "N = 1"]),
])
def test_embedding_parameters(fn, kwargs, fragments):
    _raises(fragments, fn, **kwargs)


def test_longest_allowed_window_is_accepted():
    assert ba.embed(X, 50, 2).shape == (2, 50)   # (m − 1)τ = 98 = len(x) − 2: N = 2, the minimum


@pytest.mark.parametrize("rate", [0.0, 1.0, -0.1, 1.5, math.nan, math.inf])
def test_rate_outside_open_unit_interval(rate):
    _raises(["rate", "(0, 1)"], ba.FixedRecurrenceRate, rate)


@pytest.mark.parametrize("eps", [0.0, -1.0, math.nan, math.inf])
def test_eps_not_positive_finite(eps):
    _raises(["eps", "(0, inf)"], ba.FixedThreshold, eps)


def test_threshold_must_be_a_rule():
    _raises(["threshold = 0.05", "FixedThreshold(eps)", "FixedRecurrenceRate(rate)"],
            rqa, X, threshold=0.05)
    _raises(["threshold = 'rr'"], ba.recurrence_matrix, X, 2, 1, "rr")


@pytest.mark.parametrize("bad, where", [(math.nan, 7), (math.inf, 0), (-math.inf, 99)])
def test_nan_or_inf_in_x(bad, where):
    x = X.copy()
    x[where] = bad
    _raises(["x contains NaN or inf", f"index {where}"], rqa, x)
    _raises(["x contains NaN or inf"], ba.embed, x, 2, 1)


def test_constant_x_with_zscore():
    _raises(["x is constant", "every value = 3", "normalize=False"], rqa, np.full(50, 3.0))
    _raises(["x is constant"], ba.recurrence_matrix, np.full(50, 3.0), 2, 1, RATE)
    # without z-scoring a constant series is legal: every pair recurs
    res = rqa(np.full(50, 3.0), m=2, tau=1, threshold=ba.FixedThreshold(0.1), normalize=False)
    assert res["RR"] == 1.0


def test_overflowing_values():
    huge = np.sin(np.arange(60.0)) * 1e200
    _raises(["too large", "z-scored"], rqa, huge)
    _raises(["overflow"], rqa, huge, normalize=False)


@pytest.mark.parametrize("name", ["lmin", "vmin"])
@pytest.mark.parametrize("value", [0, -1])
def test_lmin_vmin(name, value):
    _raises([f"{name} = {value}", "[1, inf)"], rqa, X, **{name: value})
    _raises([f"{name} = {value}"], ba.rqa_from_matrix, np.eye(4), **{name: value})


def test_theiler_negative_or_too_large():
    _raises(["theiler = -1", "[0, inf)"], rqa, X, theiler=-1)
    # N = 100 − 4·5 = 80 vectors: w = 80 leaves no pair
    _raises(["theiler = 80", "N = 80", "[0, 79]"], rqa, X, theiler=80)
    _raises(["theiler = 80", "[0, 79]"], ba.recurrence_matrix, X, 5, 5, RATE, theiler=80)
    _raises(["theiler = 4", "[0, 3]"], ba.rqa_from_matrix, np.eye(4), theiler=4)
    assert rqa(X, theiler=79)["RR"] == 1.0     # one pair left, k = ⌈0.05·1⌉ = 1: it recurs


def test_unknown_metric_or_convention():
    _raises(["metric = 'cosine'", "'euclidean', 'max', 'manhattan'"], rqa, X, metric="cosine")
    _raises(["metric = 'supremum'"], ba.recurrence_matrix, X, 2, 1, RATE, metric="supremum")
    _raises(["convention = 'matlab'", "'crp', 'pyunicorn'"], rqa, X, convention="matlab")
    _raises(["convention = 'x'"], ba.rqa_from_matrix, np.eye(3), convention="x")


def test_normalize_must_be_none_or_bool():
    _raises(["normalize = 'yes'"], rqa, X, normalize="yes")


def test_settings_and_keywords_are_exclusive():
    _raises(["either settings", "not both", "m"], rqa, X, m=3, settings=RQASettings())
    _raises(["settings = {}", "RQASettings"], rqa, X, settings={})


def test_check_length_names_the_numbers():
    s = RQASettings(m=5, tau=5, theiler=3)
    assert s.check_length(1520) == 1500
    _raises(["(m - 1)*tau = (5 - 1)*5 = 20", "len(x) - 1 = 19"], s.check_length, 20)
    _raises(["theiler = 3", "N = 3"], s.check_length, 23)      # N = 3: w = 3 leaves no pair
    assert RQASettings(m=5, tau=5, theiler=2).check_length(23) == 3


@pytest.mark.parametrize("R, fragment", [
    (np.ones((3, 4)), "square"),
    (np.ones(5), "square"),
    (np.ones((1, 1)), "at least 2"),
    (np.array([[1, 1], [0, 1]]), "symmetric"),
    (np.array([[1, 2], [2, 1]]), "only 0 and 1"),
    (np.array([[1, np.nan], [np.nan, 1]]), "only 0 and 1"),
])
def test_rqa_from_matrix_rejects(R, fragment):
    _raises([fragment], ba.rqa_from_matrix, R)


def test_settings_validate_in_one_place():
    _raises(["m = 0"], RQASettings, m=0)
    _raises(["metric = 'l2'"], RQASettings, metric="l2")
    _raises(["lmin = 0"], RQASettings, lmin=0)
    _raises(["threshold = None"], RQASettings, threshold=None)
