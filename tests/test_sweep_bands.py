"""The app's sweep as distributions over windows: the one-window curves first, then the
median lines with their 10–90 % bands, the surrogates' band and the η² table, all in place."""

import numpy as np
import pytest

from bearing_app.ui import background
from bearing_app.ui import captions as cap
from bearing_app.ui._page import Page
from bearing_app.ui.sweep_view import SweepView

from app_state_helpers import GRID, _private_cache, small_state  # noqa: F401 (a fixture)


@pytest.fixture
def sweeps(monkeypatch):
    started = []
    real = background.sweep

    def spy(**kw):
        started.append((kw.get("windows", 1), kw.get("surrogates", 0)))
        return real(**kw)
    monkeypatch.setattr(background, "sweep", spy)
    return started


def test_one_window_curves_come_first_then_the_bands_in_the_same_figures(sweeps):
    s = small_state(auto_sweep=True)
    assert s.wait_for_sweep(120)
    view = SweepView(s, Page())
    figures, sources = list(view.grid.figures), [src for _, src in view.grid._sources]
    assert "undefined with one window" in cap.eta2_table(s.sweep_result)
    published = []
    s.param.watch(lambda e: published.append((e.new.n_windows, s.sweep_bands_pending)),
                  "sweep_result")
    s.param.update(windows=4, surrogates="19")
    assert s.wait_for_sweep(300)
    # the one-window sweep (cached) first, while the bands compute, then the K-window sweep
    assert sweeps[-2:] == [(1, 0), (4, 19)]
    assert published == [(1, True), (4, False)]
    assert view.grid.figures == figures and [src for _, src in view.grid._sources] == sources
    res = s.sweep_result
    measure, src = view.grid._sources[0]
    summ = res.summary()
    law = res.laws[1]
    sel = summ["law"] == law
    np.testing.assert_array_equal(src.data["ric"], GRID)
    np.testing.assert_array_equal(src.data[law], summ[f"{measure}_q50"][sel])
    np.testing.assert_array_equal(src.data[law + "::lo"], summ[f"{measure}_q10"][sel])
    np.testing.assert_array_equal(src.data[law + "::hi"], summ[f"{measure}_q90"][sel])
    np.testing.assert_array_equal(src.data[law + "::slo"], summ[f"{measure}_surr_q05"][sel])
    assert all(np.asarray(src.data[law + "::lo"]) <= np.asarray(src.data[law + "::hi"]))
    assert all(item.visible for item, _ in view.grid._band_items)
    html = cap.eta2_table(res)
    assert "4 windows per point, 19 surrogates" in html and html.count("<tr>") == 1 + 13
    e = res.explained(measure, law)
    assert f"{e.eta2:.2f}" in html
    s.close()


def test_a_new_law_renames_the_band_columns_too():
    s = small_state(auto_sweep=True, windows=3)
    assert s.wait_for_sweep(300)
    view = SweepView(s, Page())
    deferred = []
    s.dispatch = deferred.append
    s.variable_law = "linear"
    data = view.grid._sources[0][1].data
    assert "linear::lo" in data and "stepped::lo" not in data
    fields = {(r.glyph.y1, r.glyph.y2) for r in view.grid.figures[0].renderers
              if getattr(r, "name", "") == "band:win"}
    assert fields == {("constant::lo", "constant::hi"), ("linear::lo", "linear::hi")}
    labels = [i.label.value for i in view.grid.figures[0].legend[0].items]
    assert "linear 10–90 % of windows" in labels and not any("stepped" in x for x in labels)
    s.close()


def test_bad_windows_are_an_in_page_message_and_a_slider_move_keeps_the_point_only():
    from bearing_app.ui import inputs

    s = small_state(auto_sweep=False)
    good = inputs.apply(s, {"windows": 40})
    assert "windows" not in good and "40" in s.input_error and s.windows == 1
    point = s.point
    s.windows = 2                       # a band input leaves the current point alone
    assert s.point is point
