"""The bifurcation diagram: each RIC's section is poincare_section's at the sweep's point, the
sections are cached and shared, bad input is refused by name."""

import numpy as np
import pytest

import bearing_app as ba
from bearing_app.study.cache import ResultCache
from bearing_app.study.sweep import point_params
from bearing_app.dynamics.damping import as_law

SIM = ba.SimConfig(t_transient=100.0)


def test_sections_are_those_of_the_sweep_points():
    res = ba.bifurcation([5.0, 30.0], "stepped", sim=SIM, n_revolutions=20, cache=None)
    for i, r in enumerate(res.ric_um):
        p = point_params(ba.ModelParams(), r, as_law("stepped"), ba.Bearing())
        sec = ba.poincare_section(p, SIM, 20)
        np.testing.assert_array_equal(res.x_um[i], np.asarray(sec.x) * 20.0)
        np.testing.assert_array_equal(res.y_um[i], np.asarray(sec.y) * 20.0)
    assert res.x_um.shape == (2, 20) and res.success.all()
    assert len(res.to_pandas()) == 40
    assert res.to_csv().startswith("# bearing_app")


def test_free_shaft_is_period_one_and_ball_passage_is_not():
    """No load and RIC = 100 µm: no contact, period-1. At the default point (contact at 5 µm)
    the ball passage's incommensurate frequency makes the section a curve (docs/model.md §8)."""
    free = ba.bifurcation([100.0], "constant", base=ba.ModelParams(fx=0.0), n_revolutions=30,
                          cache=None)
    assert free.regime.tolist() == ["period-1"] and free.n_distinct[0] == 1
    touching = ba.bifurcation([5.0], "stepped", n_revolutions=30, cache=None)
    assert touching.regime[0] == "quasi-periodic or chaotic"
    assert touching.n_distinct[0] > 16


def test_sections_are_cached_and_thread_runs_equal_serial_ones(tmp_path):
    store = ResultCache(tmp_path)
    a = ba.bifurcation([5.0, 10.0, 30.0], sim=SIM, n_revolutions=10, cache=store)
    assert store.stats["writes"] == 3
    b = ba.bifurcation([5.0, 10.0], sim=SIM, n_revolutions=10, cache=store)
    assert store.stats["writes"] == 3 and store.stats["memory_hits"] >= 2
    np.testing.assert_array_equal(a.x_um[:2], b.x_um)
    import concurrent.futures as cf
    with cf.ThreadPoolExecutor(1) as pool:
        c = ba.bifurcation([5.0, 10.0, 30.0], sim=SIM, n_revolutions=10, cache=None,
                           executor=pool)
    np.testing.assert_array_equal(a.x_um, c.x_um)


@pytest.mark.parametrize("kw, match", [
    ({"ric_um": []}, "ric_um"), ({"ric_um": [3.0, 2.0]}, "increasing"),
    ({"ric_um": [500.0]}, "outside"), ({"n_revolutions": 0}, "n_revolutions"),
    ({"tol_um": 0.0}, "tol_um"), ({"base": ba.ModelParams(omega=0.0)}, "omega"),
    ({"law": "nonsense"}, "law"), ({"executor": "local"}, "executor")])
def test_bad_input(kw, match):
    args = {"ric_um": [5.0], "n_revolutions": 5, "sim": SIM, "cache": None, **kw}
    with pytest.raises(ValueError, match=match):
        ba.bifurcation(**args)
