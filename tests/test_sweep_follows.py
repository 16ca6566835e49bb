"""The app's curves follow every sweep input: debounced restarts, stale marking, no
superseded result shown, and the last of a burst of point updates is the one published."""

import threading
import time

import numpy as np
import pytest

from bearing_app.ui import background

from app_state_helpers import _private_cache, small_state  # noqa: F401 (a fixture)


@pytest.fixture
def sweeps(monkeypatch):
    """Every sweep the runner starts: its settings (tau, m, ...) and its cancel event."""
    started = []
    real = background.sweep

    def spy(**kw):
        started.append(kw)
        return real(**kw)
    monkeypatch.setattr(background, "sweep", spy)
    return started


@pytest.mark.parametrize("name,value", [("tau", 4), ("m", 4), ("rr", 0.08), ("metric", "max"),
                                        ("convention", "pyunicorn"), ("variable_law", "linear"),
                                        ("c_constant", 0.02), ("speed_rpm", 6000.0),
                                        ("load_n", 150.0), ("dt", 0.15), ("n_rp", 250),
                                        ("t_transient", 300.0), ("theiler", 2)])
def test_every_sweep_input_restarts_the_sweep_and_the_result_carries_it(name, value):
    s = small_state(auto_sweep=True)
    assert s.wait_for_sweep(120)
    first = s.sweep_result
    setattr(s, name, value)
    assert s.sweep_stale and s.pending_changes()[name][1] == value
    assert s.wait_for_sweep(120)
    assert s.sweep_result is not first and not s.sweep_stale and not s.sweep_running
    assert s.sweep_settings[name] == value and s.pending_changes() == {}
    assert s.sweep_result.meta != first.meta     # the download carries the new inputs


def test_a_burst_of_changes_starts_one_sweep(sweeps):
    s = small_state(auto_sweep=True)
    assert s.wait_for_sweep(120) and len(sweeps) == 1
    for tau in (2, 3, 4, 5, 6, 7):          # a slider drag: six values within 0.1 s
        s.tau = tau
        time.sleep(0.015)
    assert s.wait_for_sweep(120)
    assert len(sweeps) == 2 and sweeps[-1]["rqa"].tau == 7
    assert s.sweep_result.meta["rqa"]["tau"] == 7


def test_a_change_cancels_the_running_sweep_at_once(sweeps):
    s = small_state(auto_sweep=False, ecc_um=2.37)   # cold: the sweep takes a while
    s.auto_sweep = True
    s.start_sweep()
    while not sweeps:
        time.sleep(0.005)
    s.tau = 4
    assert sweeps[0]["cancel"].is_set()      # before the debounce delay has passed
    assert s.wait_for_sweep(120)
    assert s.sweep_result.meta["rqa"]["tau"] == 4


def test_a_superseded_result_is_never_published():
    """A sweep that finishes after newer inputs were asked for is dropped."""
    s = small_state(auto_sweep=False)
    runner = s._runner
    s.start_sweep()
    assert s.wait_for_sweep(120)
    shown = s.sweep_result
    gen = runner._generation
    runner.request()                          # newer inputs: gen is no longer current
    s.sweep_finished(gen, object(), {"tau": 99})
    assert s.sweep_result is shown
    assert s.wait_for_sweep(120)


def test_a_bad_input_shows_a_sweep_error_and_keeps_the_curves_stale():
    s = small_state(auto_sweep=True)
    assert s.wait_for_sweep(120)
    s.param.update(variable_law="table", table="1:0.1, x")
    assert s.wait_for_sweep(120)
    assert "item 2" in s.sweep_error.lower() and s.sweep_stale
    assert not s.sweep_running


def test_the_last_of_concurrent_point_requests_is_published_with_its_own_ric():
    """Requests from several threads (panel serve --num-threads): whatever the order they
    finish in, the result shown is that of the last request and carries its RIC."""
    s = small_state(auto_sweep=False)
    published = []
    s.param.watch(lambda e: published.append(e.new), "marker_ric")
    values = [10.0 + 0.5 * k for k in range(8)]

    def move(v):
        s.ric_um = v
    threads = [threading.Thread(target=move, args=(v,)) for v in values]
    for t in threads:
        t.start()
        time.sleep(0.002)
    for t in threads:
        t.join()
    assert s.marker_ric == s.ric_um
    ref = small_state(auto_sweep=False, ric_um=s.ric_um)
    np.testing.assert_array_equal(s.trajectory.ax, ref.trajectory.ax)
    assert s.point["DET"] == ref.point["DET"]


def test_close_stops_the_debounced_start(sweeps):
    s = small_state(auto_sweep=True)
    assert s.wait_for_sweep(120)
    s.tau = 4
    s.close()
    time.sleep(s.SWEEP_DEBOUNCE_S + 0.3)
    assert len(sweeps) == 1 and s.sweep_result.meta["rqa"]["tau"] == 5


def test_a_new_law_renames_the_grid_in_place_and_dims_it_before_its_sweep_reports():
    """A new variable law renames the figures' lines at once, before the debounced sweep
    starts: the same figures (no rebuild: seconds in the browser), dimmed meanwhile, the new
    law a gap until its sweep arrives."""
    from bearing_app.ui._page import Page
    from bearing_app.ui.sweep_view import SweepView

    s = small_state(auto_sweep=True)
    assert s.wait_for_sweep(120)
    view = SweepView(s, Page())
    assert {r.glyph.line_alpha for r in view.grid._lines} == {1.0}
    figures = list(view.grid.figures)
    deferred = []                                 # served: reports arrive on a later tick
    s.dispatch = deferred.append
    s.variable_law = "linear"
    assert not s.sweep_stale and deferred         # the report of the change is still queued
    assert view.grid.laws[1] == "linear" and view.grid.figures == figures
    assert {r.glyph.line_alpha for r in view.grid._lines} == {0.25}
    data = view.grid._sources[0][1].data
    assert np.isnan(data["linear"]).all() and not np.isnan(data["constant"]).any()
    s.close()
