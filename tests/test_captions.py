"""The app's texts without Panel: every expected string is written out from the rule.

bearing_app.ui.captions holds the captions, the RQA table, the notes and the sweep status as
pure functions of plain values; these tests never build the app or import panel.
"""

import math
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from bearing_app.dynamics.params import Bearing
from bearing_app.recurrence.measures import MEASURES
from bearing_app.ui import captions as cap


def test_captions_and_state_load_no_panel_and_no_bokeh():
    code = ("import sys, bearing_app.ui.captions, bearing_app.ui.state\n"
            "print('panel' in sys.modules, 'bokeh' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


@pytest.mark.parametrize("value, text", [
    (None, "—"), (math.nan, "—"), (math.inf, "—"), (-math.inf, "—"),
    (12.0, "12"), (-10.0, "-10"), (299.0, "299"), (10, "10"),     # whole numbers ≥ 10
    (9.0, "9"), (5, "5"), (0.0, "0"),                              # below 10: 4 digits
    (0.123456, "0.1235"), (1234.56, "1235"), (123456.7, "1.235e+05"), (3.25, "3.25"),
    (np.float64(0.5), "0.5"),
])
def test_fmt(value, text):
    assert cap.fmt(value) == text


def test_trace_caption():
    text = cap.trace_caption(ric_um=42.0, classes=("C4",), c=0.02, c_si=531.2, rms=15.7,
                             peak=59.71, no_contact=0.583, n_samples=320, rate_hz=11100.0,
                             window_ms=28.83)
    assert text == ("RIC <b>42 µm</b> (C4) · c̃ = 0.02 (531 N·s/m) · RMS <b>15.7 m/s²</b> · "
                    "peak 59.7 m/s² · no ball in contact 58% of the time · 320 samples at "
                    "11.1 kHz (28.8 ms)")


def test_trace_caption_names_overlapping_classes_or_none():
    kw = dict(c=0.1, c_si=2657.1, rms=1.0, peak=2.0, no_contact=0.0, n_samples=1520,
              rate_hz=222166.7, window_ms=6.84)
    both = cap.trace_caption(ric_um=20.5, classes=("CN", "C3"), **kw)
    assert both.startswith("RIC <b>20.5 µm</b> (CN, C3) · c̃ = 0.1 (2657 N·s/m) · ")
    assert both.endswith("no ball in contact 0% of the time · 1520 samples at 222.2 kHz "
                         "(6.8 ms)")
    assert "(outside C2–C4)" in cap.trace_caption(ric_um=60.0, classes=(), **kw)


def test_trace_facts_of_a_trajectory():
    """RMS and peak over the valid samples only, scaled to m/s²; RIC in µm from ric·x0."""
    b = Bearing()
    tr = SimpleNamespace(n_valid=4, ax=np.array([3.0, -4.0, 0.0, 0.0, 100.0]),
                         params=SimpleNamespace(ric=2.1, c=0.02), config=SimpleNamespace(dt=0.2),
                         contact_loss_fraction=0.25)
    facts = cap.trace_facts(tr, b)
    omega0 = math.sqrt(b.k_b * math.sqrt(b.x0_um * 1e-6) / b.mass_kg)
    a0 = b.x0_um * 1e-6 * omega0 ** 2
    assert facts["ric_um"] == pytest.approx(42.0) and facts["classes"] == ("C4",)
    assert facts["rms"] == pytest.approx(2.5 * a0) and facts["peak"] == pytest.approx(4 * a0)
    assert facts["c"] == 0.02 and facts["c_si"] == pytest.approx(0.02 * b.mass_kg * omega0)
    assert facts["n_samples"] == 4 and facts["no_contact"] == 0.25
    assert facts["rate_hz"] == pytest.approx(omega0 / 0.2)
    assert facts["window_ms"] == pytest.approx(4 * 0.2 / omega0 * 1e3)
    assert cap.trace_facts(None, b) is None
    assert cap.trace_facts(SimpleNamespace(n_valid=0), b) is None
    assert cap.trace_text(None) == "no trajectory"


def test_rp_caption():
    assert cap.rp_caption(300, 0.5986, 0.05001, 0.99024, 0.92616) == (
        "N = 300, ε = 0.5986 (z-scored units), RR = 5.001%, DET = 0.9902, LAM = 0.9262")
    # N ≤ 600 is drawn pair by pair; above, in blocks of ⌈N/600⌉ × ⌈N/600⌉ pairs
    assert cap.rp_caption(600, 1.0, 0.05, 1.0, 1.0) == (
        "N = 600, ε = 1 (z-scored units), RR = 5.000%, DET = 1.0000, LAM = 1.0000")
    assert cap.rp_caption(601, 1.0, 0.05, 1.0, 1.0).endswith(
        " · shown as 2×2-pair blocks (shade = recurrent fraction)")
    assert cap.rp_caption(1500, 2.345678, 0.05, 0.5, 0.25).endswith(
        "ε = 2.346 (z-scored units), RR = 5.000%, DET = 0.5000, LAM = 0.2500 · shown as 3×3-pair "
        "blocks (shade = recurrent fraction)")
    assert cap.rp_text(None, None) == cap.rp_text(SimpleNamespace(n=5), None) == \
        "no recurrence plot"


def test_rp_caption_says_z_scored_only_where_the_convention_z_scores():
    """pyunicorn does not z-score by default: its ε is in the signal's units."""
    from bearing_app.recurrence.settings import RQASettings

    assert cap.rp_caption(300, 0.01458, 0.05, 0.99, 0.98, zscored=False) == (
        "N = 300, ε = 0.01458 (in the signal's units: not z-scored), RR = 5.000%, DET = 0.9900, "
        "LAM = 0.9800")
    assert cap.rp_caption(300, 0.5, 0.05, 0.99, 0.98, zscored=None).startswith(
        "N = 300, ε = 0.5, RR")
    assert [cap.zscored(RQASettings(convention=c, normalize=z)) for c, z in [
        ("crp", None), ("pyunicorn", None), ("crp", False), ("pyunicorn", True)]] == \
        [True, False, False, True]
    assert cap.zscored(None) is None

    class Point(dict):      # an RQAResult's measures by name and its settings
        settings = RQASettings(convention="pyunicorn")

    text = cap.rp_text(SimpleNamespace(n=300, eps=0.01), Point(RR=0.05, DET=0.9, LAM=0.8))
    assert text.startswith("N = 300, ε = 0.01 (in the signal's units: not z-scored), RR = 5")


def test_orbit_caption_explains_why_the_orbit_leaves_the_dashed_circle():
    assert cap.orbit_caption(15.0, 20.712) == (
        "Dashed: the clearance circle, radius RIC = 15 µm; a ball is loaded only where the "
        "shaft centre has moved more than RIC towards it (waviness aside). The orbit reaches "
        "5.71 µm beyond it: the Hertz contact deflection of the loaded balls.")
    assert cap.orbit_caption(42.0, 41.0).endswith("The orbit stays inside it: no ball is loaded.")
    b = Bearing()
    tr = SimpleNamespace(n_valid=3, x=np.array([0.8, 0.9, 0.0]), y=np.array([0.0, 0.1, 0.0]),
                         params=SimpleNamespace(ric=0.75))
    reach = math.hypot(0.9, 0.1) * b.x0_um
    assert cap.orbit_text(tr, b) == cap.orbit_caption(0.75 * b.x0_um, reach)
    assert cap.orbit_text(None, b) == ""


def test_ric_note_says_when_the_ric_is_outside_the_sweep():
    assert cap.ric_note(15.0, 20.0, ("CN",), (1.0, 50.0)) == "ric = RIC/x0 = 0.750 · class CN"
    assert cap.ric_note(80.0, 20.0, (), (1.0, 50.0)) == (
        "ric = RIC/x0 = 4.000 · class — · outside the sweep's 1–50 µm: no marker on its curves")
    assert cap.ric_note(0.5, 20.0, ("C2",), (1.0, 50.0)).endswith("outside the sweep's 1–50 µm: "
                                                                  "no marker on its curves")


MEANINGS = ["recurrence rate", "determinism", "mean diagonal line length",
            "longest diagonal line", "entropy of diagonal lengths", "laminarity", "trapping time",
            "longest vertical line", "recurrence time, 1st type", "recurrence time, 2nd type",
            "recurrence time entropy", "clustering coefficient", "transitivity"]


def _table(values):
    names = ["RR", "DET", "L", "Lmax", "ENTR", "LAM", "TT", "Vmax", "T1", "T2", "RTE", "Clust",
             "Trans"]
    head = "".join(f"<th title='{d}' style='padding:0 8px'>{k}</th>"
                   for k, d in zip(names, MEANINGS))
    vals = "".join(f"<td style='padding:0 8px;text-align:center'>{v}</td>" for v in values)
    return ("<table style='font-size:13px;border-collapse:collapse'>"
            f"<tr>{head}</tr><tr>{vals}</tr></table>")


def test_rqa_table_lists_the_13_measures_with_their_meaning():
    assert list(cap.MEASURE_INFO) == list(MEASURES)
    values = dict(zip(MEASURES, [0.05, 0.9876543, 12.0, 299.0, math.nan, 1.0, 3.25, 10.0, 9.5,
                                 123.456, 0.0, 0.61234, 0.7]))
    shown = ["0.05", "0.9877", "12", "299", "—", "1", "3.25", "10", "9.5", "123.5", "0",
             "0.6123", "0.7"]
    assert cap.rqa_table_html(values) == _table(shown)
    assert cap.rqa_table_html(None) == _table(["—"] * 13)
    assert cap.rqa_rows(values)[1] == ("DET", "0.9877", "determinism")


def test_notes_under_the_controls():
    assert cap.law_note("stepped law", 0.07, 1860.4) == \
        "this point: stepped law → c̃ = 0.07 (1860 N·s/m)"
    assert cap.error_text("bad") == "<span style='color:#b00'>bad</span>"
    assert cap.ric_note(15.0, 20.0, ("CN",)) == "ric = RIC/x0 = 0.750 · class CN"
    assert cap.ric_note(55.0, 20.0, ()) == "ric = RIC/x0 = 2.750 · class —"
    assert cap.constant_note(0.5, 123.4) == "constant law: c = c̃·m·ω0 = 61.7 N·s/m"
    assert cap.delay_note(3, 0.2, 2000.0) == "delay = τ·Δτ = 0.6 time units = 0.3 ms"
    # in plain words (projector mode): no symbol, no model time
    assert cap.delay_note(3, 0.2, 2000.0, plain=True) == "delay = 3 samples = 0.3 ms"
    assert cap.ric_note(15.0, 20.0, ("CN",), plain=True) == (
        "clearance in model units (RIC ÷ length scale) = 0.750 · class CN")
    assert cap.speed_note(6000.0, 0.38) == "ω̃ = Ω/ω0 = 0.3800 · shaft 100.0 Hz"
    assert cap.load_note(118.0, 200.0, 117.3276) == \
        "fx = W_x/F0 = 0.5900 (rotor weight ≈ 117 N)"
    assert cap.ecc_note(2.0, 20.0) == "ecc = e/x0 = 0.100"
    assert cap.sampling_note(11100.0, 1500, 0.2, 2000.0) == \
        "sampling 11.1 kHz · RQA window 150.0 ms"
    assert cap.transient_note(1000.0, 2000.0) == "= 500 ms integrated and discarded"


def test_speed_warning_only_above_the_limit():
    assert cap.speed_warning(9000.4, 8500.0) == \
        "9000 rpm exceeds the 6309's limiting speed of 8500 rpm (SKF catalogue)."
    assert cap.speed_warning(8500.0, 8500.0) == ""
    assert cap.speed_warning(100.0, 8500.0) == ""


def test_sweep_status():
    assert cap.sweep_status(True, 0.5, "boom") == \
        "<span style='color:#b00'>Sweep failed: boom</span>"          # a failure first
    assert cap.sweep_status(True, 0.456) == "computing the sweep… 46%"
    assert cap.sweep_status(True, 0.456, "", 100, 98, ("constant",)) == \
        "computing the sweep… 46%"                                  # then the progress
    assert cap.sweep_status(False, 0.0) == "no sweep yet"
    assert cap.sweep_status(False, 1.0, "", 100, 98, ("constant", "stepped")) == (
        "100 points (98 succeeded), laws: constant, stepped; the dashed line marks the "
        "current RIC")


def test_pending_changes_name_the_controls_without_units():
    labels = {"tau": "Delay τ [samples]", "metric": "Norm", "rr": "Target recurrence rate"}
    changes = {"tau": (5, 6), "metric": ("euclidean", "max"), "rr": (0.05, 0.08)}
    assert cap.pending_changes(changes, labels) == \
        "Delay τ = 6, Norm = max, Target recurrence rate = 0.08"
    assert cap.pending_changes({}, labels) == ""


def test_sweep_status_while_the_curves_are_stale():
    assert cap.sweep_status(True, 0.4, "", 8, 8, ("constant", "stepped"),
                            pending="Delay τ = 6") == \
        "recomputing for Delay τ = 6 … 40% — the dimmed curves are for the previous settings"
    failed = cap.sweep_status(False, 0.0, "bad table", 8, 8, ("constant",), pending="Norm = max")
    assert "Sweep failed: bad table — the dimmed curves are for the previous settings" in failed
    # no result yet: nothing is dimmed, nothing is pending
    assert cap.sweep_status(True, 0.25) == "computing the sweep… 25%"
