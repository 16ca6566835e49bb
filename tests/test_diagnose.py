"""ba.diagnose end to end on records with known answers (mystery signals at clearances inside
the grid), foreign signals (a sine, white noise) and bad input. The reference is a small one
(2 µm grid, K = 4) in a private cache, so the module builds it once."""

import json

import numpy as np
import pytest

import bearing_app as ba
from bearing_app.study.cache import ResultCache

SPEED, LOAD, FS = 8060.0, 118.0, 25600.0


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return ResultCache(tmp_path_factory.mktemp("diagnose-cache"))


def _diag(x, cache, fs=FS, **kw):
    kw = {"law": "stepped", "cache": cache, **kw}
    return ba.diagnose(x, fs, SPEED, LOAD, **kw)


def test_known_clearances_are_found(cache):
    """Noise-free records at clearances between grid points: most are in range, the MAP is
    within a few µm (a blind guess is off by 12.5 µm in the median) and the calibrated interval
    holds the truth in most of them (docs/diagnose.md §3.1; 8 records cannot show 90 %)."""
    rng = np.random.default_rng(0)
    errs, hits, in_range, n = [], 0, 0, 8
    for seed in range(n):
        ric = float(rng.uniform(8, 42))
        m = ba.mystery_signal(seed, ric_um=ric, law="stepped", speed_rpm=SPEED, load_n=LOAD,
                              noise=0.0)
        d = _diag(m.signal, cache)
        assert np.isclose(d.posterior.sum(), 1.0)
        in_range += d.in_range
        hits += d.in_range and d.interval_um[0] <= ric <= d.interval_um[1]
        errs.append(abs(d.map_um - ric))
    assert in_range >= 6 and hits >= 5 and np.median(errs) < 3.0, (in_range, hits, errs)


def test_a_sine_and_white_noise_are_out_of_range(cache):
    t = np.arange(25600) / FS
    for x in (3.0 * np.sin(2 * np.pi * 150 * t), np.random.default_rng(1).standard_normal(t.size)):
        d = _diag(x, cache)
        assert not d.in_range and d.fit_p < 1e-3
        text = d.summary()
        assert "resembles no simulated clearance" in text and "C3" not in text
        doc = json.loads(d.to_json())
        assert doc["result"]["map_um"] is None and doc["result"]["class_probability"] is None


def test_summary_json_and_units(cache):
    m = ba.mystery_signal(4, ric_um=20.0, law="stepped", speed_rpm=SPEED, load_n=LOAD, noise=0.0)
    d = _diag(m.signal, cache)
    g = _diag(np.asarray(m.signal) / 9.80665, cache, units="g")
    np.testing.assert_allclose(g.posterior, d.posterior, rtol=1e-6, atol=1e-12)
    text = d.summary()
    assert "\n" not in text and "90 % credible interval" in text and "C2" in text
    doc = json.loads(d.to_json())
    assert doc["inputs"]["speed_rpm"] == SPEED and doc["inputs"]["ric_um"][:2] == [1.0, 1.5]
    assert doc["inputs"]["measures"] == list(ba.study.reference.DEFAULT_MEASURES)
    assert len(doc["posterior"]) == 101 and len(doc["windows"]["TT"]) == d.n_windows == 7
    assert set(doc["result"]["class_probability"]) == {"C2", "CN", "C3", "C4"}


def test_a_drifting_clearance_shows_in_the_trend(cache):
    """Constant damping, so the reference's physics is the ramp's at every clearance."""
    m = ba.mystery_signal(2, ric_um=6.0, ric_rate_um_s=14.0, law="constant", speed_rpm=SPEED,
                          load_n=LOAD, noise=0.0, duration_s=1.6)
    d = _diag(m.signal, cache, law="constant", trend_block=5)
    assert len(d.trend) == 2
    first, second = d.trend
    assert first["t_end_s"] == pytest.approx(second["t_start_s"])
    # the clearance only grows: each block above the ramp's start, the later one higher
    assert 6.0 <= first["map_um"] < second["map_um"]


@pytest.mark.parametrize("kwargs, fragment", [
    ({"fs": 8000.0}, "fs_hz = 8000 Hz is below the model's sampling rate"),
    ({"fs": -1.0}, "fs_hz = -1 is outside"),
    ({"units": "mm"}, "units"),
    ({"windows": 1}, "windows = 1 is outside"),
    ({"measures": ("RR",)}, "RR is fixed by the threshold"),
    ({"ric_um": [5.0, 4.0]}, "strictly increasing"),
    ({"prior": [1.0, 2.0]}, "prior must be"),
])
def test_bad_parameters_are_named(kwargs, fragment, cache):
    x = ba.mystery_signal(1, duration_s=0.2).signal
    with pytest.raises(ValueError, match=fragment.replace("(", r"\(")):
        _diag(x, cache, **kwargs)


@pytest.mark.parametrize("x, fragment", [
    (np.zeros(5000), "is constant"),
    (np.r_[np.ones(2000), np.nan, np.zeros(3000)], "contains NaN"),
    (np.sin(np.arange(1000.0)), "one RQA window needs"),
])
def test_bad_signals_are_named(x, fragment, cache):
    with pytest.raises(ValueError, match=fragment):
        _diag(x, cache)
