"""A sweep's points as distributions over windows: windows of one run, summary, η², surrogates."""

import json
import math

import numpy as np
import pytest
from scipy import stats

import bearing_app as ba
from bearing_app.recurrence.measures import MEASURES, RQASettings
from bearing_app.study import windows as windows_mod
from bearing_app.study.cache import ResultCache
from bearing_app.study.spread import eta2_interval
from bearing_app.study.sweep import WINDOW_COLUMNS, point_params, sweep
from tests import naive

SIM = ba.SimConfig(n_samples=320, t_transient=60.0, dt=0.1, rtol=1e-8, atol=1e-11)
RQA = RQASettings(m=3, tau=4)
GRID = (5.0, 27.0, 42.0)


@pytest.fixture
def store(tmp_path):
    return ResultCache(tmp_path / "cache")


def _same(a, b):
    return a == b or (math.isnan(a) and math.isnan(b))


def test_window_k_is_the_rqa_of_that_slice_of_one_long_run(store):
    K, n = 3, SIM.n_samples
    res = sweep(GRID, sim=SIM, rqa=RQA, windows=K, cache=store)
    w = res.to_pandas("windows")
    assert len(w) == 2 * len(GRID) * K and tuple(w.columns) == WINDOW_COLUMNS
    p = point_params(ba.ModelParams(), 42.0, ba.as_law("stepped"), ba.Bearing())
    tr = ba.simulate(p, SIM.replace(n_samples=K * n))
    for k in range(K):
        x = np.asarray(tr.ax)[k * n:(k + 1) * n]
        by_hand = ba.rqa(x, settings=RQA)
        row = w[(w.law == "stepped") & (w.ric_um == 42.0) & (w.window == k)].iloc[0]
        assert all(_same(row[m], by_hand[m]) for m in MEASURES) and row.eps == by_hand.eps
        assert row.peak == np.max(np.abs(x))
        assert row.contact_loss == np.mean(np.asarray(tr.contacts)[k * n:(k + 1) * n] == 0)
    # the points' table holds the median over the windows
    pts = res.to_pandas()
    sel = w[(w.law == "constant") & (w.ric_um == 5.0)]
    row = pts[(pts.law == "constant") & (pts.ric_um == 5.0)].iloc[0]
    assert row.DET == np.median(sel.DET) and row.success


def test_one_window_is_the_point_as_before_and_eta2_says_undefined(store):
    res = sweep(GRID, sim=SIM, rqa=RQA, windows=1, cache=store)
    p = point_params(ba.ModelParams(), 27.0, ba.as_law("constant"), ba.Bearing())
    by_hand = ba.rqa(ba.simulate(p, SIM).ax, settings=RQA)
    _, det = res.curve("constant", "DET")
    assert det[1] == by_hand["DET"]
    assert list(res.windows["window"]) == [0] * len(res)
    e = res.explained("DET", "stepped")
    assert math.isnan(e.eta2) and "windows = 1" in e.note
    assert all(math.isnan(e.eta2) for e in res.explained_table())


def test_summary_is_numpy_over_the_window_table(store):
    K = 4
    res = sweep(GRID, sim=SIM, rqa=RQA, windows=K, cache=store)
    s, w = res.summary(), res.windows
    for i in range(len(res)):
        sel = (w["law"] == s["law"][i]) & (w["ric_um"] == s["ric_um"][i])
        assert sel.sum() == K
        for m in MEASURES:
            v = w[m][sel]
            assert _same(s[f"{m}_mean"][i], np.mean(v))
            assert _same(s[f"{m}_std"][i], np.std(v, ddof=1))
            for q in (10, 50, 90):
                assert _same(s[f"{m}_q{q}"][i], np.quantile(v, q / 100))


def test_eta2_is_the_two_pass_anova_and_scipy_f(store):
    res = sweep(GRID, sim=SIM, rqa=RQA, windows=4, cache=store)
    w = res.windows
    checked = 0
    for law in res.laws:
        for m in ("DET", "LAM", "RTE", "Trans"):
            groups = [w[m][(w["law"] == law) & (w["ric_um"] == r)] for r in GRID]
            eta2, f = naive.eta_squared(groups)
            e = res.explained(m, law)
            assert e.eta2 == pytest.approx(eta2, rel=1e-12) and e.f == pytest.approx(f, rel=1e-12)
            ref = stats.f_oneway(*groups)
            assert e.f == pytest.approx(ref.statistic, rel=1e-12) and e.p == ref.pvalue
            assert (e.n_groups, e.n_obs) == (3, 12)
            assert e.eta2_null == 2 / 11
            assert (e.eta2_lo, e.eta2_hi) == eta2_interval(ref.statistic, 2, 9)
            assert 0 <= e.eta2_lo <= e.eta2_hi < 1
            checked += 1
    assert checked == 8
    table = res.explained_table()
    assert len(table) == 2 * len(MEASURES)
    first = [e.eta2 for e in table[:len(MEASURES)] if math.isfinite(e.eta2)]
    assert first == sorted(first, reverse=True) and table[0].law == "constant"


def test_more_windows_reuse_the_interior_windows_of_fewer(store, monkeypatch):
    small = sweep(GRID[:1], laws="stepped", sim=SIM, rqa=RQA, windows=3, cache=store)
    calls = []
    real = windows_mod.analyse_samples
    monkeypatch.setattr(windows_mod, "analyse_samples",
                        lambda *a, **kw: calls.append(1) or real(*a, **kw))
    big = sweep(GRID[:1], laws="stepped", sim=SIM, rqa=RQA, windows=5, cache=store)
    assert len(calls) == 3                   # windows 0 and 1 were interior before: reused
    for m in MEASURES:                      # … and are the same numbers in the longer run
        assert all(_same(a, b) for a, b in zip(small.windows[m][:2], big.windows[m][:2]))
    calls.clear()
    fresh = sweep(GRID[:1], laws="stepped", sim=SIM, rqa=RQA, windows=5, cache=ResultCache(None))
    assert len(calls) == 5
    # why the reuse is sound: computed afresh, the interior windows of the shorter run are the
    # longer run's bit for bit (only the run's last step, shortened onto its end, differs)
    for m in MEASURES:
        assert all(_same(a, b) for a, b in zip(small.windows[m][:2], fresh.windows[m][:2]))


def test_surrogate_band_is_numpy_over_the_surrogates_and_reproducible(store):
    res = sweep(GRID[1:], laws="stepped", sim=SIM, rqa=RQA, windows=2, surrogates=5, seed=7,
                cache=store)
    sur, s = res.surrogates, res.summary()
    assert len(sur["law"]) == 2 * 2 * 5
    for i in range(len(res)):
        sel = sur["ric_um"] == s["ric_um"][i]
        for m in ("DET", "LAM"):
            assert s[f"{m}_surr_q05"][i] == np.quantile(sur[m][sel], 0.05)
            assert s[f"{m}_surr_q95"][i] == np.quantile(sur[m][sel], 0.95)
    again = sweep(GRID[1:], laws="stepped", sim=SIM, rqa=RQA, windows=2, surrogates=5, seed=7,
                  cache=None)
    other = sweep(GRID[1:], laws="stepped", sim=SIM, rqa=RQA, windows=2, surrogates=5, seed=8,
                  cache=None)
    np.testing.assert_array_equal(again.surrogates["DET"], sur["DET"])
    assert not np.array_equal(other.surrogates["DET"], sur["DET"])
    # the surrogates keep the rate: RR is 5 % in every surrogate, as in the windows
    np.testing.assert_allclose(sur["RR"], res.windows["RR"][0], rtol=0.02)


def test_exports_carry_both_tables_and_k(store):
    res = sweep(GRID[:2], sim=SIM, rqa=RQA, windows=2, surrogates=2, cache=store)
    j = json.loads(res.to_json())
    assert j["meta"]["windows"] == 2 and j["meta"]["surrogates"] == 2 and j["meta"]["seed"] == 0
    assert len(j["rows"]) == 4 and len(j["windows"]) == 8 and len(j["surrogates"]) == 16
    assert len(j["summary"]) == 4 and "DET_q90" in j["summary"][0]
    assert len(j["explained"]) == 2 * len(MEASURES)
    assert {"eta2", "eta2_lo", "eta2_hi", "eta2_null", "F", "p"} <= set(j["explained"][0])
    text = res.to_csv(table="windows")
    assert json.loads(text.splitlines()[1][2:])["windows"] == 2
    assert text.splitlines()[2].startswith("law,ric_um,window,")
    cached = sweep(GRID[:2], sim=SIM, rqa=RQA, windows=2, surrogates=2, cache=store)
    assert cached.to_json() == res.to_json()


@pytest.mark.parametrize("kw, fragment", [
    (dict(windows=0), "windows = 0 is outside the allowed range [1, 3125]"),
    (dict(windows=2.5), "windows = 2.5 must be an integer in [1, 3125]"),
    (dict(windows=5000), "windows = 5000 is outside the allowed range [1, 3125]"),
    (dict(surrogates=-1), "surrogates = -1 is outside the allowed range [0, 10000]"),
    (dict(seed=1.5), "seed = 1.5 must be an integer in [0, 9.22337e+18]"),
    (dict(seed="x"), "seed = 'x' must be an integer"),
])
def test_bad_window_input_names_the_parameter_and_writes_nothing(kw, fragment, tmp_path):
    store = ResultCache(tmp_path / "c")
    with pytest.raises(ValueError) as e:
        sweep(GRID, sim=SIM, rqa=RQA, cache=store, **kw)
    assert fragment in str(e.value)
    assert not (tmp_path / "c").exists() or not any((tmp_path / "c").rglob("*.npz"))


def test_a_measure_fixed_by_the_method_has_no_eta2(store):
    res = sweep(GRID, sim=SIM, rqa=RQA, windows=3, cache=store)
    assert np.all(res.windows["RR"] == res.windows["RR"][0])      # fixed recurrence rate
    e = res.explained("RR", "stepped")
    assert np.isnan(e.eta2) and "same value in every window" in e.note
    assert res.explained_table()[len(MEASURES) - 1].measure == "RR"     # NaN sorts last
