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
    ({"windows": 2}, "windows = 2"), ({"ric_um": [500.0]}, "ric_um = 500"),
    ({"laws": ()}, "laws"), ({"n_revolutions": 0}, "n_revolutions"),
    ({"executor": object()}, "executor")])
def test_bad_input(kw, match):
    args = dict(ric_um=[5.0], speed_rpm=[4000.0], sim=SIM, rqa=RQA, cache=None, n_revolutions=4)
    with pytest.raises(ValueError, match=match):
        ba.regime_map(**{**args, **kw})
