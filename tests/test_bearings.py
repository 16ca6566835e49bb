"""The bearing table and ISO 5753-1 clearance classes (bearing_app.study.bearings)."""

import pytest

import bearing_app as ba
from bearing_app.study.bearings import BEARINGS, ISO_5753_1, bearing_type, iso_clearance_classes
from bearing_app.study.classes import CLEARANCE_CLASSES


def test_the_6309_row_is_the_papers_table_ii():
    """Two independent sources: ISO 5753-1 at d = 45 mm and the paper's Table II."""
    iso = iso_clearance_classes(45.0)
    assert [(c.name, c.lo_um, c.hi_um) for c in iso] == [
        (c.name, c.lo_um, c.hi_um) for c in CLEARANCE_CLASSES]
    assert BEARINGS["6309"].classes == iso


def test_rows_are_contiguous_and_classes_overlap_upwards():
    for (lo, hi, row), (lo2, _, _) in zip(ISO_5753_1, ISO_5753_1[1:]):
        assert hi == lo2 and lo < hi
    for _, _, row in ISO_5753_1:
        groups = list(row.values())
        for (a_lo, a_hi), (b_lo, b_hi) in zip(groups, groups[1:]):
            assert a_lo < b_lo < a_hi < b_hi          # each group overlaps the next, moved up


def test_bore_bounds_are_over_and_including():
    assert iso_clearance_classes(30.0)[1].hi_um == 20       # 24 < 30 ≤ 30
    assert iso_clearance_classes(30.5)[1].hi_um == 20       # 30 < d ≤ 40
    assert iso_clearance_classes(40.0)[2].lo_um == 15
    with pytest.raises(ValueError, match="bore_mm = 200 is outside"):
        iso_clearance_classes(200.0)


def test_geometry_in_mm_and_the_model():
    b = bearing_type("6205")
    assert b.ball_diameter_mm == pytest.approx(7.94, abs=0.005)
    assert b.pitch_diameter_mm == pytest.approx(39.04, abs=0.005)
    assert b.classes[1].name == "CN" and (b.classes[1].lo_um, b.classes[1].hi_um) == (5, 20)
    with pytest.raises(ValueError, match="k_b and mass_kg must be given for the 6205"):
        b.model()
    m = b.model(k_b=8e9, mass_kg=5.0)
    assert m.z == 9 and m.gamma == pytest.approx(0.3126 / 1.537)
    assert bearing_type("6309").model() == ba.Bearing()
    with pytest.raises(ValueError, match="bearing = '9999' is not one of 6309"):
        bearing_type("9999")


def test_6206_and_6305_have_their_iso_classes_and_ask_for_their_geometry():
    """Both bores lie in ISO 5753-1's 24 < d ≤ 30 mm row (CN 5–20 µm, C3 13–28 µm)."""
    for name, bore in (("6206", 30.0), ("6305", 25.0)):
        b = bearing_type(name)
        assert b.bore_mm == bore and not b.modelled
        assert [(c.name, c.lo_um, c.hi_um) for c in b.classes] == [
            ("C2", 1, 11), ("CN", 5, 20), ("C3", 13, 28), ("C4", 23, 41)]
        with pytest.raises(ValueError, match=f"z, ball_diameter_mm, pitch_diameter_mm must be "
                                             f"given for the {name}"):
            b.model()
    own = bearing_type("6206").given(z=9, ball_diameter_mm=9.5, pitch_diameter_mm=46.0,
                                     k_b=8e9, mass_kg=5.0)
    assert own.modelled and own.model().gamma == pytest.approx(9.5 / 46.0)
    assert "given by the user" in own.source and own.classes == bearing_type("6206").classes
    with pytest.raises(ValueError, match="z = 2"):
        bearing_type("6206").given(z=2)
    with pytest.raises(ValueError, match="colour is not a bearing setting"):
        bearing_type("6206").given(colour=1)
