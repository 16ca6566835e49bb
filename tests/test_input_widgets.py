"""The app's inputs without a browser: every number control has an input for its whole range,
refused values are said and put back, and the URL is corrected to what the page shows and
written exactly."""

import urllib.parse

import panel as pn
import param
import pytest
from panel.io.location import Location

from bearing_app.ui.input_widgets import UrlSync
from bearing_app.ui.state import AppState


from app_state_helpers import _private_cache, app  # noqa: F401 (fixtures)
from app_state_helpers import two_point_state as small_state


def _widgets(app) -> dict[str, list]:
    """The page's widgets (sidebar and main area) by the control they drive."""
    t = app.__panel__()
    out: dict[str, list] = {}
    for w in (w for item in [*t.sidebar, *t.main] for w in item.select(pn.widgets.Widget)):
        name = getattr(w, "_param_name", None)
        if name in AppState.control_names():      # the teaching controls: tests/test_teach.py
            out.setdefault(name, []).append(w)
    return out


def _query(search: str) -> dict:
    return dict(urllib.parse.parse_qsl(search.lstrip("?")))


def _inside(p, end):
    """The bound itself, or just inside it where the bound is open."""
    lo, hi = p.bounds
    inc = p.inclusive_bounds[0 if end == "lo" else 1]
    v = lo if end == "lo" else hi
    if not inc:
        v += (hi - lo) * 1e-6 * (1 if end == "lo" else -1)
    return v


def test_every_number_control_has_an_input_for_its_whole_range(app):
    """Whatever a link may carry can also be typed: a number input (no start/end, so the
    browser does not clamp) takes both ends of the range and refuses, with a message, a value
    beyond; the refused value does not stay in the widget."""
    s = app.state
    for name, widgets in _widgets(app).items():
        p = s.param[name]
        if not isinstance(p, param.Number):
            continue
        boxes = [w for w in widgets if isinstance(w, (pn.widgets.FloatInput, pn.widgets.IntInput))]
        assert len(boxes) == 1, name
        box = boxes[0]
        assert box.start is None and box.end is None, name
        before = getattr(s, name)
        for end in ("lo", "hi"):
            if name == "n_rp" and end == "lo":
                continue        # N ≥ Theiler window + 1: checked below
            v = _inside(p, end)
            v = int(v) if isinstance(p, param.Integer) else v
            if name == "theiler" and end == "hi":
                v = s.n_rp - 1
            box.value = v
            assert getattr(s, name) == pytest.approx(v, rel=1e-11) and s.input_error == "", name
        beyond = p.bounds[1] + (1 if isinstance(p, param.Integer) else abs(p.bounds[1]) + 1)
        box.value = beyond
        assert getattr(s, name) != beyond and box.value == getattr(s, name), name
        assert s.input_error.startswith(f"{p.label} = "), (name, s.input_error)
        assert "is not allowed: it must be" in s.input_error
        box.value = before
        s.param.update(**{name: before})


def test_a_slider_spans_the_useful_range_and_widens_to_show_any_value(app):
    s = app.state
    ric = next(w for w in _widgets(app)["ric_um"] if isinstance(w, pn.widgets.FloatSlider))
    assert (ric.start, ric.end) == s.param.ric_um.softbounds == (1.0, 50.0)
    s.ric_um = 80.0                              # from its number input or a link
    assert (ric.start, ric.end, ric.value) == (1.0, 80.0, 80.0)
    s.ric_um = 0.0
    assert (ric.start, ric.end, ric.value) == (0.0, 80.0, 0.0)


def test_a_slider_value_is_rounded_before_the_state_and_the_url_get_it(app):
    s = app.state
    loc = Location()
    url = UrlSync(s, loc)
    rr = next(w for w in _widgets(app)["rr"] if isinstance(w, pn.widgets.FloatSlider))
    rr.value = 0.01 + 13 * 0.005                 # 0.07500000000000001, as a slider sends it
    assert s.rr == 0.075          # (the slider keeps what it sent: it shows 0.075 anyway)
    assert "rr=0.075&" in loc.search + "&" and url.query()["rr"] == "0.075"


def test_a_bad_table_typed_is_refused_with_the_item_named(app):
    s = app.state
    box = next(w for w in _widgets(app)["table"] if isinstance(w, pn.widgets.TextInput))
    s.variable_law = "table"
    box.value = "1:0.1, 25:x"
    assert s.table == "1:0.10, 25:0.05, 50:0.01" == box.value and s.error == ""
    assert s.input_error == ("Table law item 2 ('25:x') must look like 'RIC_µm:c̃', e.g. "
                             "'25:0.05'. Kept '1:0.10, 25:0.05, 50:0.01'.")
    html = app.controls.input_box.object
    assert html.visible and "&#x27;25:x&#x27;" in html.text        # escaped: a link quotes it
    box.value = "1:0.1, 50:0.02"
    assert s.table == "1:0.1, 50:0.02" and s.input_error == "" and not html.visible


# --- the URL ------------------------------------------------------------------------------------

def test_a_bad_link_is_said_and_the_url_corrected_to_what_is_shown():
    s = small_state()
    loc = Location(search="?ric_um=-5&m=1000&tau=abc&damping=foo")
    UrlSync(s, loc)
    assert (s.ric_um, s.m, s.tau, s.damping) == (15.0, 5, 5, "variable")
    lines = s.input_error.splitlines()
    assert [line.split(" = ")[0] for line in lines] == [
        "In the link, RIC [µm]", "In the link, Dimension m", "In the link, Delay τ [samples]",
        "In the link, Damping of this point"]
    shown = {"ric_um": "15", "damping": "variable", "tau": "5", "m": "5"}
    assert _query(loc.search) == {**shown, "n_rp": "300", "t_transient": "200"}
    # the browser reports its own address once the page is up: same message, same correction
    loc.search = "?ric_um=-5&m=1000&tau=abc&damping=foo"
    assert s.input_error.splitlines() == lines
    assert _query(loc.search) == {**shown, "n_rp": "300", "t_transient": "200"}


def test_a_link_mixing_good_and_bad_values_sets_the_good_ones_and_recomputes():
    s = small_state()
    loc = Location(search="?ric_um=42&m=1000&rr=2")
    UrlSync(s, loc)
    assert s.ric_um == 42.0 and s.trajectory.params.ric == 42 / 20     # the point follows
    assert len(s.input_error.splitlines()) == 2
    assert _query(loc.search) == {"ric_um": "42", "m": "5", "rr": "0.05", "n_rp": "300",
                                  "t_transient": "200"}


@pytest.mark.parametrize("search", ["?tau=999&m=7", "?m=7&tau=999"])
def test_each_key_of_a_link_stands_on_its_own_whatever_its_place(search):
    s = small_state()
    UrlSync(s, Location(search=search))
    assert (s.m, s.tau) == (7, 5)                       # m applied, the bad τ refused
    assert s.input_error.startswith("In the link, Delay τ [samples] = 999 is not allowed")


def test_the_url_holds_changed_controls_exactly_and_leaves_defaults_out():
    """A default such as the speed of ω̃ = 0.38 (8061.834035598569 rpm) stays out of the URL;
    a value the user set is written exactly (repr), so the link gives the very same point."""
    s = small_state()
    loc = Location()
    url = UrlSync(s, loc)
    assert "speed_rpm" not in url.query() and "load_n" not in url.query()
    s.speed_rpm = 9000.0
    s.measures = ["DET", "LAM"]
    s.show_y = True
    assert _query(loc.search) == {"n_rp": "300", "t_transient": "200", "speed_rpm": "9000",
                                  "show_y": "true", "measures": '["DET", "LAM"]'}
    again = small_state()
    UrlSync(again, Location(search=loc.search))
    assert again.settings_dict() == s.settings_dict() and again.input_error == ""
