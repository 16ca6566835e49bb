"""Damping laws c̃(RIC) (docs/model.md §4), checked against the table's formulas written out here."""

import math

import numpy as np
import pytest

import bearing_app as ba
from bearing_app.dynamics.damping import LAW_CODES, as_law, damping_law

RICS = np.concatenate([np.arange(0.0, 50.5, 0.25), [4.999999, 5.0, 44.99999, 45.0, 50.0]])


def stepped_formula(r):  # "c̃ = max(0.01, 0.10 − 0.01·⌊RIC/5⌋)"
    return max(0.01, round(0.10 - 0.01 * math.floor(r / 5.0), 12))


def linear_formula(r):  # "c̃ = 0.10 − 0.09·(RIC − 1)/49, clamped to [0.01, 0.10]"
    return min(0.10, max(0.01, 0.10 - 0.09 * (r - 1.0) / 49.0))


@pytest.mark.parametrize("r", RICS)
def test_laws_follow_model_md(r):
    assert ba.c_tilde("constant", r) == 0.01
    assert ba.c_tilde("stepped", r) == stepped_formula(r)
    assert ba.c_tilde("linear", r) == pytest.approx(linear_formula(r), rel=1e-14)


@pytest.mark.parametrize("r, c", [(0.0, 0.10), (4.99, 0.10), (5.0, 0.09), (12.0, 0.08),
                                  (15.0, 0.07), (42.0, 0.02), (45.0, 0.01), (50.0, 0.01)])
def test_stepped_values_as_printed(r, c):
    assert ba.c_tilde("stepped", r) == c  # exact: 0.10 − 9·0.01 is 0.01, not 0.010000000000000009


def test_variable_is_the_stepped_law():
    assert damping_law("variable") == ba.SteppedDamping()


def test_table_law_interpolates_and_holds_the_ends():
    law = ba.TableDamping(ric_um=(5.0, 15.0, 40.0), c_values=(0.08, 0.04, 0.02))
    assert law.c(0.0) == 0.08 and law.c(5.0) == 0.08
    assert law.c(10.0) == pytest.approx(0.06, rel=1e-15)
    assert law.c(27.5) == pytest.approx(0.03, rel=1e-15)
    assert law.c(40.0) == 0.02 and law.c(80.0) == 0.02
    assert ba.TableDamping(ric_um=(3.0,), c_values=(0.05,)).c(30.0) == 0.05


def test_curve_equals_pointwise_values():
    for name in ("constant", "stepped", "linear", "table"):
        law = as_law(name)
        np.testing.assert_array_equal(law.curve(RICS), [law.c(r) for r in RICS])
        assert law.code == LAW_CODES[name]


def test_parametrised_laws():
    assert ba.ConstantDamping(0.05).c(33.0) == 0.05
    law = ba.SteppedDamping(c_max=0.2, step=0.02, width_um=10.0, c_min=0.04)
    assert [law.c(r) for r in (0, 10, 20, 50, 90)] == [0.2, 0.18, 0.16, 0.1, 0.04]
    lin = ba.LinearDamping(c_start=0.02, c_end=0.08, ric_start_um=10.0, ric_end_um=30.0)
    assert (lin.c(0.0), lin.c(20.0), lin.c(40.0)) == (0.02, pytest.approx(0.05), 0.08)


@pytest.mark.parametrize("make, fragment", [
    (lambda: damping_law("quadratic"), "damping law = 'quadratic' is not one of"),
    (lambda: as_law(3), "must be a law name"),
    (lambda: ba.c_tilde("stepped", -1.0), "ric_um = -1 is outside the allowed range [0, 10000]"),
    (lambda: ba.c_tilde("stepped", float("nan")), "ric_um = nan must be finite"),
    (lambda: ba.ConstantDamping(-0.1), "ConstantDamping.value = -0.1 is outside"),
    (lambda: ba.SteppedDamping(width_um=0.0), "SteppedDamping.width_um = 0 is outside"),
    (lambda: ba.SteppedDamping(c_min=0.5), "must not exceed"),
    (lambda: ba.LinearDamping(ric_start_um=30.0, ric_end_um=10.0), "must be greater"),
    (lambda: ba.TableDamping(ric_um=(5.0, 5.0), c_values=(0.1, 0.2)), "strictly increasing"),
    (lambda: ba.TableDamping(ric_um=(5.0, 6.0), c_values=(0.1,)), "as many c_values"),
    (lambda: as_law("stepped").curve([1.0, -2.0]), "ric_um must be a 1-D array"),
])
def test_bad_laws_are_rejected(make, fragment):
    with pytest.raises(ValueError) as e:
        make()
    assert fragment in str(e.value)


def test_to_model_with_a_law_uses_the_clearance():
    p = ba.to_model(ba.OperatingPoint(ric_um=42.0), damping="stepped")
    assert p.c == 0.02 and p.ric == 2.1


@pytest.mark.parametrize("law", [ba.ConstantDamping(0.03), ba.SteppedDamping(), ba.LinearDamping(),
                                 ba.TableDamping(ric_um=(2.0, 9.0), c_values=(0.05, 0.02))])
def test_law_dict_round_trip(law):
    import json

    from bearing_app.dynamics.damping import law_from_dict
    d = json.loads(json.dumps(law.to_dict()))
    assert law_from_dict(d) == law and d["name"] == law.name


def test_curve_accepts_read_only_arrays():
    r = np.linspace(0.0, 50.0, 11)
    r.setflags(write=False)                      # e.g. a cached sweep column
    np.testing.assert_array_equal(as_law("stepped").curve(r), [as_law("stepped").c(x) for x in r])
