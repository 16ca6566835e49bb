"""The app's Maps section without a browser: what starts a map, what marks it stale, bad grids,
cancellation, the URL, the marker and a click on a cell."""

import numpy as np
import pytest
from panel.io.location import Location

from bearing_app.study.bifurcation import bifurcation
from bearing_app.study.regime_map import regime_map
from bearing_app.ui import inputs
from bearing_app.ui.input_widgets import UrlSync
from bearing_app.ui.maps_state import MapState
from bearing_app.ui.maps_view import MapsView
from bearing_app.ui._page import Page

from app_state_helpers import _private_cache, two_point_state  # noqa: F401 (a fixture)


def small(**kw):
    app = two_point_state()
    maps = MapState(app)
    maps.param.update(**{"map_ric_n": 3, "map_axis_n": 2, **kw})
    return app, maps


def test_opening_computes_the_map_and_the_diagram_of_the_apps_settings():
    app, maps = small()
    assert maps.map_result is None and not maps.map_running     # nothing before it is opened
    maps.map_open = True
    assert maps.map_running
    assert maps.wait(120) and not maps.map_running and maps.map_error == ""
    m, b = maps.map_result, maps.bif_result
    np.testing.assert_array_equal(m.ric_um, [5.0, 10.0, 15.0])        # the app's RIC range
    np.testing.assert_array_equal(m.axis_values, [2000.0, 10000.0])
    # the same numbers as the API at the app's point, law and sampling (from the cache)
    m_args, b_args = maps.inputs()
    ref = regime_map(**m_args)
    np.testing.assert_array_equal(m.get(m.laws[0], "DET"), ref.get(ref.laws[0], "DET"))
    np.testing.assert_array_equal(b.x_um, bifurcation(**b_args).x_um)
    assert b.x_um.shape == (6, MapState.REVOLUTIONS) and m.laws == ("stepped",)


def test_only_settings_of_the_map_mark_it_stale_and_nothing_recomputes_by_itself():
    app, maps = small()
    maps.map_open = True
    maps.wait(120)
    shown = maps.map_result
    app.ric_um = 12.0            # the marker's: not stale
    app.speed_rpm = 5000.0       # the axis of this map: the marker's too
    assert not maps.map_stale and maps.marker() == (12.0, 5000.0)
    app.load_n = 200.0
    assert maps.map_stale and not maps.map_running and maps.map_result is shown
    app.load_n = app.param.load_n.default
    assert not maps.map_stale
    maps.map_axis = "load"       # a map of another axis: stale, and the marker stays on speed
    assert maps.map_stale and maps.marker() == (12.0, 5000.0)
    maps.map_open = False
    maps.map_open = True         # reopening a stale map recomputes it
    assert maps.wait(120) and maps.map_result.axis == "load_n" and not maps.map_stale


@pytest.mark.parametrize("kw, said", [
    ({"map_speed_lo": 9000.0, "map_speed_hi": 8000.0},
     "Map speed from 9000 to 8000 rpm: the upper end must be above the lower one."),
    ({"map_axis": "load", "map_load_lo": 300.0, "map_load_hi": 300.0},
     "Map load from 300 to 300 N: the upper end must be above the lower one."),
    ({"map_ric_n": 100, "map_axis_n": 60},
     "Map grid 100 × 60 = 6000 cells: at most 2500 are computed in the app"),
])
def test_a_bad_grid_is_said_and_nothing_runs(kw, said):
    app, maps = small(**kw)
    maps.compute()
    assert maps.map_error.startswith(said) and not maps.map_running and maps.map_result is None


def test_the_controls_refuse_what_is_out_of_range_by_name():
    app, maps = small()
    inputs.apply(maps, {"map_ric_n": 500, "map_speed_lo": 0.0, "map_quantity": "XYZ"})
    lines = maps.input_error.splitlines()
    assert "Map RIC points = 500 is not allowed: it must be an integer from 2 to 100. Kept 3." \
        in lines
    assert any(line.startswith("Map speed from [rpm] = 0 is not allowed: it must be more than 0")
               for line in lines)
    assert any(line.startswith("Map quantity = 'XYZ' is not allowed") for line in lines)


def test_cancel_stops_a_map_and_publishes_nothing():
    app, maps = small(map_ric_n=40, map_axis_n=20)
    maps.compute()
    maps.cancel()
    assert maps.wait(120) and not maps.map_running and maps.map_result is None
    assert maps.map_error == ""


def test_the_url_carries_the_map_controls_and_says_what_it_refused():
    app = two_point_state()
    maps = MapState(app)
    loc = Location(search="?map_ric_n=4&map_axis=load&map_load_hi=1e6&ric_um=7")
    url = UrlSync(app, loc, maps)
    assert (maps.map_ric_n, maps.map_axis, app.ric_um) == (4, "load", 7.0)
    assert maps.input_error.startswith("In the link, Map load to [N] = 1e6 is not allowed")
    assert app.input_error == ""
    maps.map_quantity = "n_distinct"
    q = url.query()
    assert q["map_quantity"] == "n_distinct" and q["map_ric_n"] == "4" and "map_load_hi" in q
    assert "map_open" not in q                       # at its default and not named


def test_the_view_moves_the_marker_and_a_click_moves_the_app():
    app, maps = small()
    view = MapsView(maps, Page())
    assert view.figures is None                      # built when first opened
    view.card.collapsed = False
    assert maps.map_open and maps.wait(120)
    f = view.figures
    assert f.image.data["image"][0].shape == (2, 3)
    assert f.marker.data == {"x": [15.0], "y": [app.speed_rpm]}
    app.ric_um = 6.5
    assert f.marker.data["x"] == [6.5] and f.ric_line.location == 6.5
    maps.map_quantity = "contact_loss"
    np.testing.assert_array_equal(f.image.data["image"][0],
                                  maps.map_result.get("stepped", "contact_loss"))

    class Tap:
        x, y = 9.2, 9000.0
    view._on_tap(Tap)                                  # nearest cell: 10 µm, 10000 rpm
    assert (app.ric_um, app.speed_rpm) == (10.0, 10000.0)
    assert f.marker.data == {"x": [10.0], "y": [10000.0]}
    view.card.collapsed = True                         # closed: the marker is left alone
    app.ric_um = 5.0
    assert f.marker.data["x"] == [10.0]
