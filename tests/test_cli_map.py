"""``bearing-app map`` and ``bearing-app bifurcation``: the files hold what the API computes,
bad input exits 2 naming the option and writes nothing."""

import json

import numpy as np
import pandas as pd
import pytest

import bearing_app as ba
from bearing_app.cli import main
from bearing_app.dynamics.units import to_model
from bearing_app.study.presets import DEFAULT

SMALL = ["--n-samples", "300", "--t-transient", "50", "--dt", "0.1"]
SIM = ba.SimConfig(n_samples=300, t_transient=50.0, dt=0.1)


@pytest.fixture(autouse=True)
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("BEARING_APP_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("COLUMNS", "250")


def test_map_csv_is_the_api_map(tmp_path, capsys):
    out = tmp_path / "map.csv"
    assert main(["map", "--ric-um", "5:45:20", "--speed-rpm", "4000,8000", "--laws", "stepped",
                 "--revolutions", "8", *SMALL, "-o", str(out)]) == 0
    assert "map: 6 points" in capsys.readouterr().err
    df = pd.read_csv(out, comment="#")
    ref = ba.regime_map([5.0, 25.0, 45.0], speed_rpm=[4000.0, 8000.0], laws=("stepped",),
                        base=to_model(DEFAULT.operating), sim=SIM, rqa=DEFAULT.rqa,
                        n_revolutions=8, cache=None)
    np.testing.assert_allclose(df["DET"].to_numpy(), ref.get("stepped", "DET").ravel(),
                               rtol=1e-11)
    assert df["n_distinct"].tolist() == ref.get("stepped", "n_distinct").ravel().tolist()


def test_map_over_load_as_json(tmp_path):
    out = tmp_path / "map.json"
    assert main(["map", "--ric-um", "10,40", "--load-n", "100:200:100", "--speed-rpm", "6000",
                 "--laws", "constant", "--revolutions", "4", *SMALL, "--quiet",
                 "-o", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["axis"] == "load_n" and doc["load_n"] == [100.0, 200.0]
    assert doc["meta"]["base"]["omega"] == pytest.approx(ba.dynamics.units.rpm_to_omega(6000))


def test_map_over_windows_carries_the_spread(tmp_path):
    out = tmp_path / "map.csv"
    assert main(["map", "--ric-um", "10,40", "--speed-rpm", "4000,8000", "--laws", "stepped",
                 "--revolutions", "4", "--windows", "2", *SMALL, "--quiet", "-o", str(out)]) == 0
    df = pd.read_csv(out, comment="#")
    ref = ba.regime_map([10.0, 40.0], speed_rpm=[4000.0, 8000.0], laws=("stepped",),
                        base=to_model(DEFAULT.operating), sim=SIM, rqa=DEFAULT.rqa,
                        n_revolutions=4, windows=2, cache=None)
    np.testing.assert_allclose(df["DET_std"].to_numpy(), ref.std("stepped", "DET").ravel(),
                               rtol=1e-11)


def test_bifurcation_csv(tmp_path, capsys):
    out = tmp_path / "bif.csv"
    assert main(["bifurcation", "--ric-um", "5:45:20", "--revolutions", "6", *SMALL,
                 "-o", str(out)]) == 0
    assert "bifurcation: 3 clearances × 6 revolutions" in capsys.readouterr().err
    df = pd.read_csv(out, comment="#")
    assert len(df) == 18 and set(df["ric_um"]) == {5.0, 25.0, 45.0}


@pytest.mark.parametrize("argv, option", [
    (["--ric-um", "5:45:20", "--speed-rpm", "4000:5000:1000", "--load-n", "1:3:1"],
     "--speed-rpm and --load-n"),
    (["--ric-um", "5:45:20"], "--speed-rpm and --load-n"),
    (["--ric-um", "5:45:20", "--speed-rpm", "9000:4000:1000"], "--speed-rpm"),
    (["--ric-um", "5:45:20", "--speed-rpm", "5000,4000"], "--speed-rpm"),
    (["--ric-um", "5:45:20", "--speed-rpm", "4000:1e7:1e6"], "--speed-rpm"),
    (["--ric-um", "5:500:100", "--speed-rpm", "4000,5000"], "--ric-um"),
    (["--ric-um", "", "--speed-rpm", "4000,5000"], "--ric-um"),
    (["--ric-um", "5,6", "--load-n", "-1e9,0"], "--load-n"),
    (["--ric-um", "5,6", "--speed-rpm", "4000,5000", "--revolutions", "0"], "--revolutions"),
    (["--ric-um", "5,6", "--speed-rpm", "4000,5000", "--tol-um", "0"], "--tol-um"),
    (["--ric-um", "5,6", "--speed-rpm", "4000,5000", "--scheduler", "tcp://127.0.0.1:9",
      "--timeout", "2"], "--scheduler"),
    (["--ric-um", "5,6", "--speed-rpm", "4000,5000", "--scheduler", "tcp://x:1",
      "--workers", "2"], "--scheduler and --workers"),
    (["--ric-um", "5,6", "--speed-rpm", "4000,5000", "--load-x-n", "100"], "--load-x-n"),
    (["--ric-um", "5,6", "--speed-rpm", "4000,5000", "--windows", "0"], "--windows"),
    (["--ric-um", "5,6", "--speed-rpm", "4000,5000", "--windows", "100000"], "--windows"),
])
def test_map_bad_input_exits_2_naming_the_option(argv, option, tmp_path, capsys):
    out = tmp_path / "map.csv"
    assert main(["map", *argv, "-o", str(out)]) == 2
    assert option in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("argv, option", [
    (["--ric-um", "5:1:1"], "--ric-um"), (["--ric-um", "5,6", "--revolutions", "0"],
                                          "--revolutions"),
    (["--ric-um", "5,6", "--speed-rpm", "0"], "--speed-rpm"),
    (["--ric-um", "5,6", "--law", "table"], "--law")])
def test_bifurcation_bad_input_exits_2(argv, option, tmp_path, capsys):
    out = tmp_path / "b.csv"
    assert main(["bifurcation", *argv, "-o", str(out)]) == 2
    assert option in capsys.readouterr().err
    assert not out.exists()
