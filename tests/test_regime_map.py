"""Regime maps: each cell is analyse_point's and the section's at that point, a sweep lying on
the map shares its points, exports are complete, bad input is refused by name."""

import json
import math

import numpy as np
import pytest

import bearing_app as ba
from bearing_app.dynamics.damping import as_law
from bearing_app.dynamics.units import omega_to_rpm
from bearing_app.study.bifurcation import distinct_points, section_task
from bearing_app.study.cache import ResultCache
from bearing_app.study.point import analyse_point
from bearing_app.study.regime_map import QUANTITIES
from bearing_app.study.sweep import point_params

SIM = ba.SimConfig(t_transient=50.0, n_samples=400)
RQA = ba.RQASettings(m=3, tau=2)
RIC = [5.0, 20.0, 42.0]
SPEEDS = [4000.0, 8000.0]


def small_map(**kw):
    args = dict(speed_rpm=SPEEDS, laws=("constant", "stepped"), sim=SIM, rqa=RQA, cache=None,
                n_revolutions=8)
    return ba.regime_map(RIC, **{**args, **kw})


def test_cells_are_the_points_and_sections():
    m = small_map()
    assert m.laws == ("constant", "stepped") and m.axis == "speed_rpm"
    assert m.get("stepped", "DET").shape == (2, 3)
    b = ba.Bearing()
    for law in ("constant", "stepped"):
        for i, rpm in enumerate(SPEEDS):
            for j, r in enumerate(RIC):
                p = point_params(ba.ModelParams(), r, as_law(law), b)
                p = p.replace(omega=rpm / omega_to_rpm(1.0))
                ref = analyse_point(p, SIM, RQA, cache=None)
                for k in ba.MEASURES:
                    assert m.get(law, k)[i, j] == ref.measures[k] or (
                        math.isnan(ref.measures[k]) and math.isnan(m.get(law, k)[i, j]))
                for k in ("rms_m_s2", "peak_m_s2", "contact_loss"):
                    assert m.get(law, k)[i, j] == ref.stats[k]
                sec = section_task((p.to_dict(), SIM.to_dict(), 8))
                assert m.get(law, "n_distinct")[i, j] == distinct_points(sec, 20.0, 0.02)


def test_exports_are_long_and_complete(tmp_path):
    m = small_map(laws=("stepped",))
    df = m.to_pandas()
    assert len(df) == 6 and set(QUANTITIES) <= set(df.columns)
    assert list(df["speed_rpm"]) == [4000.0] * 3 + [8000.0] * 3
    text = m.to_csv(tmp_path / "m.csv")
    assert text.startswith("# bearing_app") and (tmp_path / "m.csv").read_text() == text
    doc = json.loads(m.to_json())
    assert doc["meta"]["speed_rpm"] == SPEEDS and len(doc["values"]["stepped"]["DET"]) == 2


def test_a_sweep_on_the_map_shares_its_points(tmp_path):
    """A load map's row at the base's own load is the sweep at the base point, from the cache."""
    store = ResultCache(tmp_path)
    base = ba.ModelParams()
    sw = ba.sweep(RIC, ("stepped",), base=base, sim=SIM, rqa=RQA, cache=store, workers=1)
    f0 = ba.scales().f0
    hits = store.stats["memory_hits"]
    m = ba.regime_map(RIC, load_n=[base.fx * f0, 2 * base.fx * f0], laws=("stepped",),
                      base=base, sim=SIM, rqa=RQA, cache=store, n_revolutions=4)
    assert store.stats["memory_hits"] - hits >= len(RIC)
    np.testing.assert_array_equal(m.get("stepped", "DET")[0], sw.curve("stepped", "DET")[1])


def test_cut_short_map_keeps_its_finished_points(tmp_path):
    store = ResultCache(tmp_path)
    calls = []

    def progress(done, total):
        calls.append(done)
        if done < total:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        small_map(laws=("stepped",), cache=store, progress=progress, executor=_serial())
    written = store.stats["writes"]
    assert 0 < written < 12
    small_map(laws=("stepped",), cache=store)
    assert store.stats["writes"] == 12   # 6 points and 6 sections in all


def _serial():
    import concurrent.futures as cf
    return cf.ThreadPoolExecutor(1)


@pytest.mark.parametrize("kw, match", [
    ({"speed_rpm": None}, "exactly one of speed_rpm and load_n"),
    ({"load_n": [100.0]}, "exactly one of speed_rpm and load_n"),
    ({"speed_rpm": []}, "speed_rpm"),
    ({"speed_rpm": [5000.0, 4000.0]}, "strictly increasing"),
    ({"speed_rpm": [0.0, 4000.0]}, "speed_rpm = 0"),
    ({"speed_rpm": [1e6]}, "speed_rpm = 1e\\+06 is outside the allowed range"),
    ({"speed_rpm": None, "load_n": [1e6]}, "load_n = 1e\\+06 is outside"),
    ({"windows": 0}, "windows = 0"),
    ({"windows": 10 ** 4}, "windows = 10000 is outside"), ({"ric_um": [500.0]}, "ric_um = 500"),
    ({"laws": ()}, "laws"), ({"n_revolutions": 0}, "n_revolutions"),
    ({"executor": object()}, "executor")])
def test_bad_input(kw, match):
    args = dict(ric_um=[5.0], speed_rpm=[4000.0], sim=SIM, rqa=RQA, cache=None, n_revolutions=4)
    with pytest.raises(ValueError, match=match):
        ba.regime_map(**{**args, **kw})


def _windows_ref(law, rpm, r, k):
    """The K windows of the point, each the RQA of its slice of one longer run."""
    from bearing_app.study.windows import analyse_windows
    p = point_params(ba.ModelParams(), r, as_law(law), ba.Bearing())
    p = p.replace(omega=rpm / omega_to_rpm(1.0))
    return analyse_windows(p, SIM, RQA, windows=k, cache=None).windows


def test_a_windowed_cell_is_the_mean_and_spread_of_its_windows():
    m = small_map(laws=("stepped",), windows=3)
    assert m.windows == 3
    for i, rpm in enumerate(SPEEDS):
        for j, r in enumerate(RIC):
            wins = _windows_ref("stepped", rpm, r, 3)
            for k in ("DET", "LAM", "ENTR"):
                vals = np.array([w.measures[k] for w in wins])
                if np.all(np.isnan(vals)):
                    assert np.isnan(m.get("stepped", k)[i, j])
                    continue
                good = vals[~np.isnan(vals)]
                assert m.get("stepped", k)[i, j] == pytest.approx(good.mean(), rel=1e-14)
                sd = m.std("stepped", k)[i, j]
                assert (np.isnan(sd) if len(good) < 2
                        else sd == pytest.approx(good.std(ddof=1), rel=1e-12))
            peaks = [w.stats["peak_m_s2"] for w in wins]
            assert m.get("stepped", "peak_m_s2")[i, j] == pytest.approx(np.mean(peaks), rel=1e-14)
            assert m.get("stepped", "success")[i, j] == all(w.success for w in wins)
    assert np.all(np.isnan(small_map(laws=("stepped",)).std("stepped", "DET")))
    with pytest.raises(ValueError, match="n_distinct.*no spread"):
        m.std("stepped", "n_distinct")


def test_windowed_exports_carry_the_spread():
    m = small_map(laws=("stepped",), windows=2)
    df = m.to_pandas()
    assert {"DET_std", "rms_m_s2_std", "eps_std"} <= set(df.columns)
    np.testing.assert_array_equal(df["DET_std"].to_numpy(),
                                  m.std("stepped", "DET").ravel())
    doc = json.loads(m.to_json())
    assert doc["meta"]["windows"] == 2 and len(doc["std"]["stepped"]["DET"]) == 2
    assert "DET_std" not in small_map(laws=("stepped",)).to_pandas().columns


def test_a_windowed_sweep_on_the_map_shares_its_windows(tmp_path):
    """With K = 2 the map's row at the base load reads the sweep's window entries, and is the
    mean of the sweep's windows table."""
    store = ResultCache(tmp_path)
    base = ba.ModelParams()
    sw = ba.sweep(RIC, ("stepped",), base=base, sim=SIM, rqa=RQA, cache=store, workers=1,
                  windows=2)
    f0 = ba.scales().f0
    hits, writes = store.stats["memory_hits"], store.stats["writes"]
    m = ba.regime_map(RIC, load_n=[base.fx * f0, 2 * base.fx * f0], laws=("stepped",),
                      base=base, sim=SIM, rqa=RQA, cache=store, n_revolutions=4, windows=2)
    assert store.stats["memory_hits"] - hits >= 2 * len(RIC)
    # written: the other row's 2 × 3 windows and the 2 × 3 sections, nothing for the base row
    assert store.stats["writes"] - writes == 2 * len(RIC) + 2 * len(RIC)
    det = sw.windows["DET"].reshape(len(RIC), 2)
    np.testing.assert_allclose(m.get("stepped", "DET")[0], np.nanmean(det, axis=1), rtol=1e-14)
