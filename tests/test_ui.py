"""The app without a browser: build it, set parameters, check the figures' data changed."""

import io
import json
import math

import numpy as np
import pandas as pd
import panel as pn
import pytest

from bokeh.models import GlyphRenderer, Span

from bearing_app._version import __version__
from bearing_app.recurrence.measures import MEASURES
from bearing_app.ui import captions
from bearing_app.ui import state as state_mod
from bearing_app.ui.app import BearingApp
from bearing_app.ui.state import PAPER_NINE, PRESETS, AppState, parse_table

from app_state_helpers import GRID, _private_cache, small_state  # noqa: F401 (a fixture)


def test_state_computes_a_point_and_its_rqa():
    s = small_state(auto_sweep=False)
    assert s.error == "" and s.trajectory.success
    assert s.rp.n == 300 and len(s.trajectory.ax) == 300 + (s.m - 1) * s.tau
    assert abs(s.point["RR"] - s.rr) < 1e-3
    assert s.marker_ric == s.ric_um == 15.0


def test_moving_ric_changes_trace_rp_and_rqa():
    s = small_state(auto_sweep=False)
    ax0, rp0, det0 = np.array(s.trajectory.ax), s.rp.matrix.copy(), s.point["DET"]
    s.ric_um = 42.0
    assert s.trajectory.params.ric == 42.0 / 20.0 and s.trajectory.params.c == 0.02
    assert not np.array_equal(ax0, s.trajectory.ax)
    assert not np.array_equal(rp0, s.rp.matrix) and s.point["DET"] != det0
    assert s.marker_ric == 42.0


@pytest.mark.parametrize("change", [{"tau": 3}, {"m": 3}, {"rr": 0.1}, {"metric": "max"},
                                    {"theiler": 5}, {"convention": "pyunicorn"}])
def test_rqa_controls_recompute(change):
    s = small_state(auto_sweep=False)
    before = dict(s.point)
    s.param.update(**change)
    assert s.error == ""
    assert dict(s.point) != before
    if "rr" in change:
        assert abs(s.point["RR"] - 0.1) < 1e-3


def test_embedding_can_never_outgrow_the_series():
    s = small_state(auto_sweep=False)
    s.param.update(m=30, tau=200)             # (m − 1)τ = 5800 samples of embedding span
    assert s.error == "" and s.rp.n == 300    # the simulation keeps N + (m − 1)τ samples


def test_bad_table_law_is_a_message_not_an_exception():
    s = small_state(auto_sweep=False)
    s.param.update(variable_law="table", table="5:0.1, oops")
    assert "damping table item 2 ('oops')" in s.error
    assert s.trajectory is None and s.point is None
    s.table = "1:0.10, 50:0.01"
    assert s.error == "" and s.trajectory is not None


def test_failed_simulation_shows_why(monkeypatch):
    bad = state_mod.DEFAULT.sim.replace(max_steps=300)
    monkeypatch.setattr(state_mod, "DEFAULT", state_mod.DEFAULT.__class__(
        **{**state_mod.DEFAULT.__dict__, "sim": bad}))
    s = small_state(auto_sweep=False)
    assert s.error.startswith("Simulation failed: step budget SimConfig.max_steps exhausted")
    assert s.trajectory is not None and not s.trajectory.success and s.point is None


@pytest.mark.parametrize("interval, expect_all", [(0.0, True), (1e6, False)])
def test_sweep_progress_updates_are_throttled(monkeypatch, interval, expect_all):
    monkeypatch.setattr(AppState, "PROGRESS_INTERVAL_S", interval)
    s = small_state(auto_sweep=False)
    seen = []
    s.param.watch(lambda e: seen.append(e.new), "sweep_progress")
    s.start_sweep()
    assert s.wait_for_sweep(120) and s.sweep_result is not None
    total = 2 * len(GRID)
    points = [v for v in seen if v > 0]
    if expect_all:      # one update per finished point
        assert points == [k / total for k in range(1, total + 1)]
    else:               # the first point, then only the final 100 %
        assert points == [1 / total, 1.0]


def test_background_sweep_and_its_cancellation():
    s = small_state(auto_sweep=True)
    assert s.wait_for_sweep(120)
    res = s.sweep_result
    assert res is not None and s.sweep_progress == 1.0 and not s.sweep_running
    assert res.laws == ("constant", "stepped") and len(res) == 2 * len(GRID)
    s.tau = 4                                 # a sweep input: the sweep restarts
    assert s.sweep_running or s.sweep_result is not res
    s.wait_for_sweep(120)
    assert s.sweep_result is not res and s.sweep_result.meta["rqa"]["tau"] == 4


def test_presets():
    s = small_state(auto_sweep=False)
    s.apply_preset("paper")
    assert (s.dt, s.tau, s.m, s.rr, s.n_rp) == (0.01, 5, 5, 0.05, 1500)
    assert PRESETS["default"]["dt"] == AppState.param["dt"].default
    with pytest.raises(ValueError, match="preset = 'nope'"):
        s.apply_preset("nope")


def test_bounds_and_choices_are_the_cores():
    """The controls that have a FieldSpec in the core take its range (in the app's units),
    and the choices are the core's lists, so a control never offers what the core refuses."""
    from bearing_app.dynamics.params import LAW_NAMES, ModelParams, SimConfig, field_specs
    from bearing_app.dynamics.units import OperatingPoint
    from bearing_app.recurrence.conventions import CONVENTIONS, METRICS

    op, model, sim = field_specs(OperatingPoint), field_specs(ModelParams), field_specs(SimConfig)
    specs = {"ric_um": op["ric_um"], "speed_rpm": op["speed_rpm"], "load_n": op["load_x_n"],
             "load_y_n": op["load_y_n"], "ecc_um": op["ecc_um"], "a_in_um": op["a_in_um"],
             "n_in": op["n_in"], "a_out_um": op["a_out_um"], "n_out": op["n_out"],
             "c_constant": model["c"], "dt": sim["dt"], "t_transient": sim["t_transient"]}
    for name, spec in specs.items():
        assert AppState.param[name].bounds == (spec.lo, spec.hi), name
    assert AppState.param.metric.objects == list(METRICS)
    assert AppState.param.convention.objects == list(CONVENTIONS)
    assert AppState.param.variable_law.objects == list(LAW_NAMES[1:])
    assert AppState.param.measures.objects == list(MEASURES)


def test_parse_table():
    law = parse_table("1:0.1; 20:0.05, 50:0.02")
    assert law.ric_um == (1.0, 20.0, 50.0) and law.c_values == (0.1, 0.05, 0.02)
    with pytest.raises(ValueError, match="empty"):
        parse_table("  ")


def _decode_png(png: bytes):
    """(pixels, palette, IHDR fields) of an 8-bit palette PNG, decoded with zlib."""
    import struct
    import zlib

    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    chunks, k = {}, 8
    while k < len(png):
        n = struct.unpack(">I", png[k:k + 4])[0]
        chunks[png[k + 4:k + 8]] = png[k + 8:k + 8 + n]
        k += 12 + n
    w, h, depth, color = struct.unpack(">IIBB", chunks[b"IHDR"][:10])
    rows = np.frombuffer(zlib.decompress(chunks[b"IDAT"]), np.uint8).reshape(h, w + 1)
    assert np.all(rows[:, 0] == 0)          # filter bytes
    return rows[:, 1:], chunks[b"PLTE"], (w, h, depth, color)


def test_rp_png_is_the_density_image_bottom_up():
    """Decode the PNG with zlib and check pixels against the density and the palette."""
    from bearing_app.ui.figures import _RP_PALETTE, rp_density, rp_png
    m = np.zeros((7, 7), dtype=bool)
    m[0, :3] = True                         # row i = 0: three recurrences at the bottom
    img, f = rp_density(m)
    pix, pal, header = _decode_png(rp_png(img))
    assert header == (7, 7, 8, 3)           # 8-bit palette image
    assert np.array_equal(pix[::-1], img)   # PNG row 0 is the top: j = N − 1
    assert list(pix[-1, :3]) == [255, 255, 255] and pix[-1, 3] == 0
    assert pal[:3] == b"\xff\xff\xff" and len(pal) == 3 * 256
    assert "#%02x%02x%02x" % tuple(pal[-3:]) == _RP_PALETTE[-1]


# --- the Panel app ------------------------------------------------------------------------------

@pytest.fixture
def app():
    a = BearingApp(small_state(auto_sweep=False), sync_url=False)
    a.state.start_sweep()
    a.state.wait_for_sweep(120)
    return a


def _png_of(data_url: str) -> bytes:
    import base64
    assert data_url.startswith("data:image/png;base64,")
    return base64.b64decode(data_url.split(",", 1)[1])


def _line_source(fig, key="ric"):
    """The data source of a figure's line (the one whose columns include ``key``)."""
    return next(r.data_source for r in fig.renderers
                if isinstance(r, GlyphRenderer) and key in r.data_source.data)


def _main_item(app, part):
    """The item of the page's main area that shows ``part`` (a view or a panel object)."""
    target = part.__panel__() if isinstance(part, pn.viewable.Viewer) else part
    [item] = [o for o in app.__panel__().main if o is target]
    return item


def _downloads(app) -> dict:
    """The page's download buttons by file name."""
    return {w.filename: w
            for w in _main_item(app, app.downloads).select(pn.widgets.FileDownload)}


def _download(app, filename) -> str:
    return _downloads(app)[filename].callback().getvalue()


def _cards(app):
    """The advanced cards of the sidebar."""
    return [c for item in app.__panel__().sidebar for c in item.select(pn.Card)]


def test_app_builds_a_template_with_all_views(app):
    t = app.__panel__()
    assert isinstance(t, pn.template.BaseTemplate)
    tr = app.state.trajectory
    assert len(app.trace.figure.source.data["ax"]) == len(tr.ax)
    # the RP: an 8-bit palette PNG, never a float N×N array; at N = 300 one pixel per pair
    pix, _, header = _decode_png(_png_of(app.recurrence.figure.source.data["url"][0]))
    assert header == (300, 300, 8, 3)
    np.testing.assert_array_equal(pix[::-1], np.asarray(app.state.rp.matrix, np.uint8) * 255)
    assert len(app.recurrence.tabs.phase.source.data["x_um"]) == len(tr.x)
    spectrum = app.recurrence.tabs.figure("spectrum").source.data
    assert len(spectrum["f"]) == len(tr.ax) // 2 + 1
    figs = app.sweep.grid.figures
    assert [f.yaxis[0].axis_label for f in figs] == list(PAPER_NINE)
    shown = [p.object for item in t.main for p in item.select(pn.pane.Bokeh)]
    assert all(any(f is o for o in shown) for f in figs)          # and they are in the page


def test_slider_move_updates_the_figures_in_place(app):
    src = app.trace.figure.source
    old_ax = np.array(src.data["ax"])
    old_img = app.recurrence.figure.source.data["url"][0]
    fig_before = app.trace.figure.fig
    app.state.ric_um = 42.0
    assert app.trace.figure.fig is fig_before and app.trace.figure.source is src   # same models
    assert not np.array_equal(old_ax, src.data["ax"])
    assert old_img != app.recurrence.figure.source.data["url"][0]
    assert "42 µm" in app.trace.caption.text and "C4" in app.trace.caption.text
    spans = [sp for f in app.sweep.grid.figures for sp in f.select(type=Span)]
    assert len(spans) == len(PAPER_NINE) and all(sp.location == 42.0 for sp in spans)
    table = app.rqa.table.text
    assert table == captions.rqa_table_html(app.state.point)
    assert all(f">{k}</th>" in table for k in MEASURES)
    assert f">{float(app.state.point['DET']):.4g}</td>" in table


def test_sweep_grid_follows_measures_and_layout(app):
    app.state.measures = ["DET", "T2"]
    assert len(app.sweep.grid.figures) == 2
    app.state.overlay = "side by side"
    figs = app.sweep.grid.figures
    assert [f.title.text.split(":")[0] for f in figs] == [
        "DET — constant", "DET — stepped", "T2 — constant", "T2 — stepped"]
    det = _line_source(figs[0]).data
    r, v = app.state.sweep_result.curve("constant", "DET")
    np.testing.assert_array_equal(det["ric"], r)
    np.testing.assert_array_equal(det["constant"], v)


def test_units_switch_changes_axes(app):
    trace = app.trace.figure
    si = np.array(trace.source.data["ax"], dtype=float)
    app.state.units = "dimensionless"
    assert "dimensionless" in trace.fig.yaxis[0].axis_label
    np.testing.assert_allclose(trace.source.data["ax"], app.state.trajectory.ax, rtol=1e-6)
    np.testing.assert_allclose(si, np.asarray(app.state.trajectory.ax) * 98.71604449, rtol=1e-6)
    np.testing.assert_allclose(trace.source.data["t"], app.state.trajectory.t, rtol=1e-6)


def test_error_message_reaches_the_page_and_clears(app):
    app.state.param.update(variable_law="table", table="x")
    assert "damping table" in app.state.error and app.trace.caption.text == "no trajectory"
    assert len(app.trace.figure.source.data["ax"]) == 0
    app.state.table = "1:0.1, 50:0.01"
    assert app.state.error == "" and len(app.trace.figure.source.data["ax"]) > 0


def test_downloads_carry_data_and_settings(app):
    """The files of the command line (study.exports), with the app's settings added."""
    s = app.state
    assert set(_downloads(app)) == {"bearing_trace.csv", "bearing_rqa.json",
                                    "bearing_sweep.csv", "bearing_sweep.json"}
    text = _download(app, "bearing_trace.csv")
    trace = pd.read_csv(io.StringIO(text), comment="#")
    assert list(trace.columns) == list(s.trajectory.table())
    np.testing.assert_allclose(trace.ax, s.trajectory.ax, rtol=1e-9)
    lines = text.splitlines()
    assert lines[0].startswith(f"# bearing_app {__version__} app trace; settings: ")
    settings = json.loads(lines[0].split("settings: ", 1)[1])
    assert settings == json.loads(json.dumps(s.settings_dict())) and settings["ric_um"] == 15.0
    assert lines[1:3] == [f"# {s.trajectory.params}", f"# {s.trajectory.config}"]
    rqa = json.loads(_download(app, "bearing_rqa.json"))
    assert rqa["version"] == __version__ and rqa["command"] == "app"
    assert list(rqa["measures"]) == list(MEASURES)
    assert rqa["measures"]["DET"] == pytest.approx(float(s.point["DET"]), rel=1e-15)
    assert rqa["eps"] == pytest.approx(s.rp.eps) and rqa["n_vectors"] == s.rp.n == 300
    assert rqa["settings"]["tau"] == s.tau and rqa["settings"]["convention"] == "crp"
    assert rqa["zscore"] is True
    assert rqa["source"]["app_settings"]["ric_um"] == s.ric_um and rqa["source"]["error"] is None
    assert rqa["source"]["params"]["ric"] == pytest.approx(s.ric_um / 20.0)
    sweep_csv = pd.read_csv(io.StringIO(_download(app, "bearing_sweep.csv")), comment="#")
    assert len(sweep_csv) == 2 * len(GRID) and set(MEASURES) <= set(sweep_csv.columns)
    assert json.loads(_download(app, "bearing_sweep.json"))["meta"]["version"] == __version__


def test_downloads_without_a_point_carry_the_error():
    a = BearingApp(small_state(auto_sweep=False), sync_url=False)
    a.state.param.update(variable_law="table", table="x")
    rqa = json.loads(_download(a, "bearing_rqa.json"))
    assert "damping table" in rqa["source"]["error"] and rqa["eps"] is None
    assert rqa["measures"] == {k: None for k in MEASURES}
    trace = _download(a, "bearing_trace.csv").splitlines()
    assert len(trace) == 1 and '"table": "x"' in trace[0]
    assert _download(a, "bearing_sweep.csv") == "# no sweep yet\n"
    assert _download(a, "bearing_sweep.json") == "{}"


def test_settings_dict_has_every_control_and_no_result():
    names = AppState.control_names()
    assert "ric_um" in names and "tau" in names and "measures" in names
    assert not {"trajectory", "rp", "point", "sweep_result", "error"} & set(names)
    assert all(not (isinstance(v, float) and math.isnan(v))
               for v in small_state(auto_sweep=False).settings_dict().values())


@pytest.mark.parametrize("n", [300, 601, 999, 1500, 1501, 3001])
def test_rp_density_equals_block_means(n):
    """Each pixel is the recurrent fraction of its block (border blocks by their true size)."""
    from bearing_app.ui.figures import rp_density
    m = np.random.default_rng(n).random((n, n)) < 0.05
    img, f = rp_density(m)
    assert f == max(1, math.ceil(n / 600)) and img.dtype == np.uint8
    k = math.ceil(n / f)
    ref = np.array([[m[a * f:(a + 1) * f, b * f:(b + 1) * f].mean() for b in range(k)]
                    for a in range(k)])
    np.testing.assert_array_equal(img, np.round(ref * 255).astype(np.uint8))


@pytest.mark.parametrize("n", [300, 601, 1501])
def test_rp_density_of_a_bitset_equals_that_of_its_dense_matrix(n):
    """The figure counts blocks from the RecurrenceMatrix's bit-set; same image as the array."""
    from bearing_app import FixedRecurrenceRate, recurrence_matrix
    from bearing_app.ui.figures import rp_density
    x = np.sin(np.arange(n + 20) * 0.21) * np.cos(np.arange(n + 20) * 0.013)
    rec = recurrence_matrix(x, 5, 5, FixedRecurrenceRate(0.05))
    img_bits, f_bits = rp_density(rec)
    img_dense, f_dense = rp_density(np.asarray(rec.matrix))
    assert f_bits == f_dense
    np.testing.assert_array_equal(img_bits, img_dense)


def test_sweep_figures_hover_only_on_the_first_law_line():
    """One tooltip per figure: the bands do not answer the hover, and of the law lines only
    the first (its tooltip holds every law's value, they share one source)."""
    from bokeh.models import HoverTool, Line

    a = BearingApp(small_state(auto_sweep=False), sync_url=False)
    a.state.start_sweep()
    a.state.wait_for_sweep(120)
    for mode in ("overlaid", "side by side"):
        a.state.overlay = mode
        for fig in a.sweep.grid.figures:
            hover, = fig.select(type=HoverTool)
            lines = [r for r in fig.renderers if isinstance(getattr(r, "glyph", None), Line)]
            assert hover.renderers == lines[:1]
            laws = [k for k in lines[0].data_source.data if k != "ric" and "::" not in k]
            assert [t[0] for t in hover.tooltips] == ["RIC", *laws]


def test_side_by_side_figures_of_a_measure_share_their_ranges():
    from bearing_app.ui.sweep_view import SweepGrid

    grid = SweepGrid(["DET", "L"], ("constant", "stepped"), mode="side by side")
    det_c, det_s, l_c, l_s = grid.figures
    assert det_c.y_range is det_s.y_range and l_c.y_range is l_s.y_range
    assert det_c.x_range is det_s.x_range and det_c.y_range is not l_c.y_range
    overlaid = SweepGrid(["DET", "L"], ("constant", "stepped")).figures
    assert overlaid[0].y_range is not overlaid[1].y_range


def test_sweep_grid_keeps_the_buttons_order_whatever_the_toggling_order(app):
    app.state.measures = ["Trans", "DET", "RR"]
    app.state.measures = [*app.state.measures, "L"]
    assert [f.yaxis[0].axis_label for f in app.sweep.grid.figures] == ["RR", "DET", "L", "Trans"]
    assert [m for m in MEASURES if m in ("RR", "DET", "L", "Trans")] == ["RR", "DET", "L", "Trans"]


def test_band_figures_name_the_classes_at_the_top_of_their_bands():
    from bokeh.models import LabelSet

    from bearing_app.study.classes import CLEARANCE_CLASSES
    from bearing_app.ui.sweep_view import SweepGrid

    a = BearingApp(small_state(auto_sweep=False), sync_url=False)
    figs = [*SweepGrid(["DET"], ("constant", "stepped")).figures,
            a.recurrence.tabs.figure("damping").fig]
    for fig in figs:
        labels, = fig.select(type=LabelSet)
        data = labels.source.data
        assert data["name"] == [c.name for c in CLEARANCE_CLASSES]
        assert labels.y_range_name == "bands" and labels.y == 1 and labels.text_baseline == "top"
        assert (fig.extra_y_ranges["bands"].start, fig.extra_y_ranges["bands"].end) == (0, 1)
        for c, x in zip(CLEARANCE_CLASSES, data["label_x"]):     # inside its band, and in
            assert c.lo_um < x < c.hi_um                         # a part no other band covers
            others = [o for o in CLEARANCE_CLASSES if o is not c]
            assert not any(o.lo_um <= x <= o.hi_um for o in others), (c.name, x)


def test_legends_sit_outside_the_plot_area(app):
    from bokeh.models import Legend

    from bearing_app.ui.sweep_view import SweepGrid

    a = app
    tabs = a.recurrence.tabs
    figs = [a.trace.figure.fig, tabs.figure("spectrum").fig, tabs.figure("damping").fig,
            *SweepGrid(PAPER_NINE, ("constant", "stepped")).figures, a.focus.figure]
    for fig in figs:
        assert not [o for o in fig.center if isinstance(o, Legend)], fig.title.text
        legend, = [o for o in fig.above if isinstance(o, Legend)]
        assert legend.orientation == "horizontal"
    side = SweepGrid(["DET"], ("constant", "stepped"), mode="side by side").figures
    assert not any(isinstance(o, Legend) for f in side for o in f.above + f.center)


def test_law_colours_are_dark_and_of_other_hues_than_the_bands():
    """The curves lie on the class bands: a law colour must not read as a band colour, so it
    is grey or its hue is at least 40° from every band's."""
    import colorsys

    from bearing_app.study.palette import CLASS_COLORS, LAW_COLORS

    def rgb(c):
        return np.array([int(c[k:k + 2], 16) for k in (1, 3, 5)], dtype=float)

    def hue(c):
        return 360 * colorsys.rgb_to_hsv(*(rgb(c) / 255))[0]

    for law, c in LAW_COLORS.items():
        assert rgb(c).mean() < 150, law                           # dark on a pale band
        if np.ptp(rgb(c)) < 30:
            continue                                              # grey
        for band, b in CLASS_COLORS.items():
            d = abs(hue(c) - hue(b)) % 360
            assert min(d, 360 - d) >= 40, (law, band)
    laws = list(LAW_COLORS.values())
    assert all(np.linalg.norm(rgb(x) - rgb(y)) > 60 for i, x in enumerate(laws)
               for y in laws[i + 1:])


def test_zooming_into_the_rp_shows_the_visible_window_pair_by_pair():
    """At N = 1500 the overview is 3×3-pair blocks; a 200-vector window is drawn from the
    bit-set one pair per pixel (each as k×k pixels), and the reset range brings the overview
    back. A new point keeps the window."""
    a = BearingApp(small_state(auto_sweep=False, n_rp=1500), sync_url=False)
    fig = a.recurrence.figure
    overview = fig.source.data["url"][0]
    pix, _, (w, h, _, _) = _decode_png(_png_of(overview))
    assert (w, h) == (500, 500) and fig.block == 3 and fig.window is None
    fig.fig.x_range.update(start=700, end=900)
    fig.fig.y_range.update(start=100.4, end=299.6)          # rounded out to whole pairs
    assert fig.window == (700, 900, 100, 300) and (fig.block, fig.repeat) == (1, 3)
    pix, _, (w, h, _, _) = _decode_png(_png_of(fig.source.data["url"][0]))
    assert (w, h) == (600, 600)
    # image rows go up y = j, columns along x = i; R[j, i] = R[i, j]
    exact = np.asarray(a.state.rp.matrix)[100:300, 700:900]
    np.testing.assert_array_equal(pix[::-1], np.kron(exact, np.ones((3, 3), np.uint8)) * 255)
    d = fig.source.data
    assert (d["x"], d["y"], d["w"], d["h"]) == ([700], [300], [200], [200])
    assert "i 700–900, j 100–300, every pair" in fig.fig.title.text
    a.state.ric_um = 40.0                                        # the slider: same window
    assert fig.window == (700, 900, 100, 300)
    exact = np.asarray(a.state.rp.matrix)[100:300, 700:900]
    pix, _, _ = _decode_png(_png_of(fig.source.data["url"][0]))
    np.testing.assert_array_equal(pix[::-1][::3, ::3], exact * 255)
    fig.fig.x_range.update(start=0, end=1500)                    # the reset tool's ranges
    fig.fig.y_range.update(start=0, end=1500)
    assert fig.window is None and fig.fig.title.text == "Recurrence plot"
    assert _decode_png(_png_of(fig.source.data["url"][0]))[2][:2] == (500, 500)
    r = fig.fig.x_range
    assert (r.reset_start, r.reset_end, r.bounds) == (0, 1500, (0, 1500))


def test_the_main_views_are_rendered_before_publication_and_equal_those_rendered_after(
        monkeypatch):
    """The trace and the RP of a new point are rendered in the computing thread (the state's
    ``prepare`` hook); the page's loop only assigns them, and they are the views it would have
    rendered itself, zoomed window included."""
    from bearing_app.ui import figures, rp_figure

    calls = []
    for mod, name in ((rp_figure, "_render"), (figures, "_trace_data")):
        real = getattr(mod, name)
        monkeypatch.setattr(mod, name, lambda *a, _r=real, _n=name: calls.append(_n) or _r(*a))
    a = BearingApp(small_state(auto_sweep=False, n_rp=1500), sync_url=False)
    fig, trace = a.recurrence.figure, a.trace.figure
    fig.fig.x_range.update(start=700, end=900)
    fig.fig.y_range.update(start=100, end=300)
    deferred = []
    a.state.dispatch = deferred.append               # served: published on a later tick
    calls.clear()
    a.state.ric_um = 40.0
    assert sorted(calls) == ["_render", "_trace_data"] and len(deferred) == 1
    deferred.pop()()
    assert sorted(calls) == ["_render", "_trace_data"]        # nothing rendered on the loop
    shown = (dict(fig.source.data), {k: np.array(v) for k, v in trace.source.data.items()})
    a.state.prepare = None                                    # rendered on the loop instead
    a.state.ric_um = 15.0
    deferred.pop()()
    a.state.ric_um = 40.0
    deferred.pop()()
    assert fig.source.data == shown[0] and fig.window == (700, 900, 100, 300)
    for k, v in shown[1].items():
        np.testing.assert_array_equal(trace.source.data[k], v)


def test_a_wide_rp_window_is_drawn_in_blocks_of_the_window():
    from bearing_app.recurrence.matrix import block_density

    a = BearingApp(small_state(auto_sweep=False, n_rp=1500), sync_url=False)
    fig = a.recurrence.figure
    fig.fig.x_range.update(start=100, end=1300)
    fig.fig.y_range.update(start=0, end=900)
    assert fig.window == (100, 1300, 0, 900) and (fig.block, fig.repeat) == (2, 1)
    pix, _, (w, h, _, _) = _decode_png(_png_of(fig.source.data["url"][0]))
    assert (w, h) == (600, 450)
    dens, f = block_density(np.asarray(a.state.rp.matrix), 600, window=(0, 900, 100, 1300))
    assert f == 2
    np.testing.assert_array_equal(pix[::-1], np.round(dens * 255).astype(np.uint8))


def test_focus_figure_shows_the_chosen_quantifier_and_follows_the_point(app):
    """Built with the first sweep result (a note stands in before), then updated in place."""
    waiting = BearingApp(small_state(auto_sweep=False), sync_url=False).focus
    assert waiting.figure is None and "appears when the sweep" in waiting.pane.object.text
    waiting.state.ric_um = 20.0                               # no figure to move a marker in
    focus = app.focus
    fig = focus.figure
    assert fig.yaxis[0].axis_label == app.state.focus == "DET"
    src = _line_source(fig)
    r, v = app.state.sweep_result.curve("constant", "DET")
    np.testing.assert_array_equal(src.data["constant"], v)
    app.state.ric_um = 33.0
    assert [sp.location for sp in fig.select(type=Span)] == [33.0]
    app.state.focus = "Trans"
    assert focus.figure is not fig and focus.pane.object is focus.figure
    assert focus.figure.yaxis[0].axis_label == "Trans"
    np.testing.assert_array_equal(_line_source(focus.figure).data["stepped"],
                                  app.state.sweep_result.curve("stepped", "Trans")[1])
    assert [sp.location for sp in focus.figure.select(type=Span)] == [33.0]
    # the main area's item that holds the trace (below the messages and the teaching section)
    top = next(t for t in (_main_item(app, item) for item in app.__panel__().main)
               if any(p.object is app.trace.figure.fig for p in t.select(pn.pane.Bokeh)))
    shown = [p.object for p in top.select(pn.pane.Bokeh)]
    assert any(o is focus.figure for o in shown)             # beside the trace
    lines = [r for r in focus.figure.renderers if r.glyph.__class__.__name__ == "Line"]
    app.state.sweep_stale = True                             # dimmed with the grid's curves
    assert [r.glyph.line_alpha for r in lines] == [0.25, 0.25]
    app.state.sweep_stale = False
    assert [r.glyph.line_alpha for r in lines] == [1.0, 1.0]


def test_advanced_sections_are_built_when_first_opened():
    a = BearingApp(small_state(auto_sweep=False), sync_url=False)
    cards = _cards(a)
    holders = [c.objects[0] for c in cards]
    assert [len(h.objects) for h in holders] == [0, 0, 0]        # nothing built while closed
    assert all(c.collapsed for c in cards)
    assert cards[0].header.object.text == "▸ Operating conditions"
    cards[0].collapsed = False
    assert cards[0].header.object.text == "▾ Operating conditions"
    speed = holders[0].objects[0][0]          # the slider of the slider + number input row
    assert isinstance(speed, pn.widgets.FloatSlider) and speed.value == a.state.speed_rpm
    assert [len(h.objects) > 0 for h in holders] == [True, False, False]
    warning = a.controls.speed_warning.object
    speed.value = 9000.0                                          # the widget drives the state
    assert a.state.speed_rpm == 9000.0
    assert warning.visible and warning.text == (
        "9000 rpm exceeds the 6309's limiting speed of 8500 rpm (SKF catalogue).")
    a.state.speed_rpm = 8000.0
    assert not warning.visible and warning.text == ""
    cards[1].collapsed = cards[2].collapsed = False
    assert all(len(h.objects) > 0 for h in holders)
    cards[0].collapsed = True
    cards[0].collapsed = False
    assert holders[0].objects[0][0] is speed                      # built once


def test_error_box_shows_and_hides():
    a = BearingApp(small_state(auto_sweep=False), sync_url=False)
    box = a.__panel__().main[0].object                            # the first item of the page
    assert not box.visible
    a.state.param.update(variable_law="table", table="x")
    assert box.visible and "damping table" in box.text and box.text == a.state.error
    a.state.table = "1:0.1, 50:0.01"
    assert not box.visible


def test_tab_figures_are_built_when_first_shown_and_then_follow_updates():
    a = BearingApp(small_state(auto_sweep=False), sync_url=False)
    tabs = _main_item(a, a.recurrence.parts[1]).select(pn.Tabs)[0]
    holders = tabs.objects[1:4]                                  # orbit, spectrum, damping
    assert a.recurrence.tabs.built == {} and all(not h.objects for h in holders)
    tabs.active = 2                                              # "Spectrum"
    assert list(a.recurrence.tabs.built) == ["spectrum"] and len(holders[1].objects) == 1
    src = _line_source(holders[1].objects[0].object, "amp")      # the figure the tab shows
    assert len(src.data["f"]) == len(a.state.trajectory.ax) // 2 + 1
    a.state.ric_um = 40.0                                        # a built tab follows updates
    amp_40 = np.array(src.data["amp"])
    a.state.ric_um = 10.0
    assert not np.array_equal(amp_40, src.data["amp"])
    assert not holders[0].objects and not holders[2].objects
    assert list(a.recurrence.tabs.built) == ["spectrum"]
    tabs.active = 4                                              # "What a measure counts"
    assert list(a.recurrence.tabs.built) == ["spectrum"]         # no figure of its own


def test_sweep_grid_draws_a_law_missing_from_the_result_as_a_gap():
    from bearing_app.ui.sweep_view import SweepGrid
    s = small_state(auto_sweep=False)
    s.start_sweep()
    s.wait_for_sweep(120)
    res = s.sweep_result
    grid = SweepGrid(["DET"], ("linear", "stepped"), mode="overlaid", ric=15.0, result=res)
    src = _line_source(grid.figures[0])
    data = src.data
    r, v = res.curve("stepped", "DET")
    np.testing.assert_array_equal(data["ric"], r)
    np.testing.assert_array_equal(data["stepped"], v)
    assert np.isnan(data["linear"]).all() and len(data["linear"]) == len(r)
    grid.update(None)
    assert len(src.data["ric"]) == 0


def test_sweep_grid_renames_a_law_in_lines_legends_tooltips_and_titles():
    from bearing_app.study.palette import LAW_COLORS
    from bearing_app.ui.sweep_view import SweepGrid

    for mode in ("overlaid", "side by side"):
        grid = SweepGrid(["DET", "L"], ("constant", "stepped"), mode=mode)
        fresh = SweepGrid(["DET", "L"], ("constant", "linear"), mode=mode)
        grid.set_laws(("constant", "linear"))
        for fig, ref in zip(grid.figures, fresh.figures):
            assert fig.title.text == ref.title.text
            lines = [(r.glyph.y, r.glyph.line_color) for r in fig.renderers if r in grid._lines]
            assert lines == [(r.glyph.y, r.glyph.line_color) for r in ref.renderers
                             if r in fresh._lines]
            assert ("linear", LAW_COLORS["linear"]) in lines or mode == "side by side"
            assert [i.label for i in (fig.legend[0].items if fig.legend else [])] == \
                [i.label for i in (ref.legend[0].items if ref.legend else [])]
        assert [h.tooltips for h in grid._hovers] == [h.tooltips for h in fresh._hovers]
        assert [sorted(src.data) for _, src in grid._sources] == \
            [sorted(src.data) for _, src in fresh._sources]


def test_renaming_a_law_names_only_columns_that_exist_at_every_step():
    """BokehJS applies a message's changes one by one and may range or draw between them: after
    each change of a rename, every field a glyph names is a column of its source, and all
    columns are as long as each other (a renderer's view sized to another length raised
    "Size mismatch" in the page)."""
    from bokeh.models import GlyphRenderer
    from bearing_app.ui.sweep_view import SweepGrid

    s = small_state(auto_sweep=False)
    s.start_sweep()
    s.wait_for_sweep(120)
    grid = SweepGrid(["DET", "L"], ("constant", "stepped"), mode="overlaid", ric=15.0,
                     result=s.sweep_result)
    broken = []

    def check(attr, old, new):
        for fig in grid.figures:
            for r in fig.select(type=GlyphRenderer):
                data = r.data_source.data
                lengths = {len(v) for v in data.values()}
                for name in ("y", "y1", "y2", "x"):
                    field = getattr(r.glyph, name, None)
                    if isinstance(field, str) and field not in data:
                        broken.append(f"{attr}: {fig.title.text}: {name}={field!r} missing")
                if len(lengths) > 1:
                    broken.append(f"{attr}: {fig.title.text}: column lengths {lengths}")

    for fig in grid.figures:
        for r in fig.select(type=GlyphRenderer):
            r.data_source.on_change("data", check)
            for name in ("y", "y1", "y2"):
                if hasattr(r.glyph, name):
                    r.glyph.on_change(name, check)
    grid.set_laws(("constant", "linear"), s.sweep_result)
    assert broken == []
    assert any(r.glyph.y == "linear" for r in grid._lines)


def test_close_cancels_a_running_sweep_and_drops_its_result(monkeypatch):
    import random

    seen = {}

    def spy(**kw):
        seen["cancel"] = kw["cancel"]
        return real_sweep(**kw)

    from bearing_app.ui import background
    real_sweep = background.sweep
    monkeypatch.setattr(background, "sweep", spy)
    # a fresh point (no cache hit), so the sweep is still running when the page closes
    s = small_state(auto_sweep=False, ecc_um=2.0 + random.random() * 1e-3)
    s.start_sweep()
    s.close()
    assert s.wait_for_sweep(120)
    assert seen["cancel"].is_set() and s.sweep_result is None


def test_phase_portrait_is_in_micrometres_and_millimetres_per_second():
    from bearing_app.dynamics.units import scales

    a = BearingApp(small_state(auto_sweep=False), sync_url=False)
    phase = a.recurrence.tabs.phase
    tr, sc, data = a.state.trajectory, scales(), phase.source.data
    np.testing.assert_allclose(data["x_um"], np.asarray(tr.x) * sc.x0 * 1e6, rtol=1e-6)
    np.testing.assert_allclose(data["v"], np.asarray(tr.vx) * sc.x0 * sc.omega0 * 1e3,
                               rtol=1e-6)
    assert phase.fig.yaxis[0].axis_label == "ẋ (mm/s)"
    assert 0.1 < float(np.max(np.abs(data["v"]))) < 100     # ticks of order 1, not 1e-3


def test_sweep_heading_keys_the_bands_by_their_colours():
    """The heading names each class, its RIC range and the colour its band is drawn in."""
    from bearing_app.ui.figures import CLASS_COLORS, bands_source

    a = BearingApp(small_state(auto_sweep=False), sync_url=False)
    heading = _main_item(a, a.sweep)[0].object.text     # the sweep section's heading Div
    bands = bands_source().data
    for name, color, lo, hi in zip(bands["name"], bands["color"], bands["x0"], bands["x1"]):
        assert CLASS_COLORS[name] == color
        assert f"solid {color};" in heading and f"{name} ({lo:g}–{hi:g} µm)" in heading


def test_spectrum_marks_are_keyed_above_the_plot_and_the_largest_peak_is_named():
    """FTF ≈ 0.4 × shaft and BPFO/BPFI 1.9 shaft orders apart would overprint as labels at
    their lines: a legend above the plot keys them instead. The largest peak carries a label
    with its frequency and the mark it is nearest."""
    from bokeh.models import Legend

    from bearing_app.dynamics.frequencies import characteristic_frequencies_dimless
    from bearing_app.dynamics.units import scales
    from bearing_app.ui.figures import SpectrumFigure, nearest_mark

    a = BearingApp(small_state(auto_sweep=False), sync_url=False)
    spec = a.recurrence.tabs.figure("spectrum")
    legend = [o for o in spec.fig.above if isinstance(o, Legend)]
    assert len(legend) == 1 and not [o for o in spec.fig.center if isinstance(o, Legend)]
    assert [i.label["value"] for i in legend[0].items] == [
        "shaft", "FTF ×1–3", "BPFO ×1–3", "BPFI ×1–3"]
    f, amp = np.asarray(spec.source.data["f"]), np.asarray(spec.source.data["amp"])
    k = 2 + int(np.argmax(amp[2:]))
    assert spec.peak.data["f"] == [pytest.approx(f[k])]
    cf = characteristic_frequencies_dimless(a.state.trajectory.params).scaled(
        scales().omega0 / 1e3)
    name, order, fk = nearest_mark(f[k], {n: getattr(cf, n) for n in SpectrumFigure.MARKS}, 12)
    mark = f"{order}×" if order > 1 else ""
    mark += "shaft" if name == "shaft" else name.upper()
    label = spec.peak_label
    assert label.visible and f"largest peak {f[k]:.3g} kHz" in label.text
    assert label.text.endswith(f"≈ {mark} = {fk:.3g} kHz")
    assert label.x == pytest.approx(f[k]) and label.y == pytest.approx(amp[k])
    assert nearest_mark(0.27, {"shaft": 0.134, "bpfo": 0.41}, 3) == ("shaft", 2, 0.268)


def test_figures_carry_no_unused_glyph_copies():
    a = BearingApp(small_state(), sync_url=False)
    a.state.wait_for_sweep(120)
    tabs = a.recurrence.tabs
    figs = [a.trace.figure.fig, a.recurrence.figure.fig, tabs.phase.fig,
            *(tabs.figure(name).fig for name in ("orbit", "spectrum", "damping")),
            *a.sweep.grid.figures]
    renderers = [r for f in figs for r in f.renderers if hasattr(r, "glyph")]
    assert len(renderers) > 20
    assert all(r.nonselection_glyph is None and r.muted_glyph is None for r in renderers)


def test_the_page_holds_no_panel_html_model_so_no_mathjax_bundle():
    from bokeh.document import Document
    from panel.io.resources import Resources, bundle_resources
    from panel.io.state import set_curdoc

    doc = Document()
    with set_curdoc(doc):
        a = BearingApp(small_state(auto_sweep=False), sync_url=False)
        a.__panel__().server_doc(doc)
        for card in _cards(a):                          # every section built as well
            card.collapsed = False
    js = [str(f) for f in bundle_resources(doc.roots, Resources(mode="server")).js_files]
    assert any("bokeh.min.js" in f for f in js)
    assert not any("mathjax" in f for f in js), js
    assert "js_area" in [r.name for r in doc.roots]     # the template's root is still there
