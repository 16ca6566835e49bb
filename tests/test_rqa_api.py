"""The public RQA API: result mapping, settings (validation, JSON round trip), conventions."""

import dataclasses
import importlib
import json
import math
from concurrent.futures import ThreadPoolExecutor

import pytest

import bearing_app as ba
from bearing_app.recurrence.conventions import as_convention
from bearing_app.recurrence.measures import (DESCRIPTIONS, MEASURES, NAMES, RQAResult,
                                             RQASettings, rqa)
from rqa_signals import SIGNALS

X = SIGNALS["noisy_sine"](400)


def test_public_names():
    assert ba.MEASURES == MEASURES == ("RR", "DET", "L", "Lmax", "ENTR", "LAM", "TT", "Vmax",
                                       "T1", "T2", "RTE", "Clust", "Trans")
    assert ba.RQASettings is RQASettings and ba.RQAResult is RQAResult
    assert ba.CRP.name == "crp" and ba.PYUNICORN.name == "pyunicorn"
    assert isinstance(ba.CRP, ba.Convention)
    import types
    for name in ("embed", "recurrence_matrix", "rqa_from_matrix"):
        assert isinstance(getattr(ba, name), types.FunctionType), name
    for name in ("FixedThreshold", "FixedRecurrenceRate", "RecurrenceMatrix"):
        assert isinstance(getattr(ba, name), type), name
    assert ba.recurrence_matrix(X, 3, 2, ba.FixedRecurrenceRate(0.1)).n == X.size - 4


def test_every_measure_has_a_name_and_a_one_line_description():
    for table in (NAMES, DESCRIPTIONS):
        assert tuple(table) == MEASURES
        assert all(isinstance(v, str) and v.strip() and "\n" not in v for v in table.values())


def test_rqa_validates_x_once_and_builds_r_once(monkeypatch):
    """The public front end validates; the builder below it neither validates nor is called
    twice."""
    from bearing_app.recurrence import matrix, measures

    calls = {"check_finite_array": 0, "build_bits": 0}

    def counted(name, fn):
        def wrapper(*args, **kwargs):
            calls[name] += 1
            return fn(*args, **kwargs)
        return wrapper

    check = counted("check_finite_array", measures.check_finite_array)
    monkeypatch.setattr(measures, "check_finite_array", check)
    monkeypatch.setattr(matrix, "check_finite_array", check)
    monkeypatch.setattr(matrix, "build_bits", counted("build_bits", matrix.build_bits))
    res = rqa(X)
    assert calls == {"check_finite_array": 1, "build_bits": 1}
    assert res.to_dict() == pytest.approx(rqa(X).to_dict(), nan_ok=True)


def test_result_is_an_ordered_read_only_mapping():
    res = rqa(X)
    assert list(res) == list(MEASURES) and len(res) == 13
    assert list(res.keys()) == list(MEASURES)
    assert res["DET"] == res.to_dict()["DET"]
    assert all(isinstance(v, float) for v in res.values())
    assert set(res.to_dict()) == set(MEASURES)
    with pytest.raises(TypeError):
        res["DET"] = 0.0
    assert res.settings == RQASettings()
    assert res.eps == res.recurrence.eps > 0
    assert res.recurrence.n == 400 - 20
    assert "DET=" in repr(res)


def test_settings_or_keywords_give_the_same_result():
    s = RQASettings(m=3, tau=4, threshold=ba.FixedThreshold(0.7), metric="manhattan",
                    theiler=2, lmin=3, vmin=2, convention="pyunicorn", normalize=True)
    a = rqa(X, settings=s)
    b = rqa(X, m=3, tau=4, threshold=ba.FixedThreshold(0.7), metric="manhattan", theiler=2,
            lmin=3, vmin=2, convention="pyunicorn", normalize=True)
    assert a.to_dict() == pytest.approx(b.to_dict(), nan_ok=True)
    assert a.settings == b.settings == s


def test_settings_json_round_trip_and_hashable():
    for s in (RQASettings(), RQASettings(threshold=ba.FixedThreshold(0.3), convention="pyunicorn",
                                         normalize=False, metric="max", theiler=0)):
        d = s.to_dict()
        assert json.loads(json.dumps(d)) == d
        assert RQASettings.from_dict(json.loads(json.dumps(d))) == s
        assert hash(s) == hash(RQASettings.from_dict(d))
    assert RQASettings().to_dict() == {
        "m": 5, "tau": 5, "threshold": {"kind": "rate", "value": 0.05}, "metric": "euclidean",
        "theiler": 1, "lmin": 2, "vmin": 2, "convention": "crp", "normalize": None}


def test_custom_convention_round_trips_and_presets_collapse_to_names():
    custom = dataclasses.replace(ba.CRP, name="crp-white-t2", t2="white_line_mean")
    s = RQASettings(convention=custom)
    assert RQASettings.from_dict(json.loads(json.dumps(s.to_dict()))) == s
    assert RQASettings(convention=ba.PYUNICORN).convention == "pyunicorn"
    res = rqa(X, convention=custom)
    white = rqa(X, convention="pyunicorn", normalize=True)
    crp = rqa(X)
    # only T2 changes, to pyunicorn's mean white line on the crp matrix
    for key in MEASURES:
        if key != "T2":
            assert res[key] == crp[key] or (math.isnan(res[key]) and math.isnan(crp[key]))
    assert res["T2"] != crp["T2"] and white["T2"] > 0


def test_convention_rules_are_validated():
    with pytest.raises(ValueError, match="Convention.t2"):
        dataclasses.replace(ba.CRP, t2="restart")
    assert as_convention("crp") is ba.CRP and as_convention(ba.PYUNICORN) is ba.PYUNICORN


def test_normalize_none_means_convention_default():
    assert rqa(X * 3 + 1, threshold=ba.FixedThreshold(0.5)).to_dict() == \
        rqa(X * 3 + 1, threshold=ba.FixedThreshold(0.5), normalize=True).to_dict()
    assert rqa(X, convention="pyunicorn").recurrence.normalize is False


def test_rqa_from_recurrence_matrix_equals_rqa():
    res = rqa(X, theiler=3, lmin=3)
    again = ba.rqa_from_matrix(res.recurrence.matrix, theiler=3, lmin=3)
    assert again.to_dict() == pytest.approx(res.to_dict(), nan_ok=True, rel=0, abs=0)
    assert math.isnan(again.eps) and again.settings is None


def test_threads_give_the_serial_results():
    signals = [SIGNALS[name](600) for name in ("white", "lorenz", "two_tone", "noisy_sine")] * 3
    serial = [rqa(x).to_dict() for x in signals]
    with ThreadPoolExecutor(max_workers=4) as pool:
        threaded = [r.to_dict() for r in pool.map(rqa, signals)]
    assert threaded == serial


def test_warm_up_is_registered_and_runs():
    from bearing_app import warmup

    assert ("bearing_app.recurrence.measures", "_warm") in warmup._STEPS
    importlib.import_module("bearing_app.recurrence.measures")._warm()
