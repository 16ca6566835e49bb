"""The teaching features without a browser: the player's sequence and frames, the prefetch,
compare mode's two points and table, the lessons (and that their texts hold for the model),
projector mode, and the URL of the teaching controls."""

import math
import time

import numpy as np
import param
import pytest

from app_state_helpers import _private_cache, two_point_state  # noqa: F401 (a fixture)
from bearing_app.dynamics.params import ModelParams, SimConfig, field_specs
from bearing_app.study import cache as cache_mod
from bearing_app.ui import captions as cap
from bearing_app.ui.compare_view import compare_table_html
from bearing_app.ui.lessons import LESSONS, apply_lesson
from bearing_app.ui.player import Player, Prefetcher, next_frame
from bearing_app.ui.state import AppState
from bearing_app.dynamics.units import rpm_to_omega
from bearing_app.ui.teach_state import TeachState, compute_side, play_grid, side_inputs


# --- the player's sequence -----------------------------------------------------------------------

def _walk(ric, direction, step, n):
    out = []
    for _ in range(n):
        ric, direction = next_frame(ric, direction, step)
        out.append(ric)
    return out


def test_the_sequence_goes_up_to_50_turns_and_comes_back_to_1():
    seq = _walk(1.0, 1, 1.0, 100)
    assert seq[:49] == [float(r) for r in range(2, 51)]
    assert seq[49:98] == [float(r) for r in range(49, 0, -1)]
    assert seq[98:100] == [2.0, 3.0]


def test_a_value_off_the_grid_goes_to_the_next_grid_value_in_its_direction():
    assert next_frame(15.3, 1, 1.0) == (16.0, 1)
    assert next_frame(15.3, -1, 1.0) == (15.0, -1)
    assert next_frame(0.2, -1, 1.0) == (2.0, 1)       # below the range: turns at its start
    # a step that does not divide 49 µm ends at the last grid value below 50
    assert max(_walk(1.0, 1, 3.0, 40)) == 49.0
    assert _walk(49.5, 1, 0.5, 2) == [50.0, 49.5]


def test_playing_once_runs_down_to_1_um_and_stops(monkeypatch):
    state = two_point_state(ric_um=45.0)
    teach = TeachState(play_step_um=10.0, play_fps=12.0, play_loop=False)
    player = Player(state, teach)
    seen = []
    state.param.watch(lambda e: seen.append(e.new), "ric_um")
    teach.playing = True
    deadline = time.monotonic() + 30
    while teach.playing and time.monotonic() < deadline:
        time.sleep(0.05)
    # grid 1, 11, …, 41: from 45 up turns at once, then down to 1, one way
    assert seen == [31.0, 21.0, 11.0, 1.0] and not teach.playing
    assert state.trajectory.params.ric * state.bearing.x0_um == pytest.approx(1.0)
    assert player.frames == 4
    player.close()


def test_pause_stops_the_frames():
    state = two_point_state(ric_um=10.0)
    teach = TeachState(play_step_um=1.0, play_fps=8.0)
    player = Player(state, teach)
    teach.playing = True
    time.sleep(1.0)
    teach.playing = False
    time.sleep(0.5)                      # the frame being computed may still end
    n = player.frames
    time.sleep(0.8)
    assert n >= 2 and player.frames == n
    player.close()


def _prefetch_and_wait(player, field, value, timeout, settle):
    player._prefetch(field, value, 1)
    deadline = time.monotonic() + timeout
    while not player.prefetcher.idle() and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(settle)                   # the last job popped may still run


def test_prefetch_puts_the_next_points_in_the_cache():
    state = two_point_state(ric_um=20.0)
    teach = TeachState(play_step_um=1.0)
    player = Player(state, teach)
    _prefetch_and_wait(player, "ric_um", 21.0, timeout=30, settle=0.3)
    store = cache_mod.default_cache()
    for r in player.upcoming(21.0, 1, Player.AHEAD):       # 22 … 27 µm
        params, sim, _ = side_inputs(state, r, state.damping)
        assert store.get("trajectory", {"params": params.to_dict(), "sim": sim.to_dict()})
    # and the app's own point at one of them is that entry: the same inputs
    hits = store.stats["memory_hits"]
    state.ric_um = 23.0
    assert store.stats["memory_hits"] == hits + 1
    player.close()


# --- the player over speed ---------------------------------------------------------------------

def test_over_speed_the_grid_runs_from_500_rpm_to_the_bearings_limiting_speed_and_back():
    state = two_point_state()
    teach = TeachState(play_axis="speed", play_step_rpm=1000.0)
    assert play_grid(teach, state) == ("speed_rpm", 500.0, 8500.0, 1000.0)   # 6309: 8500 rpm
    player = Player(state, teach)
    seq = player.upcoming(state.speed_rpm, 1, 20)            # from 8061.8 rpm, going up
    down = [8500.0 - 1000.0 * k for k in range(9)]           # 8500, 7500, …, 500
    assert seq[:9] == down and seq[9:12] == [1500.0, 2500.0, 3500.0]
    assert all(500.0 <= v <= 8500.0 for v in seq)
    # another bearing rated lower: its own limiting speed is the top
    state.bearing = state.bearing.replace(limiting_speed_rpm=3000.0)
    assert play_grid(teach, state)[2] == 3000.0
    assert max(player.upcoming(500.0, 1, 10)) == 2500.0      # the last grid value below it
    # and the RIC axis is the clearance's grid whatever the speed step
    teach.play_axis = "ric"
    assert play_grid(teach, state) == ("ric_um", 1.0, 50.0, teach.play_step_um)
    player.close()


def test_playing_over_speed_once_moves_the_speed_alone_and_stops():
    state = two_point_state(ric_um=42.0)
    teach = TeachState(play_axis="speed", play_step_rpm=2000.0, play_fps=12.0,
                       play_loop=False)
    player = Player(state, teach)
    seen, rics = [], []
    state.param.watch(lambda e: seen.append(e.new), "speed_rpm")
    state.param.watch(lambda e: rics.append(e.new), "ric_um")
    teach.playing = True
    deadline = time.monotonic() + 60
    while teach.playing and time.monotonic() < deadline:
        time.sleep(0.05)
    # grid 500, 2500, …, 8500: from 8061.8 up to 8500, turns, down to 500, one way
    assert seen == [8500.0, 6500.0, 4500.0, 2500.0, 500.0] and not teach.playing
    assert rics == [] and player.frames == 5
    assert state.trajectory.params.omega == pytest.approx(rpm_to_omega(500.0), rel=1e-12)
    assert state.operating_point().speed_rpm == 500.0
    player.close()


def test_prefetch_over_speed_puts_the_next_speeds_in_the_cache():
    state = two_point_state(ric_um=20.0, speed_rpm=2500.0)
    teach = TeachState(play_axis="speed", play_step_rpm=500.0)
    player = Player(state, teach)
    _prefetch_and_wait(player, "speed_rpm", 3000.0, timeout=60, settle=0.5)
    store = cache_mod.default_cache()
    ahead = player.upcoming(3000.0, 1, Player.AHEAD)
    assert ahead == [3500.0, 4000.0, 4500.0, 5000.0, 5500.0, 6000.0]
    for v in ahead:
        params, sim, _ = side_inputs(state, 20.0, state.damping, speed_rpm=v)
        assert params.omega == pytest.approx(rpm_to_omega(v), rel=1e-12)
        assert store.get("trajectory", {"params": params.to_dict(), "sim": sim.to_dict()})
    hits = store.stats["memory_hits"]
    state.speed_rpm = 4500.0             # the app's own point there is that entry
    assert store.stats["memory_hits"] == hits + 1
    player.close()


def test_a_new_request_replaces_the_queue_and_cancel_empties_it():
    pf = Prefetcher()
    pf._thread = object()                # no worker: the queue alone is under test
    pf.want([1, 2, 3])
    pf.want([4])
    assert pf._queue == [4]
    pf.cancel()
    assert pf.idle()


# --- compare ----------------------------------------------------------------------------------------

def test_a_side_is_the_apps_own_point_at_that_clearance_and_law():
    state = two_point_state(ric_um=15.0, damping="constant")
    side = compute_side(state, 15.0, "constant")
    assert side["error"] == ""
    assert np.array_equal(np.asarray(side["trajectory"].ax), np.asarray(state.trajectory.ax))
    for k in ("DET", "L", "LAM", "TT", "ENTR"):
        assert side["point"][k] == state.point[k]
    other = compute_side(state, 15.0, "variable")
    assert other["trajectory"].params.c != side["trajectory"].params.c


def test_a_side_out_of_range_is_said_not_raised():
    state = two_point_state()
    assert "ric" in compute_side(state, 500.0, "variable")["error"]


def test_the_compare_table_has_a_b_and_their_difference():
    a = {k: 1.0 for k in cap.MEASURE_INFO}
    b = {**a, "DET": 0.75, "L": math.nan}
    html = compare_table_html(a, b)
    assert html.count("<tr>") == 4 and ">B − A<" in html
    assert "<td style='padding:0 6px;text-align:center'>-0.25</td>" in html
    assert "<th title=" not in html       # the single point's table is found by that marker


def test_compare_mode_computes_only_while_on():
    from bearing_app.ui.app import BearingApp

    app = BearingApp(two_point_state(), sync_url=False)
    view = app.teach.compare
    app.state.tau = 4
    time.sleep(0.3)
    assert view.published == 0 and not view.sides
    app.teach.teach.compare = True
    _wait(lambda: view.published >= 1)
    a, b = view.sides["A"], view.sides["B"]
    assert a.trace.fig.x_range is b.trace.fig.x_range and a.rp.fig.y_range is b.rp.fig.y_range
    assert a.phase.fig.y_range is b.phase.fig.y_range
    bars = [r for side in (a, b) for r in side.rp.fig.right if hasattr(r, "color_mapper")]
    assert len(bars) == 2 and bars[0].color_mapper is bars[1].color_mapper
    assert "42 µm" in b.caption.text and "15 µm" in a.caption.text
    n = view.published
    app.state.ric_um = 5.0                 # the slider moves only the single point
    time.sleep(0.3)
    assert view.published == n
    app.close()


def test_unlinked_b_keeps_its_settings_while_a_follows_the_controls():
    """Unlinked, B keeps the app's settings of that moment: a changed τ recomputes A only,
    the section names what differs, and B follows again once linked."""
    from bearing_app.ui.app import BearingApp

    app = BearingApp(two_point_state(), sync_url=False)
    view = app.teach.compare
    app.teach.teach.compare = True
    _wait(lambda: view.published >= 1)
    assert "every setting but each side's RIC and damping is shared" in view.links.text
    tau0 = app.state.tau
    view.unlink.value = True
    assert app.teach.teach.b_settings is not None
    b_before, n = view._shown["B"], view.published
    app.state.tau = tau0 + 3
    _wait(lambda: view.published > n and view._shown["A"][0][2].tau == tau0 + 3)
    assert view._shown["B"] is b_before and view._shown["B"][0][2].tau == tau0
    assert view._shown["B"][1]["point"].settings.tau == tau0
    assert f"τ [samples]: {tau0 + 3} → {tau0}" in view.links.text   # A → B
    assert "B is unlinked" in view.links.text
    n = view.published
    view.unlink.value = False              # linked again: B takes the app's settings
    _wait(lambda: view.published > n)
    assert view._shown["B"][0][2].tau == tau0 + 3 and app.teach.teach.b_settings is None
    assert "is shared" in view.links.text
    app.close()


def test_compare_mode_is_built_ahead_hidden_once_the_page_is_still():
    from bearing_app.ui.app import BearingApp

    from bearing_app.ui._page import Page

    app = BearingApp(two_point_state(), sync_url=False)
    view = app.teach.compare
    long_ago = time.monotonic() - view.IDLE_S - 1.0
    view._idle = (None, view._activity(), long_ago)
    app.state.ric_um = 5.0                 # a new point: the page is not still
    view._idle_tick()
    assert not view.sides and view._idle[2] > long_ago
    # a class on the server: no page builds it ahead (each would stall everyone's slider)
    open_before = Page._open
    Page._open = view.AHEAD_MAX_PAGES + 1
    try:
        view._idle = (None, view._activity(), long_ago)
        view._idle_tick()
        assert not view.sides and view._idle[2] > long_ago
    finally:
        Page._open = open_before
    view._idle = (None, view._activity(), long_ago)
    view._idle_tick()                      # still for longer than IDLE_S: built, hidden
    _wait(lambda: view.published >= 1)
    assert view._idle is None and view.sides and not app.teach.teach.compare
    assert view._layout.styles["visibility"] == "hidden" and view._layout.styles["height"] == "0px"
    assert "15 µm" in view.sides["A"].caption.text and "42 µm" in view.sides["B"].caption.text
    shown, n = dict(view._shown), view.published
    app.teach.teach.compare = True         # the switch shows it: nothing computed again
    _wait(lambda: view.published > n)
    assert view._layout.styles["visibility"] == "" and view._layout.styles["height"] == ""
    assert all(view._shown[k] is shown[k] for k in "AB")
    app.teach.teach.compare = False
    assert view._layout.styles["visibility"] == "hidden"
    view._idle_tick()                      # a tick queued before the timer stopped: nothing
    app.close()


def _wait(cond, timeout=30.0):
    deadline = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)


# --- lessons ------------------------------------------------------------------------------------------

def test_every_lesson_names_controls_that_exist_and_sets_them():
    for name, lesson in LESSONS.items():
        assert set(lesson.app) <= set(AppState.control_names()), name
        assert set(lesson.teach) <= set(TeachState.control_names()), name
        assert 2 <= lesson.text.count(". ") + 1 <= 5, name      # two to four sentences
    state, teach = two_point_state(), TeachState()
    apply_lesson(state, teach, "damping-laws")
    assert teach.compare and teach.lesson == "damping-laws"
    assert (teach.damping_a, teach.damping_b) == ("constant", "variable")
    apply_lesson(state, teach, "impacts-42")
    assert state.ric_um == 42.0 and not teach.compare
    apply_lesson(state, teach, "")
    assert teach.lesson == "" and state.ric_um == 42.0
    with pytest.raises(ValueError, match="lesson"):
        apply_lesson(state, teach, "nope")


def _facts(**kw):
    s = AppState(auto_sweep=False, **kw)
    return cap.trace_facts(s.trajectory, s.bearing), s.point


def test_the_lesson_texts_hold_for_the_model():
    """What the texts say, at the lessons' own settings (docs/lessons.md)."""
    f15, p15 = _facts(ric_um=15.0)
    f42, p42 = _facts(ric_um=42.0)
    assert f15["no_contact"] == 0.0 and 2.0 < f15["rms"] < 2.6 and 16 < p15["L"] < 19
    assert 0.35 < f42["no_contact"] < 0.43 and 5 < f42["rms"] / f15["rms"] < 7
    assert 40 < f42["peak"] < 50 and 8 < p42["L"] < 10 and p42["TT"] > p15["TT"] + 1.5
    assert abs(p42["DET"] - p15["DET"]) < 0.01
    fc, _ = _facts(ric_um=15.0, damping="constant")
    assert f15["c"] == pytest.approx(0.07) and fc["c"] == pytest.approx(0.01)
    assert 1.7 < fc["rms"] / f15["rms"] < 2.3
    fc42, _ = _facts(ric_um=42.0, damping="constant")
    assert 0.13 < fc42["no_contact"] < 0.21
    taus = {t: _facts(ric_um=42.0, tau=t)[1] for t in (1, 5, 20)}
    assert taus[1]["TT"] > 9 and taus[20]["L"] < 5 < taus[5]["L"]
    assert taus[1]["DET"] > taus[20]["DET"] + 0.02
    from bearing_app.ui.state import PRESETS
    for r in (15.0, 42.0):
        f, p = _facts(ric_um=r, **PRESETS["paper"])
        assert p["DET"] > 0.995 and p["LAM"] > 0.99
        revolution_ms = 60e3 / AppState.param.speed_rpm.default
        assert f["window_ms"] < revolution_ms


# --- projector and the URL --------------------------------------------------------------------------

def test_projector_mode_enlarges_the_fonts_and_says_the_symbols_in_words():
    from bearing_app.ui.app import BearingApp
    from bearing_app.ui.figures import DampingFigure

    app = BearingApp(two_point_state(), sync_url=False)
    app.recurrence.tabs.__panel__().active = 3          # the damping law's tab
    teach = app.teach.teach
    teach.projector = True
    plots = app.teach.plots()
    assert len(plots) >= 4
    for fig in plots:
        assert int(fig.title.text_font_size.rstrip("px")) >= 16
        for axis in fig.xaxis + fig.yaxis:
            assert int(axis.major_label_text_font_size.rstrip("px")) >= 16
    damping = app.recurrence.tabs.built["damping"].fig
    assert damping.yaxis[0].axis_label == field_specs(ModelParams)["c"].plain
    assert app.trace.figure.ax.glyph.line_width == pytest.approx(2.4)
    from bokeh.models import Div
    import panel as pn
    notes = [p.object.text for p in app.controls.__panel__().select(pn.pane.Bokeh)
             if isinstance(p.object, Div)]
    assert any(t.startswith("clearance in model units (RIC ÷ length scale) = 0.750")
               for t in notes)
    assert any(t.startswith("delay = 5 samples = ") for t in notes)
    assert not any("RIC/x0" in t or "time units" in t for t in notes)
    teach.projector = False
    assert damping.yaxis[0].axis_label == DampingFigure().fig.yaxis[0].axis_label
    assert app.trace.figure.ax.glyph.line_width == pytest.approx(1.2)
    app.close()


def _fonts_ok(fig) -> bool:
    return (fig.title is None or fig.title.text_font_size == "20px") and all(
        a.major_label_text_font_size == "16px" for a in fig.xaxis + fig.yaxis)


def test_projector_mode_reaches_what_is_built_after_the_switch_and_leaves_it_again():
    from bearing_app.ui.app import BearingApp
    from bearing_app.ui.figures import TraceFigure
    import panel as pn

    app = BearingApp(two_point_state(), sync_url=False)
    app.maps.maps.param.update(map_ric_n=3, map_axis_n=2)       # a small map: it computes
    teach = app.teach.teach
    teach.projector = True
    before = {p.id for p in app.teach.plots()}
    # opened after the switch: every advanced card, Maps, Diagnose, compare, a tab
    for card in [*app.controls.advanced_cards, app.maps.card, app.diagnose.card]:
        card.collapsed = False
        assert all(_fonts_ok(p) for p in app.teach.plots())     # each as soon as it opens
    assert app.diagnose.built and len(app.teach.plots()) >= len(before) + 7
    teach.compare = True
    _wait(lambda: app.teach.compare.published >= 1)
    app.recurrence.tabs.__panel__().active = 2                  # the spectrum
    plots = app.teach.plots()
    names = {p.name for p in plots if p.id not in before}
    assert {"compare-a-rp", "compare-b-trace"} <= names
    assert app.maps.figures is not None and app.diagnose.built
    later = [p for p in plots if p.id not in before]
    assert len(later) >= 8 and all(_fonts_ok(p) for p in plots)
    dt = next(w for w in app.controls.__panel__().select(pn.widgets.Widget)
              if getattr(w, "_param_name", None) == "dt")
    assert dt.label == field_specs(SimConfig)["dt"].plain.capitalize()
    # a label the app changes afterwards is said in plain words too
    app.state.units = "dimensionless"
    assert app.trace.figure.fig.xaxis[0].axis_label == "time (time units)"
    # and off: everything as it is without the projector
    teach.projector = False
    fresh = TraceFigure().fig
    assert app.trace.figure.fig.title.text_font_size == fresh.title.text_font_size
    for p in plots:
        assert not _fonts_ok(p) or p.title is None, p.name
    assert dt.label == app.state.param.dt.label
    assert app.trace.figure.fig.xaxis[0].axis_label == "τ (dimensionless)"
    app.close()


class _Location(param.Parameterized):
    search = param.String(default="")


def test_the_url_carries_the_teaching_controls_and_says_what_it_refuses():
    from bearing_app.ui.input_widgets import UrlSync

    state, teach = two_point_state(), TeachState()
    loc = _Location(search="?compare=true&ric_b=200&lesson=impacts-42&ric_um=30")
    UrlSync(state, loc, teach)
    assert teach.compare and teach.lesson == "impacts-42" and state.ric_um == 30.0
    assert teach.ric_b == 42.0 and "B: RIC [µm] = 200" in teach.input_error
    assert "0 to 100 µm" in teach.input_error and state.input_error == ""
    assert "compare=true" in loc.search and "lesson=impacts-42" in loc.search
    teach.play_fps = 8.0
    assert "play_fps=8" in loc.search


def test_every_teaching_control_has_a_widget_and_a_typed_value_beyond_its_range_is_said():
    import panel as pn

    from bearing_app.ui.app import BearingApp

    app = BearingApp(two_point_state(), sync_url=False)
    teach = app.teach.teach
    teach.compare = True
    _wait(lambda: app.teach.compare.published >= 1)
    t = app.__panel__()
    widgets = {}
    for w in (w for item in [*t.sidebar, *t.main] for w in item.select(pn.widgets.Widget)):
        if getattr(w, "_param_name", None) in TeachState.control_names():
            widgets.setdefault(w._param_name, []).append(w)
    assert set(widgets) == set(TeachState.control_names())
    for name in ("play_step_um", "play_step_rpm", "play_fps", "ric_a", "ric_b"):
        box = next(w for w in widgets[name]
                   if isinstance(w, (pn.widgets.FloatInput, pn.widgets.IntInput)))
        before = getattr(teach, name)
        box.value = teach.param[name].bounds[1] + 1
        assert getattr(teach, name) == before and box.value == before, name
        assert teach.input_error.startswith(teach.param[name].label + " = "), name
        assert "is not allowed: it must be" in teach.input_error
    app.close()
