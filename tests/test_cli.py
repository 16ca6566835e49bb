"""The bearing-app command line: each command's output against the Python API, --help, bad input.

Most cases call ``main([...])`` in-process (fast); a few run the installed ``bearing-app`` script
in a subprocess. Every bad input must exit with status 2, print one line naming the parameter,
and leave no output file (and no temporary file) behind.
"""

import argparse
import json
import math
import os
import re
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import bearing_app as ba
from bearing_app.cli import _rqa_options
from bearing_app.cli import sweep as cli_sweep
from bearing_app.cli import build_parser, main
from bearing_app.cli._messages import in_option_terms
from bearing_app.dynamics.damping import ConstantDamping, TableDamping
from bearing_app.dynamics.params import ModelParams, SimConfig, field_specs
from bearing_app.recurrence.thresholds import FixedRecurrenceRate, FixedThreshold
from bearing_app.recurrence.measures import MEASURES, RQASettings
from bearing_app.study.presets import DEFAULT, DEFAULT_LAWS
from bearing_app.study.sweep import COLUMNS, sweep
from bearing_app.dynamics.units import OperatingPoint, scales, to_model

SMALL = ["--n-samples", "300", "--t-transient", "50", "--dt", "0.1"]
SIM = SimConfig(n_samples=300, t_transient=50.0, dt=0.1)
SCRIPT = Path(sys.executable).with_name("bearing-app")


@pytest.fixture(autouse=True)
def cache_dir(tmp_path, monkeypatch):
    """Every test gets its own on-disk cache, and wide help output (no line wrapping)."""
    d = tmp_path / "cache"
    monkeypatch.setenv("BEARING_APP_CACHE_DIR", str(d))
    monkeypatch.setenv("COLUMNS", "250")
    return d


@pytest.fixture
def out(tmp_path):
    d = tmp_path / "out"
    d.mkdir()
    return d


@pytest.fixture
def inputs(tmp_path):
    """Input files of a test, apart from its outputs (which must be all of out/)."""
    d = tmp_path / "inputs"
    d.mkdir()
    return d


def _same(a, b) -> bool:
    return a == b or (a is None and math.isnan(b)) or (isinstance(a, float) and math.isnan(a)
                                                        and math.isnan(b))


def _assert_measures_equal(got: dict, expected) -> None:
    assert list(got) == list(MEASURES)
    for k in MEASURES:
        assert _same(got[k], expected[k]), (k, got[k], expected[k])


def _signal(n=400):
    rng = np.random.default_rng(7)
    t = np.arange(n) * 0.3
    return np.sin(t) + 0.5 * np.sin(2.3 * t) + 0.05 * rng.standard_normal(n)


# ----------------------------------------------------------------------------------------------
# --help
# ----------------------------------------------------------------------------------------------


def test_help_lists_every_command(capsys):
    assert main(["--help"]) == 0
    text = capsys.readouterr().out
    for command in ("simulate", "rqa", "sweep", "map", "bifurcation", "clear-cache", "serve",
                    "warmup"):
        assert command in text


def test_help_shows_units_and_ranges_from_the_field_specs(capsys):
    assert main(["sweep", "--help"]) == 0
    text = capsys.readouterr().out
    spd = field_specs(OperatingPoint)["speed_rpm"]
    assert f"shaft speed [rpm], range [0, {spd.hi:g}], default {OperatingPoint().speed_rpm:.6g}" in text
    assert "eccentricity e [µm], range [0, 100], default 2" in text
    assert "first clearance [µm], range [0, 100], default 1" in text
    assert "grid step [µm], range (0, 100], default 1" in text
    # the sampling's defaults are the default preset's, i.e. the app's default point
    d = DEFAULT.sim_for()
    assert d.dt == 0.2 and d.n_samples == DEFAULT.n_rp + 4 * 5
    assert "sampling step Δτ, range [1e-06, 10], default 0.2" in text
    assert (f"number of kept samples N, range [100, 1e+06], default N + (m − 1)τ = "
            f"{d.n_samples} (N = {DEFAULT.n_rp} RQA vectors, m = 5, τ = 5)") in text
    assert "discarded transient τ_transient, range [0, 1e+06], default 1000" in text
    assert "embedding dimension m, range [1, inf), default 5" in text
    assert "range (0, 1)" in text and "5%" in text          # --rr
    # the swept quantities are not base-point options of a sweep
    assert "--ric-um" not in text and "--damping-ns-m" not in text
    assert main(["simulate", "--help"]) == 0
    text = capsys.readouterr().out
    assert "radial internal clearance RIC [µm], range [0, 100], default 15" in text
    assert "viscous damping c [N·s/m]" in text and "--damping-law" in text
    assert main(["rqa", "--help"]) == 0
    text = capsys.readouterr().out
    assert "--signal FILE" in text and "--column" in text and "--no-zscore" in text
    assert "--start N" in text and "--length N" in text and "--table POINTS" in text
    assert "--max-seconds S" in text and "--measures LIST" in text
    flat = " ".join(text.split())                           # help wraps long texts
    assert "override it; default default" in flat           # --preset
    assert "default variable, as in the app" in flat        # --damping-law


# ----------------------------------------------------------------------------------------------
# simulate
# ----------------------------------------------------------------------------------------------


def test_simulate_csv_matches_the_api_in_both_units(out, capsys):
    path = out / "sim.csv"
    assert main(["simulate", *SMALL, "--ric-um", "30", "--damping-law", "stepped",
                 "-o", str(path)]) == 0
    df = pd.read_csv(path, comment="#")
    assert list(df.columns) == ["t", "t_s", "x", "x_um", "y", "y_um", "ax", "ax_m_s2", "ay",
                                "ay_m_s2", "contacts"]
    params = ModelParams().replace(ric=1.5, c=0.04)       # 30 µm / 20 µm; stepped: c̃(30) = 0.04
    tr = ba.simulate(params, SIM)
    assert len(df) == 300
    s = scales()
    for col, ref in [("t", tr.t), ("x", tr.x), ("y", tr.y), ("ax", tr.ax), ("ay", tr.ay),
                     ("x_um", tr.x * 20.0), ("y_um", tr.y * 20.0), ("ax_m_s2", tr.ax * s.a0),
                     ("ay_m_s2", tr.ay * s.a0), ("t_s", tr.t / s.omega0)]:
        np.testing.assert_allclose(df[col], ref, rtol=1e-9, atol=1e-12, err_msg=col)
    np.testing.assert_array_equal(df.contacts, tr.contacts)
    assert path.read_text().startswith(f"# bearing_app {ba.__version__} simulate")
    assert "wrote 300 samples" in capsys.readouterr().err


@pytest.mark.parametrize("preset, dt", [("paper", 0.01), ("default", None)])
def test_preset_sets_the_sampling(out, preset, dt):
    from bearing_app.study.presets import PRESETS
    p = PRESETS[preset]
    path = out / "sim.csv"
    assert main(["simulate", "--preset", preset, "--t-transient", "20", "-o", str(path)]) == 0
    df = pd.read_csv(path, comment="#")
    assert len(df) == p.n_rp + (p.rqa.m - 1) * p.rqa.tau        # N RQA vectors + embedding span
    step = df.t[1] - df.t[0]
    assert step == pytest.approx(p.sim.dt if dt is None else dt, rel=1e-12)
    assert df.t[0] == 20.0                                        # an option overrides the preset
    # and for rqa, the embedding given on the command line sets the length
    assert main(["rqa", "--preset", preset, "--t-transient", "20", "--m", "3", "--tau", "2",
                 "-o", str(out / "r.json")]) == 0
    doc = json.loads((out / "r.json").read_text())
    assert doc["n_vectors"] == p.n_rp and doc["settings"]["m"] == 3


def test_preset_is_refused_for_a_signal_file(out, capsys):
    sig = out / "x.npy"
    np.save(sig, np.sin(np.arange(400) * 0.3))
    assert main(["rqa", "--signal", str(sig), "--preset", "paper"]) == 2
    assert "--preset" in capsys.readouterr().err


def test_simulate_failure_exits_1_and_writes_nothing(out, capsys):
    path = out / "sim.csv"
    assert main(["simulate", *SMALL, "--max-steps", "200", "-o", str(path)]) == 1
    assert "simulation failed" in capsys.readouterr().err
    assert list(out.iterdir()) == []


# ----------------------------------------------------------------------------------------------
# rqa
# ----------------------------------------------------------------------------------------------


def test_rqa_of_a_point_equals_simulate_plus_rqa(out, cache_dir):
    path = out / "r.json"
    assert main(["rqa", *SMALL, "--ric-um", "30", "--damping-law", "stepped", "--m", "3",
                 "--tau", "4", "-o", str(path)]) == 0
    doc = json.loads(path.read_text())
    params = to_model(OperatingPoint(ric_um=30.0), damping="stepped")
    tr = ba.simulate(params, SIM)
    ref = ba.rqa(tr.ax, m=3, tau=4)
    _assert_measures_equal(doc["measures"], ref)
    assert doc["eps"] == ref.eps and doc["n_vectors"] == 300 - 2 * 4
    assert doc["version"] == ba.__version__
    assert doc["settings"] == {"m": 3, "tau": 4, "threshold": {"kind": "rate", "value": 0.05},
                               "metric": "euclidean", "theiler": 1, "lmin": 2, "vmin": 2,
                               "convention": "crp", "normalize": None}
    assert doc["zscore"] is True
    src = doc["source"]
    assert src["kind"] == "simulation" and src["params"] == params.to_dict()
    assert src["sim"] == SIM.to_dict() and src["operating_point"]["ric_um"] == 30.0
    assert src["stats"]["peak"] == float(np.max(np.abs(tr.ax)))
    assert any(cache_dir.rglob("*.npz"))                  # the point went into the disk cache
    # the second run reads the cache and gives the same document
    path2 = out / "r2.json"
    assert main(["rqa", *SMALL, "--ric-um", "30", "--damping-law", "stepped", "--m", "3",
                 "--tau", "4", "-o", str(path2)]) == 0
    assert path2.read_text() == path.read_text()


def test_rqa_no_cache_leaves_the_cache_empty(out, cache_dir):
    assert main(["rqa", *SMALL, "--no-cache", "-o", str(out / "r.json")]) == 0
    assert not list(cache_dir.rglob("*.npz"))


def test_rqa_of_the_csv_that_simulate_writes(out):
    sim_csv = out / "sim.csv"
    assert main(["simulate", *SMALL, "--ric-um", "12", "-o", str(sim_csv)]) == 0
    df = pd.read_csv(sim_csv, comment="#")
    # default column: ax
    assert main(["rqa", "--signal", str(sim_csv), "-o", str(out / "ax.json")]) == 0
    doc = json.loads((out / "ax.json").read_text())
    _assert_measures_equal(doc["measures"], ba.rqa(df.ax.to_numpy()))
    # the trace's t_s column gives the sampling rate, ω0/Δτ
    fs = doc["source"].pop("fs_hz")
    assert fs == pytest.approx(scales().omega0 / SIM.dt, rel=1e-9)
    assert doc["source"] == {"kind": "signal", "file": str(sim_csv), "format": "csv",
                             "column": "ax", "start": 0, "n_samples": 300, "file_samples": 300}
    # another column and every RQA option
    assert main(["rqa", "--signal", str(sim_csv), "--column", "ay_m_s2", "--m", "2", "--tau",
                 "3", "--eps", "0.02", "--metric", "max", "--theiler", "0", "--lmin", "3",
                 "--vmin", "4", "--convention", "pyunicorn", "--zscore",
                 "-o", str(out / "ay.json")]) == 0
    doc = json.loads((out / "ay.json").read_text())
    ref = ba.rqa(df.ay_m_s2.to_numpy(), m=2, tau=3, threshold=FixedThreshold(0.02),
                 metric="max", theiler=0, lmin=3, vmin=4, convention="pyunicorn",
                 normalize=True)
    _assert_measures_equal(doc["measures"], ref)
    assert doc["eps"] == 0.02 and doc["zscore"] is True and doc["source"]["column"] == "ay_m_s2"
    assert doc["settings"] == {"m": 2, "tau": 3, "threshold": {"kind": "eps", "value": 0.02},
                               "metric": "max", "theiler": 0, "lmin": 3, "vmin": 4,
                               "convention": "pyunicorn", "normalize": True}


def test_rqa_of_npy_and_of_a_csv_without_ax(out, capsys):
    x = _signal()
    np.save(out / "x.npy", x)
    assert main(["rqa", "--signal", str(out / "x.npy"), "--rr", "10%", "--no-zscore"]) == 0
    doc = json.loads(capsys.readouterr().out)
    ref = ba.rqa(x, threshold=FixedRecurrenceRate(0.10), normalize=False)
    _assert_measures_equal(doc["measures"], ref)
    assert doc["eps"] == ref.eps and doc["zscore"] is False
    assert doc["settings"]["threshold"] == {"kind": "rate", "value": 0.1}
    assert doc["source"]["format"] == "npy" and doc["source"]["n_samples"] == 400
    # comments, a text column first, no 'ax': the first numeric column is taken
    lines = ["# recorded on rig 2", "label,v,w"] + [f"s{i},{v!r},{-v!r}" for i, v in enumerate(x.tolist())]
    lines.insert(5, "# a comment between samples")
    (out / "x.csv").write_text("\n".join(lines) + "\n")
    assert main(["rqa", "--signal", str(out / "x.csv"), "--rr", "0.1", "--no-zscore"]) == 0
    doc2 = json.loads(capsys.readouterr().out)
    assert doc2["source"]["column"] == "v" and doc2["measures"] == doc["measures"]


def test_rqa_nan_measures_are_null(out):
    # a fixed ε below every distance: no recurrences (K = 0), so DET, LAM, … are NaN
    x = _signal()
    np.save(out / "x.npy", x)
    assert main(["rqa", "--signal", str(out / "x.npy"), "--eps", "1e-9",
                 "-o", str(out / "r.json")]) == 0
    text = (out / "r.json").read_text()
    assert "NaN" not in text
    doc = json.loads(text)
    ref = ba.rqa(x, threshold=FixedThreshold(1e-9))
    assert math.isnan(ref["DET"]) and doc["measures"]["DET"] is None
    _assert_measures_equal(doc["measures"], ref)


# ----------------------------------------------------------------------------------------------
# Defaults: the app's default point
# ----------------------------------------------------------------------------------------------


def test_rqa_and_simulate_without_options_are_the_apps_default_point(out):
    """No --preset, no --damping-law: the "default" preset and the app's variable (stepped)
    law, so the command line and the app give the same numbers for the same RIC."""
    from bearing_app.ui.state import AppState

    app = AppState(auto_sweep=False, ric_um=15)
    assert main(["rqa", "--ric-um", "15", "-o", str(out / "r.json")]) == 0
    doc = json.loads((out / "r.json").read_text())
    _assert_measures_equal(doc["measures"], app.point)
    assert doc["eps"] == float(app.point.eps)
    assert doc["n_vectors"] == app.n_rp == DEFAULT.n_rp == 1500
    assert doc["settings"] == app.point.settings.to_dict()
    src = doc["source"]
    assert src["params"] == app.trajectory.params.to_dict()
    assert src["sim"] == app.trajectory.config.to_dict() == DEFAULT.sim_for().to_dict()
    assert src["sim"]["dt"] == 0.2 and src["n_samples"] == 1520
    assert src["damping_law"]["name"] == "stepped"
    c0 = scales().c0
    assert src["operating_point"]["damping_ns_m"] == pytest.approx(0.07 * c0)   # c̃(15 µm)
    assert main(["simulate", "--ric-um", "15", "-o", str(out / "t.csv")]) == 0
    text = (out / "t.csv").read_text()
    assert "# damping: stepped: " in text and "at RIC = 15 µm c̃ = 0.07" in text
    df = pd.read_csv(out / "t.csv", comment="#")
    np.testing.assert_allclose(df.ax, app.trajectory.ax, rtol=1e-9, atol=1e-12)


def test_sweep_without_options_is_the_default_preset_with_the_default_laws(out):
    path = out / "s.csv"
    assert main(["sweep", "--ric", "5,30", "--quiet", "-o", str(path)]) == 0
    meta = json.loads(path.read_text().splitlines()[1][2:])
    assert meta["sim"] == DEFAULT.sim_for().to_dict() and meta["rqa"] == DEFAULT.rqa.to_dict()
    ref = sweep([5.0, 30.0], DEFAULT_LAWS, to_model(DEFAULT.operating), DEFAULT.sim_for(),
                DEFAULT.rqa, cache=None)
    got = pd.read_csv(path, comment="#")
    assert list(got.law) == ["constant", "constant", "stepped", "stepped"]
    for k in MEASURES:
        np.testing.assert_allclose(got[k], ref.columns[k], rtol=1e-11, atol=0, err_msg=k)


def test_damping_ns_m_gives_a_constant_damping_instead_of_the_law(out):
    assert main(["rqa", *SMALL, "--ric-um", "30", "--damping-ns-m", "531.42",
                 "-o", str(out / "r.json")]) == 0
    src = json.loads((out / "r.json").read_text())["source"]
    assert src["damping_law"] is None
    assert src["params"]["c"] == pytest.approx(531.42 / scales().c0)


# ----------------------------------------------------------------------------------------------
# Signal windows and the size of one RQA
# ----------------------------------------------------------------------------------------------


def test_rqa_of_a_window_equals_the_api_on_that_slice(inputs, capsys):
    x = _signal(1000)
    x[17] = np.inf                  # outside the window: not analysed, so not refused
    np.save(inputs / "x.npy", x)
    (inputs / "x.csv").write_text("t,ax\n" + "".join(f"{i},{v!r}\n" for i, v in
                                                       enumerate(x.tolist())))
    ref = ba.rqa(x[100:500])
    for name in ("x.npy", "x.csv"):
        path = str(inputs / name)
        assert main(["rqa", "--signal", path, "--start", "100", "--length", "400"]) == 0
        doc = json.loads(capsys.readouterr().out)
        _assert_measures_equal(doc["measures"], ref)
        assert doc["n_vectors"] == 400 - 4 * 5
        fmt = name[-3:]
        assert doc["source"] == {"kind": "signal", "file": path, "format": fmt,
                                 "column": None if fmt == "npy" else "ax", "start": 100,
                                 "n_samples": 400, "file_samples": 1000, "fs_hz": None}
    # --start alone: to the end
    assert main(["rqa", "--signal", str(inputs / "x.npy"), "--start", "600"]) == 0
    doc = json.loads(capsys.readouterr().out)
    _assert_measures_equal(doc["measures"], ba.rqa(x[600:]))


def test_a_sweep_takes_at_most_the_stated_number_of_vectors_per_point(out, monkeypatch,
                                                                     capsys):
    """The limit at a small value (the real one costs seconds per point): N above it is
    refused for a sweep, with the limit and the way to ask for less named."""
    monkeypatch.setattr(_rqa_options, "MAX_RQA_VECTORS", 300)
    assert main(["sweep", "--n-samples", "321", "--ric", "5", "-o", str(out / "x.csv")]) == 2
    err = capsys.readouterr().err
    assert "--n-samples 321, i.e. N = 301 RQA vectors" in err
    assert "one RQA takes at most 300 vectors" in err and "give at most --n-samples 320" in err
    assert list(out.iterdir()) == []


def test_an_rqa_predicted_too_slow_is_refused_until_max_seconds_allows_it(inputs, out,
                                                                        capsys):
    from bearing_app.recurrence.cost import rqa_cost

    np.save(inputs / "x.npy", _signal(900))
    sig, r = str(inputs / "x.npy"), str(out / "r.json")
    predicted = rqa_cost(900, 5, 5).seconds
    limit = f"{predicted / 2:.6g}"
    assert main(["rqa", "--signal", sig, "--max-seconds", limit, "-o", r]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert (f"--signal {sig!r} has 900 samples, i.e. N = 880 RQA vectors with m = 5, τ = 5: "
            "the RQA is predicted to take") in err
    assert f"more than --max-seconds {limit}; raise --max-seconds or select a window" in err
    assert "leaving out Clust and Trans (--measures)" in err
    assert list(out.iterdir()) == []
    assert main(["rqa", "--signal", sig, "--max-seconds", f"{predicted * 2:.6g}", "-o", r]) == 0
    assert main(["rqa", "--signal", sig, "--max-seconds", "0", "-o", r]) == 2
    assert "--max-seconds: '0' is not a number of seconds > 0" in capsys.readouterr().err


def test_measures_option_computes_and_writes_only_those(inputs, out, capsys):
    x = _signal(700)
    np.save(inputs / "x.npy", x)
    r = out / "r.json"
    assert main(["rqa", "--signal", str(inputs / "x.npy"), "--measures", "LAM,DET",
                 "-o", str(r)]) == 0
    doc = json.loads(r.read_text())
    full = ba.rqa(x)
    assert doc["measures"] == {"DET": full["DET"], "LAM": full["LAM"]}
    assert doc["not_computed"] == [k for k in ba.MEASURES if k not in ("DET", "LAM")]
    assert "wrote DET, LAM to" in capsys.readouterr().err
    assert main(["rqa", "--signal", str(inputs / "x.npy"), "--measures", "DET,det",
                 "-o", str(out / "s.json")]) == 2
    err = capsys.readouterr().err
    assert "--measures:" in err and "unknown name 'det'" in err and "allowed names: RR" in err
    assert not (out / "s.json").exists()


def test_progress_bar_above_two_seconds_predicted():
    import io

    from bearing_app.cli._rqa_cost import progress

    quiet, shown = io.StringIO(), io.StringIO()
    with progress(1.9, quiet):
        pass
    with progress(2.5, shown):
        pass
    assert quiet.getvalue() == ""
    assert shown.getvalue().startswith("\rRQA [") and "of ~2 s predicted" in shown.getvalue()


def test_the_readme_states_the_limits_the_code_applies():
    from bearing_app.study.signals import MAX_CSV_BYTES

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    limit = _rqa_options.MAX_RQA_VECTORS
    assert f"at most {limit:,} vectors".replace(",", " ") in readme
    assert f"--length {limit + 4 * 5}" in readme
    assert f"up to {MAX_CSV_BYTES // 10**6} MB" in readme


def test_two_million_samples_are_refused_at_once_not_with_a_memory_error(inputs, out, capsys):
    sig = inputs / "long.npy"
    np.save(sig, np.zeros(2_000_000))      # the RQA would need 500 GB for its matrix alone
    assert main(["rqa", "--signal", str(sig), "-o", str(out / "r.json")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert ("has 2000000 samples, i.e. N = 1999980 RQA vectors with m = 5, τ = 5: the RQA "
            "would need 500 GB") in err and "this machine has available" in err
    assert "--start and --length" in err
    assert list(out.iterdir()) == []


def test_a_csv_signal_above_the_size_limit_is_refused_before_reading(inputs, out, monkeypatch,
                                                                    capsys):
    from bearing_app.study import signals

    monkeypatch.setattr(signals, "MAX_CSV_BYTES", 1000)
    (inputs / "x.csv").write_text("ax\n" + "".join(f"{v!r}\n" for v in _signal().tolist()))
    assert main(["rqa", "--signal", str(inputs / "x.csv"), "-o", str(out / "r.json")]) == 2
    err = capsys.readouterr().err
    assert "a CSV signal may have at most 0.001 MB" in err and "numpy.save" in err
    assert list(out.iterdir()) == []


# ----------------------------------------------------------------------------------------------
# The table damping law
# ----------------------------------------------------------------------------------------------

TABLE = "1:0.10, 25:0.05, 50:0.01"
TABLE_LAW = TableDamping((1.0, 25.0, 50.0), (0.10, 0.05, 0.01))


def test_table_law_of_a_point_equals_the_api(out):
    params = to_model(OperatingPoint(ric_um=30.0), damping=TABLE_LAW)
    assert params.c == pytest.approx(0.05 - 0.04 * 5 / 25)        # between 25 and 50 µm
    assert main(["rqa", *SMALL, "--ric-um", "30", "--damping-law", "table", "--table", TABLE,
                 "--m", "3", "--tau", "4", "-o", str(out / "r.json")]) == 0
    doc = json.loads((out / "r.json").read_text())
    tr = ba.simulate(params, SIM)
    _assert_measures_equal(doc["measures"], ba.rqa(tr.ax, m=3, tau=4))
    assert doc["source"]["params"] == params.to_dict()
    assert doc["source"]["damping_law"] == TABLE_LAW.to_dict()
    assert main(["simulate", *SMALL, "--ric-um", "30", "--damping-law", "table",
                 "--table", TABLE, "-o", str(out / "t.csv")]) == 0
    df = pd.read_csv(out / "t.csv", comment="#")
    np.testing.assert_allclose(df.ax, tr.ax, rtol=1e-9, atol=1e-12)


def test_sweep_with_the_table_law_equals_the_api(out):
    path = out / "s.json"
    assert main(["sweep", "--ric", "5,30", "--laws", "constant,table", "--table", TABLE,
                 *SMALL, "--m", "3", "--tau", "4", "--quiet", "-o", str(path)]) == 0
    doc = json.loads(path.read_text())
    assert doc["meta"]["laws"] == [ConstantDamping().to_dict(), TABLE_LAW.to_dict()]
    ref = sweep([5.0, 30.0], ("constant", TABLE_LAW), sim=SIM, rqa=RQASettings(m=3, tau=4),
                cache=None)
    assert [r["c"] for r in doc["rows"]] == list(ref.columns["c"])
    for i, row in enumerate(doc["rows"]):
        for k in MEASURES:
            assert _same(row[k], ref.columns[k][i]), k


def test_the_app_and_the_command_line_read_tables_with_one_function():
    from bearing_app.dynamics import damping
    from bearing_app.ui import state

    assert state.parse_table is damping.parse_table
    assert damping.parse_table(TABLE) == TABLE_LAW


# ----------------------------------------------------------------------------------------------
# Messages name options, not the API's parameters
# ----------------------------------------------------------------------------------------------

#: Names of the core's API that a user of the command line never typed.
API_NAMES = re.compile(r"\bnormalize\b|ModelParams|SimConfig|TableDamping|(?<!-)\btheiler =|"
                       r"(?<!-)\brate =|embedded with m =|lengthen x")


@pytest.mark.parametrize("argv, fragment", [
    (["rqa", "--signal", "{const}"], "the series is constant (every value = 1), so it cannot be "
                                     "z-scored; give --no-zscore to analyse it unscaled"),
    (["rqa", "--signal", "{wide}", "--convention", "pyunicorn"],
     "distances between delay vectors overflow float64 (z-score it: --zscore)"),
    (["rqa", "--signal", "{const}", "--length", "10", "--no-zscore"],
     "a series of length 10 embedded with --m 5 and --tau 5 gives N = -10 vectors, and a "
     "recurrence plot needs at least 2 (lower --m or --tau, or analyse more samples)"),
    (["rqa", *SMALL, "--theiler", "2000"], "--theiler = 2000 leaves no pair of vectors outside "
                                           "the Theiler window: with N = 280 vectors"),
    (["rqa", "--m", "1000", "--tau", "1000"], "--m 1000 and --tau 1000 need N + (m − 1)τ = "
                                              "1000500 samples for the preset's N = 1500"),
    (["sweep", "--ric", "5,3"], "--ric: the clearances must be strictly increasing"),
])
def test_core_messages_name_the_options(argv, fragment, inputs, out, capsys):
    np.save(inputs / "const.npy", np.ones(400))
    np.save(inputs / "wide.npy", _signal() * 1e160)
    argv = [a.format(const=inputs / "const.npy", wide=inputs / "wide.npy") for a in argv]
    assert main([*argv, "-o", str(out / ("r.json" if argv[0] == "rqa" else "s.csv"))]) == 2
    err = capsys.readouterr().err
    assert fragment in err, err
    assert not API_NAMES.search(err), err
    assert list(out.iterdir()) == []


@pytest.mark.parametrize("core, cli", [
    ("ModelParams.ric = 5.5 is outside the allowed range [0, 5]",
     "ric (dimensionless, set by --ric-um) = 5.5 is outside the allowed range [0, 5]"),
    ("ModelParams.c = 6 is outside the allowed range [0, 5]",
     "c (dimensionless, set by --damping-ns-m or --damping-law) = 6 is outside"),
    ("SimConfig.n_samples = 2000000 is outside the allowed range [100, 1e+06]",
     "--n-samples = 2000000 is outside"),
    ("rate = 1.5 is outside the allowed range (0, 1)", "--rr = 1.5 is outside"),
    ("RQA failed: x is constant (every value = 0), so it cannot be z-scored; pass "
     "normalize=False to analyse it unscaled",
     "RQA failed: the series is constant (every value = 0), so it cannot be z-scored; give "
     "--no-zscore to analyse it unscaled"),
    ("laws contains the same law twice: ['stepped', 'stepped']", "--laws contains the same"),
])
def test_the_mapping_from_api_names_to_options(core, cli):
    assert cli in in_option_terms(core)
    assert not API_NAMES.search(in_option_terms(core))


# ----------------------------------------------------------------------------------------------
# Parsers: no abbreviations, ranges for every number
# ----------------------------------------------------------------------------------------------


def _parsers(parser):
    yield parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                yield from _parsers(sub)


def test_no_parser_takes_abbreviated_options(capsys):
    parsers = list(_parsers(build_parser()))
    assert len(parsers) == 10 and all(p.allow_abbrev is False for p in parsers)
    for argv, word in [(["simulate", "--m", "5"], "--m"),           # was --max-steps 5
                       (["rqa", "--no-z"], "--no-z"), (["sweep", "--ric-m", "5"], "--ric-m"),
                       (["clear-cache", "--dry"], "--dry")]:
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert f"unrecognized arguments: {word}" in err and err.count("\n") == 1


@pytest.mark.parametrize("argv, fragment", [
    (["--port", "0"], "argument --port: port = 0 is outside the allowed range [1, 65535]"),
    (["--port", "65536"], "argument --port: port = 65536 is outside the allowed range"),
    (["--port", "http"], "argument --port: 'http' is not an integer; allowed range [1, 65535]"),
    (["--num-threads", "0"], "argument --num-threads: num_threads = 0 is outside the allowed "
                             "range [1, inf)"),
    (["--num-procs", "0"], "argument --num-procs: num_procs = 0 is outside the allowed range "
                           "[1, 64]"),
    (["--num-procs", "65"], "argument --num-procs: num_procs = 65 is outside the allowed range"),
    (["--num-procs", "2.5"], "argument --num-procs: '2.5' is not an integer; allowed range "
                             "[1, 64]"),
])
def test_serve_checks_the_port_and_the_threads(argv, fragment, capsys):
    assert main(["serve", *argv]) == 2
    assert fragment in capsys.readouterr().err
    args = build_parser().parse_args(["serve", "--port", "65535", "--num-threads", "1"])
    assert (args.port, args.num_threads) == (65535, 1)
    args = build_parser().parse_args(["serve"])
    assert (args.port, args.num_threads, args.num_procs) == (5006, 4, 1)


@pytest.mark.parametrize("procs, expected", [([], None), (["--num-procs", "1"], None),
                                             (["--num-procs", "3"], "3")])
def test_serve_hands_the_processes_and_the_message_limit_to_panel(procs, expected, monkeypatch):
    import panel.command

    from bearing_app.cli import serve
    seen = []
    monkeypatch.setattr(panel.command, "main", lambda: seen.append(list(sys.argv)))
    monkeypatch.setattr(sys, "argv", list(sys.argv))
    assert main(["serve", "--port", "5999", *procs]) == 0
    (argv,) = seen
    assert argv[:2] == ["panel", "serve"] and argv[argv.index("--port") + 1] == "5999"
    assert argv[argv.index("--websocket-max-message-size") + 1] == str(serve.WEBSOCKET_MAX_BYTES)
    # one process: panel's own default, no flag
    assert (argv[argv.index("--num-procs") + 1] if "--num-procs" in argv else None) == expected


# ----------------------------------------------------------------------------------------------
# sweep
# ----------------------------------------------------------------------------------------------


def test_sweep_csv_equals_the_api(out, capsys):
    path = out / "s.csv"
    assert main(["sweep", "--ric", "5,20,40", "--laws", "constant,stepped", *SMALL,
                 "--m", "3", "--tau", "4", "--speed-rpm", "9000", "--workers", "2",
                 "-o", str(path)]) == 0
    err = capsys.readouterr().err
    assert "\r" in err and "6/6" in err and "0 failed" in err          # progress bar, summary
    base = to_model(OperatingPoint(speed_rpm=9000.0))
    ref = sweep([5.0, 20.0, 40.0], ("constant", "stepped"), base, SIM, RQASettings(m=3, tau=4),
                cache=None)
    got = pd.read_csv(path, comment="#")
    exp = ref.to_pandas()
    assert list(got.columns) == list(COLUMNS) and len(got) == 6
    for k in COLUMNS:
        if exp[k].dtype.kind == "f":
            np.testing.assert_allclose(got[k], exp[k], rtol=1e-11, atol=0, err_msg=k)
        else:
            assert list(got[k]) == list(exp[k]), k
    meta = json.loads(path.read_text().splitlines()[1][2:])
    assert meta["version"] == ba.__version__ and meta["ric_um"] == [5.0, 20.0, 40.0]
    base_inputs = {k: v for k, v in base.to_dict().items() if k not in ("ric", "c")}
    assert meta["base"] == base_inputs and meta["sim"] == SIM.to_dict()
    assert meta["rqa"] == RQASettings(m=3, tau=4).to_dict()


def test_sweep_json_and_stdout_and_quiet(out, capsys):
    path = out / "s.json"
    args = ["sweep", "--ric", "8,16", "--laws", "linear", *SMALL, "--m", "3", "--tau", "4"]
    assert main([*args, "-o", str(path), "--quiet"]) == 0
    assert capsys.readouterr().err == ""                                # --quiet: no bar
    doc = json.loads(path.read_text())
    ref = sweep([8.0, 16.0], ("linear",), sim=SIM, rqa=RQASettings(m=3, tau=4), cache=None)
    assert [r["ric_um"] for r in doc["rows"]] == [8.0, 16.0]
    for row, k in [(r, k) for r in range(2) for k in MEASURES]:
        assert _same(doc["rows"][row][k], ref.columns[k][row]), k
    assert doc["meta"]["laws"] == [ba.LinearDamping().to_dict()]
    assert main([*args, "-o", "-"]) == 0                                # '-' = CSV on stdout
    cap = capsys.readouterr()
    assert cap.out.startswith("# bearing_app") and "law,ric_um" in cap.out
    assert "2/2" in cap.err


def test_sweep_grid_options(out):
    path = out / "s.csv"
    assert main(["sweep", "--ric-min", "1", "--ric-max", "1.5", "--ric-step", "0.1",
                 "--laws", "constant", *SMALL, "--m", "3", "--tau", "4", "--quiet",
                 "-o", str(path)]) == 0
    assert list(pd.read_csv(path, comment="#").ric_um) == [1.0, 1.1, 1.2, 1.3, 1.4, 1.5]
    # the default grid: 1, 2, …, 50 µm
    assert main(["sweep", "--laws", "constant", *SMALL, "--m", "3", "--tau", "4", "--quiet",
                 "-o", str(path)]) == 0
    assert list(pd.read_csv(path, comment="#").ric_um) == [float(r) for r in range(1, 51)]


def test_sweep_uses_and_skips_the_cache(out, cache_dir):
    args = ["sweep", "--ric", "6,9", "--laws", "constant", *SMALL, "--m", "3", "--tau", "4",
            "--quiet"]
    assert main([*args, "--no-cache", "-o", str(out / "a.csv")]) == 0
    assert not list(cache_dir.rglob("*.npz"))
    assert main([*args, "-o", str(out / "b.csv")]) == 0
    # 2 trajectories, 2 points, 1 sweep
    assert sorted(p.parent.parent.name for p in cache_dir.rglob("*.npz")) == [
        "point", "point", "sweep"]   # sweeps cache point results, not trajectories
    assert (out / "a.csv").read_text() == (out / "b.csv").read_text()


def test_interrupted_sweep_writes_nothing(out, monkeypatch, capsys):
    def interrupt(self, done, total):
        if done == 2:
            raise KeyboardInterrupt
    monkeypatch.setattr(cli_sweep._ProgressBar, "__call__", interrupt)
    assert main(["sweep", "--ric", "5,10,15", *SMALL, "--m", "3", "--tau", "4", "--workers",
                 "1", "-o", str(out / "s.csv")]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert list(out.iterdir()) == []


# ----------------------------------------------------------------------------------------------
# clear-cache
# ----------------------------------------------------------------------------------------------


def test_clear_cache_dry_run_and_clear(out, cache_dir, capsys):
    assert main(["sweep", "--ric", "6,9", "--laws", "constant", *SMALL, "--m", "3", "--tau",
                 "4", "--quiet", "-o", str(out / "s.csv")]) == 0
    files = list(cache_dir.rglob("*.npz"))
    assert len(files) == 3
    size = sum(f.stat().st_size for f in files)
    assert main(["clear-cache", "--dry-run"]) == 0
    text = capsys.readouterr().out
    assert str(cache_dir) in text and "3 cached entries" in text and "nothing removed" in text
    assert "point 2, sweep 1" in text and f"{size / 1000:.1f} kB" in text
    assert len(list(cache_dir.rglob("*.npz"))) == 3
    assert main(["clear-cache"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("removed 3 files") and str(cache_dir) in text
    assert not list(cache_dir.rglob("*.npz"))
    assert main(["clear-cache", "--dry-run"]) == 0
    assert "0 cached entries" in capsys.readouterr().out


def test_clear_cache_when_disabled(monkeypatch, capsys):
    monkeypatch.setenv("BEARING_APP_CACHE_DIR", "off")
    assert main(["clear-cache"]) == 0
    assert "disabled" in capsys.readouterr().out


# ----------------------------------------------------------------------------------------------
# Bad input: status 2, one line naming the parameter, nothing written
# ----------------------------------------------------------------------------------------------


def _bad_files(d: Path) -> dict[str, Path]:
    x = _signal().tolist()           # Python floats: repr() is the shortest round-trip text
    files = {}

    def text(name, body):
        files[name] = d / name
        files[name].write_text(body)

    text("empty.csv", "")
    text("header_only.csv", "# a comment\nax\n")
    text("nan.csv", "ax\n" + "\n".join(map(repr, x[:10])) + "\nnan\n" + "\n".join(map(repr, x[10:])))
    text("blank_cell.csv", "t,ax\n" + "".join(f"{i},{v!r}\n" for i, v in enumerate(x[:50]))
         + "50,\n")
    # two columns of numbers and no names (one column needs no header and is read)
    text("no_header.csv", "".join(f"{i},{v!r}\n" for i, v in enumerate(x)))
    text("ragged.csv", "t,ax\n0,1.0\n1\n")
    text("words.csv", "ax\n0.1\nabc\n")
    files["binary.csv"] = d / "binary.csv"
    files["binary.csv"].write_bytes(b"\xff\xfe\x00\x81binary")
    files["garbage.npy"] = d / "garbage.npy"
    files["garbage.npy"].write_bytes(b"not a numpy file at all")
    for name, arr in [("matrix.npy", np.zeros((20, 3))), ("empty.npy", np.zeros(0)),
                      ("strings.npy", np.array(["a", "b"]))]:
        files[name] = d / name
        np.save(files[name], arr)
    a = np.array(x)
    a[17] = np.inf
    files["inf.npy"] = d / "inf.npy"
    np.save(files["inf.npy"], a)
    return files


BAD = [
    # sweep: grids
    (["sweep", "--ric", ""], "--ric is empty"),
    (["sweep", "--ric", ",,"], "--ric is empty"),
    (["sweep", "--ric", "5,3"], "--ric: the clearances must be strictly increasing: 5 µm is "
                                "followed by 3 µm"),
    (["sweep", "--ric", "5,5"], "strictly increasing"),
    (["sweep", "--ric", "5,abc"], "--ric: 'abc' is not a number"),
    (["sweep", "--ric", "5,120"], "--ric: RIC = 120 is outside the allowed range [0, 100] (µm)"),
    (["sweep", "--ric=-1,5"], "--ric: RIC = -1 is outside the allowed range [0, 100] (µm)"),
    (["sweep", "--ric", "5,nan"], "NaN or inf"),
    (["sweep", "--ric-min", "10", "--ric-max", "5"], "--ric-max = 5 is below --ric-min = 10"),
    (["sweep", "--ric-max", "120"], "argument --ric-max: RIC = 120 is outside the allowed range [0, 100] (µm)"),
    (["sweep", "--ric-min", "-1"], "argument --ric-min: RIC = -1 is outside the allowed range [0, 100]"),
    (["sweep", "--ric-step", "0"], "argument --ric-step: RIC step = 0 is outside the allowed range (0, 100]"),
    (["sweep", "--ric-step", "1e-5"], "at most 10000 are allowed"),
    (["sweep", "--ric", "1,2", "--ric-min", "1"], "--ric cannot be combined with --ric-min"),
    # sweep: laws and other options
    (["sweep", "--laws", "constant,cubic"], "damping law = 'cubic' is not one of the allowed values"),
    (["sweep", "--laws", ""], "argument --laws: give at least one damping law"),
    (["sweep", "--laws", "stepped,variable"], "--laws contains the same law twice"),
    (["sweep", "--ric-um", "5"], "--ric-um is not an option of this command"),
    (["sweep", "--damping-law", "constant"], "--damping-law is not an option of this command"),
    (["sweep", "--workers", "0"], "argument --workers: workers = 0 is outside the allowed range [1, inf)"),
    (["sweep", "--m", "30", "--tau", "20"], "(m - 1)*tau = (30 - 1)*20 = 580 must be < len(x) - 1 = 299"),
    (["sweep", "--n-samples", "50"], "argument --n-samples: n_samples = 50 is outside the allowed range [100, 1e+06]"),
    (["sweep", "--rr", "5%", "--eps", "0.1"], "argument --eps: not allowed with argument --rr"),
    (["sweep", "--zscore", "--no-zscore"], "argument --no-zscore: not allowed with argument --zscore"),
    (["sweep", "--speed-rpm", "-5"], "argument --speed-rpm: speed_rpm = -5 is outside the allowed range [0, "),
    (["sweep", "-o", "{out}/s.txt"], "must end in .csv or .json"),
    (["sweep", "-o", "{out}/missing/s.csv"], "does not exist"),
    # rqa: options
    (["rqa", "--m", "0"], "argument --m: m = 0 is outside the allowed range [1, inf)"),
    (["rqa", "--tau", "x"], "argument --tau: 'x' is not an integer; allowed range [1, inf)"),
    (["rqa", "--rr", "1.5"], "argument --rr: rr = 1.5 is outside the allowed range (0, 1)"),
    (["rqa", "--rr", "150%"], "argument --rr: rr = 1.5 is outside the allowed range (0, 1)"),
    (["rqa", "--eps", "-1"], "argument --eps: eps = -1 is outside the allowed range (0, inf)"),
    (["rqa", "--metric", "cosine"], "argument --metric: invalid choice: 'cosine'"),
    (["rqa", "--ric-um", "120"], "argument --ric-um: ric_um = 120 is outside the allowed range [0, 100] (µm)"),
    (["rqa", "--ric-um", "nan"], "ric_um = nan must be finite; allowed range [0, 100] (µm)"),
    (["rqa", "--damping-law", "stepped", "--damping-ns-m", "100"], "--damping-law and --damping-ns-m"),
    (["rqa", "--column", "ax"], "--column needs --signal"),
    (["rqa", "--signal", "{f[empty.csv]}", "--ric-um", "3"], "--signal cannot be combined with --ric-um"),
    (["rqa", "--signal", "{f[empty.csv]}", "--dt", "0.2"], "--signal cannot be combined with --dt"),
    (["rqa", "--signal", "{f[matrix.npy]}", "--column", "ax"], "--column applies to CSV signals"),
    # rqa: signal files
    (["rqa", "--signal", "{out}/missing.csv"], "cannot read"),
    (["rqa", "--signal", "{out}"], "cannot read"),
    (["rqa", "--signal", "{f[empty.csv]}"], "is empty (no header line and no samples)"),
    (["rqa", "--signal", "{f[header_only.csv]}"], "has a header but contains no samples"),
    (["rqa", "--signal", "{f[nan.csv]}"], "column 'ax' contains NaN, inf or an empty cell (1 of 401 samples, first at line 12)"),
    (["rqa", "--signal", "{f[blank_cell.csv]}"], "contains NaN, inf or an empty cell (1 of 51 samples, first at line 52)"),
    (["rqa", "--signal", "{f[no_header.csv]}"], "has no header line"),
    (["rqa", "--signal", "{f[ragged.csv]}"], "line 3 has 1 fields, the header has 2"),
    (["rqa", "--signal", "{f[words.csv]}"], "line 3, column 'ax': 'abc' is not a number"),
    (["rqa", "--signal", "{f[words.csv]}", "--column", "ay"], "--column = 'ay' is not a column"),
    (["rqa", "--signal", "{f[binary.csv]}"], "is not a UTF-8 text (CSV) file"),
    (["rqa", "--signal", "{f[garbage.npy]}"], "is not a readable .npy array"),
    (["rqa", "--signal", "{f[matrix.npy]}"], "has shape (20, 3); a 1-D array is needed"),
    (["rqa", "--signal", "{f[empty.npy]}"], "contains no samples"),
    (["rqa", "--signal", "{f[strings.npy]}"], "a real-valued array is needed"),
    (["rqa", "--signal", "{f[inf.npy]}"], "contains NaN or inf (1 of 400 samples, first at index 17)"),
    (["rqa", "--signal", "{f[inf.npy]}", "-o", "{out}/missing/r.json"], "does not exist"),
    # rqa: the window of a signal
    (["rqa", "--signal", "{f[inf.npy]}", "--start", "400"], "--start = 400 is beyond the last "
                                                             "sample of"),
    (["rqa", "--signal", "{f[inf.npy]}", "--start", "390", "--length", "20"],
     "--length = 20 runs past the end of"),
    (["rqa", "--signal", "{f[inf.npy]}", "--start=-1"], "argument --start: start = -1 is outside "
                                                        "the allowed range [0, inf) (samples)"),
    (["rqa", "--signal", "{f[inf.npy]}", "--length", "0"], "argument --length: length = 0 is "
                                                           "outside the allowed range [1, inf)"),
    (["rqa", "--signal", "{f[inf.npy]}", "--length", "2.5"], "argument --length: '2.5' is not "
                                                             "an integer"),
    (["rqa", "--signal", "{f[inf.npy]}", "--length", "10"], "(m - 1)*tau = (5 - 1)*5 = 20 must "
                                                            "be < len(x) - 1 = 9"),
    (["rqa", "--signal", "{f[inf.npy]}", "--start", "10", "--length", "100"],
     "contains NaN or inf (1 of 100 samples, first at index 17)"),
    (["rqa", "--start", "5"], "--start needs --signal"),
    (["rqa", "--start", "5", "--length", "200"], "--start, --length need --signal"),
    # the table law
    (["rqa", "--damping-law", "table", "--table", "1:0.1, 25-0.05"],
     "argument --table: damping table item 2 ('25-0.05') must look like 'RIC_µm:c̃'"),
    (["rqa", "--damping-law", "table", "--table", "1:0.1, 25:9"],
     "argument --table: damping table item 2 ('25:9'): c̃ = 9 is outside the allowed range [0, 5]"),
    (["simulate", "--damping-law", "table", "--table", "30:0.1; 20:0.2"],
     "argument --table: damping table item 2 ('20:0.2'): the clearances must increase"),
    (["simulate", "--table", "1:0.1"], "--table gives the points of the table law; it needs "
                                       "--damping-law table"),
    (["rqa", "--damping-ns-m", "100", "--table", "1:0.1"], "it needs --damping-law table"),
    (["sweep", "--laws", "constant,stepped", "--table", "1:0.1"],
     "--table gives the points of the table law; it needs table in --laws (now constant,stepped)"),
    (["sweep", "--table", " "], "argument --table: damping table is empty"),
    (["rqa", "--signal", "{f[inf.npy]}", "--table", "1:0.1"], "--signal cannot be combined with "
                                                              "--table"),
    # simulate
    (["simulate", "--ric-um", "120"], "argument --ric-um: ric_um = 120 is outside the allowed range [0, 100] (µm)"),
    (["simulate", "--dt", "0"], "argument --dt: dt = 0 is outside the allowed range [1e-06, 10]"),
    (["simulate", "--n-in", "2.5"], "argument --n-in: '2.5' is not an integer"),
    (["simulate", "--damping-law", "cubic"], "argument --damping-law: invalid choice: 'cubic'"),
    # no command
    ([], "the following arguments are required: COMMAND"),
]


@pytest.mark.parametrize("argv, fragment", BAD, ids=[" ".join(a) or "(none)" for a, _ in BAD])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(argv, fragment, out, tmp_path,
                                                            cache_dir, capsys):
    sig = tmp_path / "signals"
    sig.mkdir()
    files = _bad_files(sig)
    argv = [a.format(out=out, f={k: str(v) for k, v in files.items()}) for a in argv]
    if argv and "-o" not in argv:
        argv += ["-o", str(out / ("r.json" if argv[0] == "rqa" else "s.csv"))]
    simulates = argv and "--signal" not in argv and "--n-samples" not in argv
    if simulates:               # small sims, so that a missed check would not cost much either
        argv[1:1] = SMALL
    before = sorted(os.listdir(sig))
    assert main(argv) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1, cap.err
    assert lines[0].startswith("bearing-app") and "error:" in lines[0]
    assert fragment in lines[0], lines[0]
    assert list(out.iterdir()) == []                  # no output, no stray temporary file
    assert sorted(os.listdir(sig)) == before
    assert not list(cache_dir.rglob("*.npz"))         # nothing was computed


# ----------------------------------------------------------------------------------------------
# The installed script, in a real subprocess
# ----------------------------------------------------------------------------------------------


def _run(args, env_dir):
    env = {**os.environ, "BEARING_APP_CACHE_DIR": str(env_dir)}
    proc = subprocess.run([str(SCRIPT), *args], capture_output=True, env=env, timeout=120)
    # decoded by hand: text=True would turn the progress bar's \r into \n
    proc.stdout, proc.stderr = proc.stdout.decode(), proc.stderr.decode()
    return proc


def test_script_sweep_with_progress_bar_without_a_tty(out, cache_dir):
    path = out / "s.json"
    proc = _run(["sweep", "--ric", "5,25", *SMALL, "--m", "3", "--tau", "4", "-o", str(path)],
                cache_dir)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == ""
    assert "\r" in proc.stderr and "[" + "#" * 30 + "] 4/4" in proc.stderr
    doc = json.loads(path.read_text())
    ref = sweep([5.0, 25.0], sim=SIM, rqa=RQASettings(m=3, tau=4), cache=None)
    assert [r["law"] for r in doc["rows"]] == list(ref.columns["law"])
    for i, row in enumerate(doc["rows"]):
        for k in MEASURES:
            assert _same(row[k], ref.columns[k][i]), k


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600)])
def test_script_output_file_has_the_mode_the_umask_gives(out, cache_dir, umask, mode):
    """Written through a temporary file and a rename, yet with the mode any new file of the
    user gets."""
    path = out / "out.csv"
    env = {**os.environ, "BEARING_APP_CACHE_DIR": str(cache_dir)}
    proc = subprocess.run([str(SCRIPT), "simulate", *SMALL, "-o", str(path)], env=env,
                          capture_output=True, timeout=120, preexec_fn=lambda: os.umask(umask))
    assert proc.returncode == 0, proc.stderr
    assert stat.S_IMODE(path.stat().st_mode) == mode


def test_script_bad_input_and_help(out, cache_dir):
    proc = _run(["rqa", "--signal", str(out / "missing.npy"), "-o", str(out / "r.json")],
                cache_dir)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "cannot read" in proc.stderr
    assert list(out.iterdir()) == []
    proc = _run(["rqa", "--help"], cache_dir)
    assert proc.returncode == 0 and "--signal FILE" in proc.stdout


# ----------------------------------------------------------------------------------------------
# sweep --windows --surrogates
# ----------------------------------------------------------------------------------------------


def test_sweep_windows_and_surrogates_equal_the_api_and_write_every_table(out, capsys):
    path = out / "w.csv"
    assert main(["sweep", "--ric", "5,30", "--laws", "stepped", *SMALL, "--m", "3", "--tau", "4",
                 "--windows", "3", "--surrogates", "2", "--seed", "4", "-o", str(path)]) == 0
    err = capsys.readouterr().err
    assert "2/2" in err and "3 windows each" in err and "η² (share that is clearance, 90 % interval), stepped" in err
    ref = sweep([5.0, 30.0], "stepped", sim=SIM, rqa=RQASettings(m=3, tau=4), windows=3,
                surrogates=2, seed=4, cache=None)
    assert sorted(p.name for p in out.iterdir()) == ["w.csv", "w.summary.csv",
                                                      "w.surrogates.csv", "w.windows.csv"]
    win = pd.read_csv(out / "w.windows.csv", comment="#")
    assert len(win) == 6 and list(win.window) == [0, 1, 2, 0, 1, 2]
    np.testing.assert_allclose(win.DET, ref.windows["DET"], rtol=1e-11)
    summ = pd.read_csv(out / "w.summary.csv", comment="#")
    np.testing.assert_allclose(summ.LAM_q90, ref.summary()["LAM_q90"], rtol=1e-11)
    sur = pd.read_csv(out / "w.surrogates.csv", comment="#")
    np.testing.assert_allclose(sur.DET, ref.surrogates["DET"], rtol=1e-11)
    meta = json.loads((out / "w.windows.csv").read_text().splitlines()[1][2:])
    assert (meta["windows"], meta["surrogates"], meta["seed"]) == (3, 2, 4)


@pytest.mark.parametrize("argv, fragment", [
    (["--windows", "0"], "--windows = 0 is outside the allowed range [1, 10000]"),
    (["--windows", "1.5"], "'1.5' is not an integer; allowed range [1, 10000]"),
    (["--windows", "4000"], "--windows = 4000 is outside the allowed range [1, 3333] (with "
                            "--n-samples 300)"),
    (["--surrogates", "-1"], "--surrogates = -1 is outside the allowed range [0, 10000]"),
    (["--seed", "x"], "'x' is not an integer; allowed range [0, 9.22337e+18]"),
])
def test_bad_windows_and_surrogates_exit_2_and_write_nothing(argv, fragment, out, capsys):
    assert main(["sweep", "--ric", "5", *SMALL, *argv, "-o", str(out / "x.csv")]) == 2
    assert fragment in capsys.readouterr().err
    assert not any(out.iterdir())
