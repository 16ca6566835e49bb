"""What a measure counts and the linked selection, without a browser: the structures drawn
are those the measure counts, the texts say the measure's numbers, the selection maps vectors
to the trace's times and back."""

import numpy as np
import param
import pytest
from bokeh.events import Reset, SelectionGeometry

from bearing_app.recurrence.measures import MEASURES
from bearing_app.recurrence.names import FORMULAS
from bearing_app.recurrence.structures import line_segments
from bearing_app.ui import explain_text as txt
from bearing_app.ui.app import BearingApp
from bearing_app.ui.explain_state import (TRIPLES, MeasureStructures, box_selection,
                                          interval_selection, selection_spans)

from app_state_helpers import _private_cache, two_point_state  # noqa: F401 (a fixture)


@pytest.fixture
def app():
    return BearingApp(two_point_state(), sync_url=False)


def _n_drawn(app):
    return len(app.explain.lines_source.data["xa"])


def test_the_drawn_lines_are_the_lines_det_and_lam_count(app):
    s, ex = app.state, app.explain
    K = s.rp.recurrence_count
    for measure, kind, value in (("DET", "diagonal", "DET"), ("LAM", "vertical", "LAM")):
        ex.explain.measure = measure
        seg = line_segments(s.rp, kind, 2)
        assert _n_drawn(app) == len(seg) and ex.note.text == ""      # N = 300: all drawn
        drawn = ex.lines_source.data
        # each drawn segment's length in vectors (its height) is a line's length
        assert np.array_equal(np.sort(drawn["yb"] - drawn["ya"]), np.sort(seg.length))
        assert (drawn["yb"] - drawn["ya"]).sum() / K == pytest.approx(s.point[value], rel=1e-12)
        assert FORMULAS[measure] in ex.text.text and f"{s.point[value]:.4g}" in ex.text.text
    ex.explain.measure = "Lmax"
    assert np.all(ex.marked_source.data["yb"] - ex.marked_source.data["ya"] == s.point["Lmax"])
    ex.explain.measure = "none"
    assert _n_drawn(app) == 0 and len(ex.marked_source.data["xa"]) == 0
    assert "Choose a measure" in ex.text.text


@pytest.mark.parametrize("measure", MEASURES)
def test_every_measure_has_a_picture_or_says_why_not(app, measure):
    ex = app.explain
    ex.explain.measure = measure
    assert f"<b>{measure} — " in ex.text.text and FORMULAS[measure] in ex.text.text
    if measure == "RR":
        assert _n_drawn(app) == 0 and "nothing is drawn" in ex.text.text
    else:
        assert _n_drawn(app) + len(ex.marked_source.data["xa"]) > 0


def test_a_large_plot_draws_a_subset_and_says_so(app):
    st = MeasureStructures(app.state.rp, "LAM")
    drawn = st.draw(max_drawn=50)
    assert drawn.shown <= 50 < drawn.available == st.facts["count"]
    assert drawn.how.startswith("every ") and drawn.how.endswith(" column")
    assert txt.drawn_note(drawn.shown, drawn.available, None, drawn.how).startswith(
        f"showing {drawn.shown} of {drawn.available:,}".replace(",", " "))
    window = (10, 60, 100, 150)
    inside = st.draw(window, max_drawn=10**6)
    x, y0, y1 = inside.lines["xa"], inside.lines["ya"], inside.lines["yb"]
    assert len(x) < drawn.available and np.all((x >= 10) & (x <= 60))
    assert np.all((y1 >= 100) & (y0 <= 150))


def test_a_zoom_redraws_the_window(app):
    ex, fig = app.explain, app.recurrence.figure
    ex.explain.measure = "DET"
    everything = _n_drawn(app)
    fig.fig.x_range.update(start=0, end=60)
    fig.fig.y_range.update(start=0, end=60)
    assert fig.window == (0, 60, 0, 60) and 0 < _n_drawn(app) < everything


def test_the_sampled_triangles_are_the_networks(app):
    ex = app.explain
    ex.explain.measure = "Clust"
    f = ex.structures.facts
    assert f["count"] == TRIPLES and 0 < f["closed"] < TRIPLES
    assert len(ex.marked_source.data["xa"]) == 3 * f["closed"]
    assert _n_drawn(app) == 3 * (TRIPLES - f["closed"])
    m = app.state.rp.matrix
    # every corner of a closed triangle is a recurrence
    for key in ("a", "b"):
        cols = (ex.marked_source.data["x" + key] - 0.5).astype(int)
        rows = (ex.marked_source.data["y" + key] - 0.5).astype(int)
        assert m[rows, cols].all()


def test_vector_index_and_time():
    t = np.arange(20) * 0.5 + 100.0
    assert box_selection(2.4, 5.5, 9.0, 7.2, 10) == (2, 6, 7, 9)
    assert box_selection(-3, 0.0, 1, 2, 10) is None and box_selection(9.5, 40, 0, 30, 10) == \
        (9, 10, 0, 10)
    assert interval_selection(t, 10, 101.0, 102.0) == (2, 5, 2, 5)
    assert interval_selection(t, 10, 106.0, 108.0) is None        # past the last vector's start
    assert selection_spans(t, (2, 5, 0, 1)) == ((100.75, 102.25), (99.75, 100.25))


def _box(fig, **g):
    return SelectionGeometry(fig, geometry={"type": "rect", **g}, final=True)


def test_a_box_in_the_plot_marks_two_spans_in_the_trace_and_back(app):
    ex, t = app.explain, app.trace.figure.source.data["t"]
    ex._on_rp_box(_box(app.recurrence.figure.fig, x0=20.3, x1=40.0, y0=200.0, y1=250.9))
    assert ex.explain.selection == (20, 40, 200, 251)
    cols, rows = ex.spans
    assert cols.visible and rows.visible
    assert cols.left < t[20] < t[39] < cols.right and rows.left < t[200] < t[250] < rows.right
    assert "Columns i 20–39" in ex.selection_note.text
    ex._on_trace_interval(_box(app.trace.figure.fig, x0=float(t[50]), x1=float(t[80]), y0=0,
                               y1=1))
    assert ex.explain.selection == (50, 81, 50, 81)
    assert (ex.bands[0].left, ex.bands[0].right) == (50, 81)
    assert (ex.bands[1].bottom, ex.bands[1].top) == (50, 81)
    # a new RIC keeps it (the same vectors); reset clears it
    app.state.ric_um = 42.0
    assert ex.explain.selection == (50, 81, 50, 81) and ex.bands[0].visible
    app.recurrence.figure.fig._trigger_event(Reset(app.recurrence.figure.fig))
    assert ex.explain.selection is None
    assert not any(b.visible for b in (*ex.bands, *ex.spans))


def test_with_nothing_chosen_a_new_point_touches_nothing(app):
    ex = app.explain
    before = (ex.lines_source.data, ex.text.text, ex.bands[0].visible)
    app.state.ric_um = 30.0
    assert (ex.lines_source.data, ex.text.text, ex.bands[0].visible) == before
    assert ex.structures is None


def test_a_new_point_redraws_the_chosen_measure(app):
    ex = app.explain
    ex.explain.measure = "DET"
    first = ex.structures
    app.state.ric_um = 42.0
    assert ex.structures is not first and ex.structures.rp is app.state.rp
    assert _n_drawn(app) == len(line_segments(app.state.rp, "diagonal", 2))


def test_the_intervals_of_t2_alternate_and_count_t2(app):
    ex = app.explain
    ex.explain.measure = "T2"
    seg = line_segments(app.state.rp, "restarts", 1)
    # 300 columns on 450 pixels: every 2nd column, so that neighbouring ones do not merge
    drawn = len(ex.lines_source.data["xa"]) + len(ex.marked_source.data["xa"])
    assert "every 2nd column" in ex.note.text and f"showing {drawn} of" in ex.note.text
    everything = ex.structures.draw(px=10_000)               # wide enough for every column
    lines, marked = everything.lines, everything.marked
    assert len(lines["xa"]) + len(marked["xa"]) == len(seg) and everything.how == ""
    heights = np.r_[lines["yb"] - lines["ya"], marked["yb"] - marked["ya"]]
    assert heights.sum() / len(seg) == pytest.approx(app.state.point["T2"], rel=1e-12)
    assert 0 < len(marked["xa"]) < len(seg)


def test_pyunicorn_t2_is_drawn_as_its_white_lines(app):
    from bearing_app.recurrence.names import FORMULAS_PYUNICORN

    app.state.convention = "pyunicorn"
    ex = app.explain
    ex.explain.measure = "T2"
    assert ex.structures.kind == "white" and FORMULAS_PYUNICORN["T2"] in ex.text.text
    white = line_segments(app.state.rp, "white", 1)
    assert white.total / len(white) == pytest.approx(app.state.point["T2"], rel=1e-12)
    assert f"the {len(white):,} white vertical lines".replace(",", " ") in ex.text.text


# --- the chosen measure in the URL -------------------------------------------------------------

class _Location(param.Parameterized):
    search = param.String(default="")


def test_a_link_with_a_measure_draws_its_structures_and_shows_its_explanation(app):
    from bearing_app.ui.input_widgets import UrlSync

    ex, loc = app.explain, _Location(search="?measure=DET&ric_um=5")
    UrlSync(app.state, loc, ex.explain)
    assert ex.explain.measure == "DET" and app.state.ric_um == 5.0
    seg = line_segments(app.state.rp, "diagonal", 2)
    assert _n_drawn(app) == len(seg) > 0
    assert FORMULAS["DET"] in ex.text.text
    assert ex.tabs.active == len(ex.tabs) - 1      # the explanation's tab is the one shown
    assert "measure=DET" in loc.search and "ric_um=5" in loc.search
    # choosing another measure rewrites the URL; "none" is the default and leaves it
    ex.buttons.value = "LAM"
    assert "measure=LAM" in loc.search
    ex.buttons.value = "none"
    assert "measure=none" in loc.search     # the link named it: it stays, showing the state


def test_a_link_with_an_unknown_measure_is_said_and_keeps_the_other_values(app):
    from bearing_app.ui.input_widgets import UrlSync

    ex, teach = app.explain, app.teach.teach
    loc = _Location(search="?measure=DETX&ric_um=5&compare=true")
    UrlSync(app.state, loc, teach, ex.explain)
    assert ex.explain.measure == "none" and _n_drawn(app) == 0
    label = ex.explain.param.measure.label
    assert ex.explain.input_error.startswith(f"In the link, {label} = 'DETX' is not allowed")
    assert "one of none, " + ", ".join(MEASURES) in ex.explain.input_error
    assert ex.input_box.object.visible and "DETX" in ex.input_box.object.text
    assert app.state.ric_um == 5.0 and teach.compare and app.state.input_error == ""
    assert "ric_um=5" in loc.search and "compare=true" in loc.search
    # a quoted value is escaped in the page
    loc.search = "?measure=%3Cb%3Ex"
    assert "&lt;b&gt;" in ex.input_box.object.text and "<b>x" not in ex.input_box.object.text
    app.close()
