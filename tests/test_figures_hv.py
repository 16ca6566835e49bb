"""The HoloViews figures hold the results' numbers, compose with + and *, and render to Bokeh."""

import holoviews as hv
import numpy as np
import pytest

import bearing_app as ba
from bearing_app.figures import hv as bhv

SIM = ba.SimConfig(t_transient=50.0, n_samples=400)
RQA = ba.RQASettings(m=3, tau=2)


@pytest.fixture(scope="module")
def results():
    tr = ba.simulate(ba.ModelParams(), SIM)
    sw = ba.sweep([5.0, 20.0, 42.0], ("constant", "stepped"), sim=SIM, rqa=RQA, cache=None,
                  workers=1)
    m = ba.regime_map([5.0, 20.0, 42.0], speed_rpm=[4000.0, 8000.0], laws=("stepped",), sim=SIM,
                      rqa=RQA, n_revolutions=4, cache=None)
    bif = ba.bifurcation([5.0, 42.0], sim=SIM, n_revolutions=6, cache=None)
    rm = ba.recurrence_matrix(np.asarray(tr.ax), 3, 2, ba.FixedRecurrenceRate(0.05))
    return tr, sw, m, bif, rm


def test_elements_hold_the_numbers(results):
    tr, sw, m, bif, rm = results
    curve = bhv.trajectory(tr)
    np.testing.assert_array_equal(curve.dimension_values(1), tr.physical()["ax_m_s2"])
    sweep = bhv.sweep_curves(sw, "DET")
    curves = [e for e in sweep if isinstance(e, hv.Curve)]
    spans = [e for e in sweep if isinstance(e, hv.VSpan)]
    assert len(curves) == 2 and len(spans) == 4
    np.testing.assert_array_equal(curves[1].dimension_values(1), sw.curve("stepped", "DET")[1])
    mesh, limit, mark = bhv.regime_map(m, "rms_m_s2", mark=(20.0, 8000.0))
    assert isinstance(mesh, hv.QuadMesh) and limit.data == ba.Bearing().limiting_speed_rpm
    np.testing.assert_array_equal(mesh.dimension_values(2, flat=False),
                                  m.get("stepped", "rms_m_s2"))
    pts, line = bhv.bifurcation(bif, ric_um=5.0)
    assert len(pts) == bif.x_um.size and line.data == 5.0
    np.testing.assert_array_equal(np.sort(pts.dimension_values(1)), np.sort(bif.x_um.ravel()))


def test_recurrence_plot_is_rasterized_above_max_px(results):
    rm = results[4]
    full = bhv.recurrence_plot(rm, max_px=1000)
    assert full.dimension_values(2, flat=False).shape == (rm.n, rm.n)
    np.testing.assert_array_equal(full.dimension_values(2, flat=False)[::-1].T,
                                  np.asarray(rm.matrix, dtype=float))
    small = bhv.recurrence_plot(rm, max_px=100)
    d = small.dimension_values(2, flat=False)
    assert d.shape[0] <= 100 and 0 <= d.min() and d.max() <= 1
    # the picture keeps the recurrence rate of the full plot
    assert np.mean(d) == pytest.approx(np.mean(rm.matrix), rel=0.05)


def test_compose_and_render_to_bokeh(results):
    hv.extension("bokeh", logo=False)   # what a notebook does first (hv.opts needs it)
    tr, sw, m, bif, _ = results
    layout = (bhv.trajectory(tr) + bhv.sweep_curves(sw, "L") * hv.VLine(20.0)
              + bhv.regime_map(m, "contact_loss") + bhv.bifurcation(bif)).cols(2)
    assert isinstance(layout, hv.Layout) and len(layout) == 4
    fig = hv.render(layout.opts(hv.opts.Curve(width=300)), backend="bokeh")
    assert type(fig).__module__.startswith("bokeh")


def test_bad_coordinate():
    with pytest.raises(ValueError, match="coordinate"):
        bhv.bifurcation(None, coordinate="z")
