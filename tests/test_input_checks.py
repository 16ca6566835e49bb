"""What a user types or links, without Panel: bearing_app.ui.inputs checks every value before
the state gets it and says what it refused (the control's label, the value, the range in the
control's unit). Expected messages are written out in full."""

import math
import re
import subprocess
import sys

import param
import pytest

from bearing_app._fields import field_specs
from bearing_app.dynamics.params import ModelParams, SimConfig
from bearing_app.dynamics.units import OperatingPoint
from bearing_app.recurrence.settings import RQASettings
from bearing_app.recurrence.thresholds import FixedRecurrenceRate
from bearing_app.study.cache import ResultCache
from bearing_app.study.presets import WINDOWS_SPEC, Preset
from bearing_app.ui import inputs
from bearing_app.ui.state import AppState


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    from bearing_app.study import cache
    monkeypatch.setattr(cache, "_default", ResultCache(tmp_path / "cache"))


@pytest.fixture(scope="module")
def state():
    return AppState(auto_sweep=False, n_rp=300, t_transient=200.0)


def test_inputs_load_no_panel_and_no_bokeh():
    code = ("import sys, bearing_app.ui.inputs\n"
            "print('panel' in sys.modules, 'bokeh' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


@pytest.mark.parametrize("query, message", [
    ({"ric_um": "-5"},
     "In the link, RIC [µm] = -5 is not allowed: it must be from 0 to 100 µm. Kept 15."),
    ({"m": "1000"},
     "In the link, Dimension m = 1000 is not allowed: it must be an integer from 1 to 30. Kept 5."),
    ({"rr": "2"}, "In the link, Target recurrence rate = 2 is not allowed: it must be more than 0 "
                  "and less than 1. Kept 0.05."),
    ({"rr": "0"}, "In the link, Target recurrence rate = 0 is not allowed: it must be more than 0 "
                  "and less than 1. Kept 0.05."),
    ({"tau": "abc"}, "In the link, Delay τ [samples] = 'abc' is not a number: it must be an "
                     "integer from 1 to 200 samples. Kept 5."),
    ({"tau": "3.5"}, "In the link, Delay τ [samples] = 3.5 is not allowed: it must be an integer "
                     "from 1 to 200 samples. Kept 5."),
    ({"damping": "foo"}, "In the link, Damping of this point = 'foo' is not allowed: it must be "
                         "one of variable, constant. Kept 'variable'."),
    ({"n_rp": "99999"}, "In the link, RQA length N [vectors] = 99999 is not allowed: it must be "
                        "an integer from 100 to 5000 vectors. Kept 300."),
    ({"dt": "0"}, "In the link, Sampling step Δτ = 0 is not allowed: it must be from 1e-06 to "
                  "10. Kept 0.2."),
    ({"ric_um": "nan"}, "In the link, RIC [µm] = nan is not allowed: it must be from 0 to 100 "
                        "µm. Kept 15."),
    ({"show_y": "maybe"}, "In the link, Show horizontal acceleration = 'maybe' is not allowed: it "
                          "must be true or false. Kept false."),
    ({"theiler": "2000"}, "In the link, Theiler window = 2000 is not allowed: it must be an "
                          "integer from 0 to 299 (N − 1, with RQA length N [vectors] = 300). "
                          "Kept 1."),
    ({"table": "1:0.1, 25:x"}, "In the link, Table law item 2 ('25:x') must look like "
                               "'RIC_µm:c̃', e.g. '25:0.05'. Kept '1:0.10, 25:0.05, 50:0.01'."),
    ({"table": "1:7"}, "In the link, Table law item 1 ('1:7'): c̃ = 7 is outside the allowed "
                       "range [0, 5]. Kept '1:0.10, 25:0.05, 50:0.01'."),
    ({"table": "1:0.1, 2e4:0.1"}, "In the link, Table law item 2 ('2e4:0.1'): RIC = 20000 is "
                                  "outside the allowed range [0, 10000] (µm). Kept "
                                  "'1:0.10, 25:0.05, 50:0.01'."),
    ({"ricum": "42"}, "In the link, ricum = 42 is not a setting of this app, so it was ignored."),
    ({"measures": '["DET","L","DET"]'}, "In the link, Quantifiers vs clearance = "
                                         "'[\"DET\",\"L\",\"DET\"]' names DET more than once: "
                                         "each may appear once. Kept DET, L, LAM, TT, Vmax, T2, "
                                         "RTE, Clust, Trans."),
    ({"measures": "[" + ",".join(['"DET"'] * 500) + "]"},
     "In the link, Quantifiers vs clearance = '[\"DET\",\"DET\",\"DET\",\"DET\",\"DET\","
     "\"DET\",\"DET\",\"DET\",\"DET\",\"DET\"'… is 3001 characters long: at most 2000 are "
     "taken. Kept DET, L, LAM, TT, Vmax, T2, RTE, Clust, Trans."),
    ({"table": "1:0.1, " * 400}, "In the link, Table law is 2800 characters long: at most 2000 "
                                 "are taken. Kept '1:0.10, 25:0.05, 50:0.01'."),
])
def test_a_bad_link_value_is_said_and_kept_out(state, query, message):
    before = state.settings_dict()
    good = inputs.apply(state, query, text=True, link=True)
    assert good == {} and state.input_error == message
    assert state.settings_dict() == before


def test_the_messages_name_ranges_the_control_accepts():
    """A bound is shown rounded towards the inside of its range, so a number the message
    names is one the control takes (speed and loads have 17-digit bounds in rpm and N)."""
    for name in AppState.control_names():
        p = AppState.param[name]
        if not isinstance(p, param.Number):
            continue
        text = inputs.allowed(p)
        lo, hi = (float(x) for x in re.findall(r"-?[\d.]+(?:e[-+]?\d+)?", text)[:2])
        assert p.bounds[0] <= lo and hi <= p.bounds[1], (name, text)
    assert inputs.allowed(AppState.param.speed_rpm) == "from 0 to 212153 rpm"
    assert inputs.allowed(AppState.param.load_n) == "from -23612.8 to 23612.8 N"


def test_good_link_values_are_set_in_one_update_and_bad_ones_said(state):
    """A link mixing good and bad values: the good ones are set and the point recomputed (with
    param.update, one refused value leaves the others set without any watcher called)."""
    s = AppState(auto_sweep=False, n_rp=300, t_transient=200.0)
    good = inputs.apply(s, {"ric_um": "42", "m": "1000", "tau": "3"}, text=True, link=True)
    assert good == {"ric_um": 42.0, "tau": 3} and (s.ric_um, s.tau, s.m) == (42.0, 3, 5)
    assert type(s.ric_um) is float
    assert s.trajectory.params.ric == 42 / 20 and s.rp.n == 300
    assert s.input_error.startswith("In the link, Dimension m = 1000 is not allowed")
    inputs.apply(s, {"ric_um": 15.0})             # the next accepted input clears the message
    assert s.input_error == ""


@pytest.mark.parametrize("raw, value", [(0.07500000000000001, 0.075), (0.1 + 0.2, 0.3),
                                        (0.0123456789, 0.0123456789)])
def test_a_widgets_numbers_are_rounded_to_twelve_digits(raw, value):
    """A slider's 0.01 + 13·0.005 arrives as 0.07500000000000001: the state (and so the URL)
    gets 0.075. A link's value is taken exactly: the app wrote it from the state."""
    s = AppState(auto_sweep=False, n_rp=300, t_transient=200.0)
    inputs.apply(s, {"rr": raw})
    assert s.rr == value and s.input_error == ""
    assert inputs.to_text(s.param.rr, s.rr) == repr(value)
    inputs.apply(s, {"speed_rpm": "8061.834035598569"}, text=True, link=True)
    assert s.speed_rpm == 8061.834035598569


def test_to_text_is_exact_and_from_text_reads_it_back():
    for name in AppState.control_names():
        p = AppState.param[name]
        v = p.default
        assert inputs.check(AppState, name, inputs.from_text(p, inputs.to_text(p, v))) == v, name
    assert inputs.to_text(AppState.param.ric_um, 40.0) == "40"
    assert inputs.to_text(AppState.param.speed_rpm, AppState.param.speed_rpm.default) == \
        repr(AppState.param.speed_rpm.default)        # exact: the link gives the same point


def test_theiler_window_and_n_are_checked_against_each_other():
    s = AppState(auto_sweep=False, n_rp=300, t_transient=200.0)
    inputs.apply(s, {"theiler": 299})
    assert s.theiler == 299 and s.input_error == ""
    inputs.apply(s, {"n_rp": 200})
    assert s.n_rp == 300 and s.input_error == (
        "RQA length N [vectors] = 200 is not allowed: it must be an integer from 300 to 5000 "
        "vectors (more than Theiler window = 299). Kept 300.")
    # both in one link: each against the other's new value
    inputs.apply(s, {"theiler": "50", "n_rp": "200"}, text=True, link=True)
    assert (s.n_rp, s.theiler, s.input_error) == (200, 50, "")
    inputs.apply(s, {"n_rp": "250", "theiler": "260"}, text=True, link=True)
    assert (s.n_rp, s.theiler) == (250, 50) and s.input_error == (
        "In the link, Theiler window = 260 is not allowed: it must be an integer from 0 to 249 "
        "(N − 1, with RQA length N [vectors] = 250). Kept 50.")


def test_theiler_window_wider_than_n_is_an_error_not_a_clamp():
    """Set from code (not checked by .inputs) the state says so instead of using N − 1."""
    s = AppState(auto_sweep=False, n_rp=300, t_transient=200.0)
    s.theiler = 400
    assert s.point is None and s.error == (
        "Theiler window = 400 leaves no pair of vectors to compare: with RQA length N "
        "[vectors] = 300 it must be at most 299")


# --- one rule for the ranges --------------------------------------------------------------------

_OP, _MODEL, _SIM = field_specs(OperatingPoint), field_specs(ModelParams), field_specs(SimConfig)
_RQA = field_specs(RQASettings)
CORE = {"ric_um": _OP["ric_um"], "speed_rpm": _OP["speed_rpm"], "load_n": _OP["load_x_n"],
        "load_y_n": _OP["load_y_n"], "ecc_um": _OP["ecc_um"], "a_in_um": _OP["a_in_um"],
        "n_in": _OP["n_in"], "a_out_um": _OP["a_out_um"], "n_out": _OP["n_out"],
        "c_constant": _MODEL["c"], "dt": _SIM["dt"], "t_transient": _SIM["t_transient"],
        "tau": _RQA["tau"], "m": _RQA["m"], "rr": field_specs(FixedRecurrenceRate)["rate"],
        "n_rp": field_specs(Preset)["n_rp"], "windows": WINDOWS_SPEC}


def test_every_number_control_takes_the_cores_range():
    """bounds = the core's FieldSpec range, open ends included; where the core has no end
    (m, τ, N) its ui_hi, which the core keeps next to the range; the Theiler window up to
    N − 1 of the largest N. softbounds (a slider's span) lie inside."""
    numbers = [n for n in AppState.control_names() if isinstance(AppState.param[n], param.Number)]
    assert set(numbers) == set(CORE) | {"theiler"}
    for name, spec in CORE.items():
        p = AppState.param[name]
        assert p.bounds == spec.ui_range, name
        assert p.inclusive_bounds == (not spec.lo_open, not spec.hi_open), name
        assert all(math.isfinite(b) for b in p.bounds), name
        if p.softbounds is not None:
            assert p.bounds[0] <= p.softbounds[0] < p.softbounds[1] <= p.bounds[1], name
    for name in ("m", "tau"):
        assert _RQA[name].hi == math.inf and AppState.param[name].bounds[1] == _RQA[name].ui_hi
    assert AppState.param.n_rp.bounds == (100, 5000) == (_SIM["n_samples"].lo, CORE["n_rp"].ui_hi)
    assert AppState.param.theiler.bounds == (0, AppState.param.n_rp.bounds[1] - 1)
    assert (AppState.param.rr.bounds, AppState.param.rr.inclusive_bounds) == ((0, 1),
                                                                              (False, False))


def test_the_core_still_computes_beyond_the_app_limits():
    """ui_hi is a front end's limit, not the core's: RQASettings accepts more."""
    assert RQASettings(m=31, tau=201).tau == 201
    with pytest.raises(ValueError, match="n_rp = 50 is outside"):
        Preset("x", OperatingPoint(), SimConfig(), RQASettings(), 50)


@pytest.mark.parametrize("field, value", [("dt", 1e-300), ("rtol", 1e-2), ("rtol", 1e-5),
                                          ("atol", 1.0)])
def test_settings_that_would_succeed_meaninglessly_are_refused(field, value):
    """Δτ = 1e-300 gave 1500 copies of one instant, rtol = 1e-2 an X″ wrong by tens of percent,
    both with success (docs/model.md §5, why these ranges)."""
    from bearing_app.dynamics.params import SimConfig
    with pytest.raises(ValueError, match=f"SimConfig.{field} = .* outside the allowed range"):
        SimConfig(**{field: value})
