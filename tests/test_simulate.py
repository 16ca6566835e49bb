"""The simulator against independent references (docs/model.md §3, §5).

* scipy's DOP853 at rtol 1e-12 on the equations written straight from docs/model.md (tests/naive.py),
* a linear case with a closed-form solution (no ball ever touches),
* tolerance proportionality and step counts of a 5th-order method,
* determinism, failure statuses, bad input, numba's on-disk cache.
"""

import hashlib
import math
import subprocess
import sys

import numpy as np
import pytest

import bearing_app as ba
import naive
from bearing_app.dynamics.frequencies import characteristic_frequencies_dimless
from bearing_app.dynamics.model import P_C, ball_table, contact_deflections, pack
from bearing_app.dynamics.integrator import STATUS_DIVERGED, STATUS_MAX_STEPS, _run

# Parameter sets for the reference comparison: each has contact and, except the first, loss of
# contact inside the compared window (checked below, so the cases keep testing what they claim).
CASES = {
    "default": (ba.ModelParams(), 30.0),
    "contact-loss": (ba.ModelParams(omega=0.4, ric=2.5, fx=0.01, ecc=0.1), 40.0),
    "waviness": (ba.ModelParams(a_in=0.05, n_in=9, a_out=0.03, n_out=10), 30.0),
    "y-load": (ba.ModelParams(fx=0.05, fy=0.05, ric=1.2), 30.0),
    "fast-large-ric": (ba.ModelParams(omega=2.0, ric=2.1, fx=0.05), 30.0),
    # a drifting clearance: ric(τ) = 0.7 + 0.01·τ, 1.0 to 1.1 over the window
    "ric-ramp": (ba.ModelParams(ric=0.7, ric_rate=0.01, fx=0.02, omega=0.4), 30.0),
}
N_REF = 1000


@pytest.fixture(scope="module")
def references():
    out = {}
    for name, (p, t_tr) in CASES.items():
        out[name] = naive.reference_trajectory(p, t_tr, 0.01, N_REF)
    return out


def _rel(a, ref):
    return np.max(np.abs(a - ref)) / np.max(np.abs(ref))


@pytest.mark.parametrize("name", CASES)
def test_matches_dop853_at_tight_tolerance(name, references):
    p, t_tr = CASES[name]
    t, state, ax_ref, ay_ref = references[name]
    tr = ba.simulate(p, ba.SimConfig(t_transient=t_tr, n_samples=N_REF, rtol=1e-11, atol=1e-14))
    assert tr.success, tr.message
    np.testing.assert_array_equal(tr.t, t)
    assert _rel(tr.ax, ax_ref) <= 1e-6
    assert _rel(tr.ay, ay_ref) <= 1e-6
    for k, comp in enumerate((tr.x, tr.y, tr.vx, tr.vy)):
        assert _rel(comp, state[k]) <= 1e-6
    contacts = np.array([naive.contact_count(p, tt, xx, yy) for tt, xx, yy in zip(t, *state[:2])])
    # contact counts equal the reference except possibly at a ball's switching instant
    assert np.mean(tr.contacts == contacts) >= 0.99
    if name != "default":
        assert np.any(tr.contacts == 0) and np.any(tr.contacts > 0)


@pytest.mark.parametrize("name", CASES)
def test_default_tolerances_reach_1e_6(name, references):
    p, t_tr = CASES[name]
    _, _, ax_ref, _ = references[name]
    tr = ba.simulate(p, ba.SimConfig(t_transient=t_tr, n_samples=N_REF))
    assert _rel(tr.ax, ax_ref) <= 1e-6


def test_ax_is_the_right_hand_side_at_each_sample():
    p = CASES["waviness"][0]
    tr = ba.simulate(p, ba.SimConfig(t_transient=50.0, n_samples=300))
    rhs = np.array([naive.model_rhs(t, (x, y, vx, vy), p)
                    for t, x, y, vx, vy in zip(tr.t, tr.x, tr.y, tr.vx, tr.vy)])
    np.testing.assert_allclose(tr.ax, rhs[:, 2], rtol=0, atol=1e-13 * np.max(np.abs(rhs[:, 2])))
    np.testing.assert_allclose(tr.ay, rhs[:, 3], rtol=0, atol=1e-13 * np.max(np.abs(rhs[:, 3])))


# --- a linear case in closed form --------------------------------------------------------------
# ric = 5 (100 µm) and no static load: the shaft never reaches a ball, so
# X″ + c X′ = a cos ωτ,  Y″ + c Y′ = a sin ωτ,  a = ecc ω², from rest.
LIN = ba.ModelParams(ric=5.0, fx=0.0, fy=0.0, ecc=0.5, omega=1.0, c=0.5)


def _linear_exact(t, p=LIN):
    a, c, w = p.ecc * p.omega ** 2, p.c, p.omega
    k = a / (c * c + w * w)
    e = np.exp(-c * t)
    vx = k * (c * np.cos(w * t) + w * np.sin(w * t) - c * e)
    x = k * ((c / w) * np.sin(w * t) + 1.0 - np.cos(w * t) + e - 1.0)
    vy = k * (c * np.sin(w * t) - w * np.cos(w * t) + w * e)
    y = k * ((c / w) * (1.0 - np.cos(w * t)) - np.sin(w * t) + (w / c) * (1.0 - e))
    ax = a * np.cos(w * t) - c * vx
    ay = a * np.sin(w * t) - c * vy
    return x, y, vx, vy, ax, ay


def test_linear_case_against_closed_form():
    tr = ba.simulate(LIN, ba.SimConfig(t_transient=0.0, n_samples=3000, dt=0.01,
                                       rtol=1e-12, atol=1e-15))
    assert tr.success and np.all(tr.contacts == 0)
    for got, exact in zip((tr.x, tr.y, tr.vx, tr.vy, tr.ax, tr.ay), _linear_exact(tr.t)):
        assert np.max(np.abs(got - exact)) <= 1e-10


def test_tolerance_proportionality_of_a_fifth_order_method():
    """Global error ∝ tol and steps ∝ tol^(−1/5): the signature of an order-5 pair."""
    rtols = np.array([1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11])
    errs, steps = [], []
    for r in rtols:
        tr = ba.simulate(LIN, ba.SimConfig(t_transient=0.0, n_samples=2000, dt=0.01,
                                           rtol=r, atol=r * 1e-3))
        x, *_ = _linear_exact(tr.t)
        errs.append(np.max(np.abs(tr.x - x)))
        steps.append(tr.n_steps + tr.n_rejected)
    assert np.all(np.diff(errs) < 0), errs
    err_slope = np.polyfit(np.log10(rtols), np.log10(errs), 1)[0]
    step_slope = np.polyfit(np.log10(rtols), np.log10(steps), 1)[0]
    assert 0.8 <= err_slope <= 1.2, err_slope
    assert -0.25 <= step_slope <= -0.15, step_slope


def test_error_falls_with_tolerance_with_contacts(references):
    p, t_tr = CASES["default"]
    _, _, ax_ref, _ = references["default"]
    errs = [_rel(ba.simulate(p, ba.SimConfig(t_transient=t_tr, n_samples=N_REF, rtol=r,
                                             atol=r * 1e-3)).ax, ax_ref)
            for r in (1e-6, 1e-8, 1e-10)]
    assert errs[0] > 10 * errs[1] > 100 * errs[2], errs


def test_sample_grid_and_read_only_arrays():
    cfg = ba.SimConfig(t_transient=12.5, n_samples=200, dt=0.05)
    tr = ba.simulate(ba.ModelParams(), cfg)
    np.testing.assert_array_equal(tr.t, 12.5 + np.arange(200) * 0.05)
    assert tr.t[-1] == cfg.t_end
    for a in tr.arrays().values():
        assert not a.flags.writeable
    with pytest.raises(ValueError):
        tr.ax[0] = 1.0


def test_no_transient_starts_at_rest():
    tr = ba.simulate(ba.ModelParams(), ba.SimConfig(t_transient=0.0, n_samples=100))
    assert tr.t[0] == 0.0 and tr.x[0] == tr.y[0] == tr.vx[0] == tr.vy[0] == 0.0
    p = ba.ModelParams()
    assert tr.ax[0] == pytest.approx(p.fx + p.ecc * p.omega ** 2)


def test_two_runs_are_identical():
    p = CASES["waviness"][0]
    a, b = ba.simulate(p), ba.simulate(p)
    for k, v in a.arrays().items():
        np.testing.assert_array_equal(v, b.arrays()[k])
    assert (a.n_rhs, a.n_steps, a.n_rejected) == (b.n_rhs, b.n_steps, b.n_rejected)


def test_identical_across_processes():
    code = ("import hashlib, bearing_app as ba; tr = ba.simulate(ba.ModelParams(ric=2.1)); "
            "print(hashlib.sha256(tr.ax.tobytes()).hexdigest())")
    here = ba.simulate(ba.ModelParams(ric=2.1))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == hashlib.sha256(here.ax.tobytes()).hexdigest()


def test_step_budget_exhausted_returns_failure_not_exception():
    tr = ba.simulate(ba.ModelParams(), ba.SimConfig(max_steps=500))
    assert not tr.success and tr.status == STATUS_MAX_STEPS
    assert "max_steps" in tr.message and "0 of 1500 samples" in tr.message
    assert tr.n_steps + tr.n_rejected == 500
    assert np.all(np.isnan(tr.ax)) and np.all(tr.contacts == -1)


def test_budget_running_out_mid_window_keeps_the_samples_reached():
    full = ba.simulate(ba.ModelParams(), ba.SimConfig(t_transient=10.0, n_samples=1000))
    budget = full.n_steps + full.n_rejected - 20
    tr = ba.simulate(ba.ModelParams(), ba.SimConfig(t_transient=10.0, n_samples=1000,
                                                    max_steps=budget))
    assert not tr.success and 0 < tr.n_valid < 1000
    np.testing.assert_array_equal(tr.ax[:tr.n_valid], full.ax[:tr.n_valid])
    assert np.all(np.isnan(tr.ax[tr.n_valid:]))


def test_divergence_is_reported_quickly():
    """Negative damping (impossible through ModelParams) makes the kernel diverge."""
    p = ba.ModelParams(ric=5.0, fx=0.0, ecc=0.5, omega=1.0)
    packed = pack(p)
    packed[P_C] = -1.0
    out, contacts, status, k, n_rhs, n_acc, n_rej = _run(packed, ball_table(p),
                                                         ba.SimConfig(t_transient=100.0))
    assert status == STATUS_DIVERGED
    assert k == 0 and np.all(np.isnan(out))
    assert n_acc + n_rej < ba.SimConfig().max_steps  # stopped by the guard, not by the budget


@pytest.mark.parametrize("bad", ["x", 3, {"ric": 1.0}])
def test_simulate_rejects_wrong_types(bad):
    with pytest.raises(ValueError, match="params must be a ModelParams"):
        ba.simulate(bad)
    with pytest.raises(ValueError, match="config must be a SimConfig"):
        ba.simulate(ba.ModelParams(), bad)


def test_kernel_loaded_from_numba_cache_in_a_fresh_process():
    ba.simulate()  # make sure the cache is populated
    code = ("from bearing_app.dynamics.integrator import _dopri5; st = _dopri5.stats; "
            "print(sum(st.cache_hits.values()), sum(st.cache_misses.values()))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    hits, misses = map(int, out.stdout.split())
    assert hits == 1 and misses == 0


def test_characteristic_frequencies_of_the_6309():
    f = ba.characteristic_frequencies(1800.0)  # 30 Hz shaft
    g = 17.462 / 72.5
    assert f.shaft == 30.0
    assert f.ftf == pytest.approx(30.0 * (1 - g) / 2, rel=1e-15)
    assert f.bpfo == pytest.approx(8 * 30.0 * (1 - g) / 2, rel=1e-15)
    assert f.bpfi == pytest.approx(4 * 30.0 * (1 + g), rel=1e-15)
    assert f.bsf == pytest.approx(30.0 * 72.5 / (2 * 17.462) * (1 - g * g), rel=1e-15)
    # per shaft revolution: the familiar 6309 factors FTF 0.380, BPFO 3.04, BPFI 4.96, BSF 1.96
    assert (f.ftf / 30, f.bpfo / 30, f.bpfi / 30, f.bsf / 30) == pytest.approx(
        (0.380, 3.037, 4.963, 1.956), abs=1e-3)
    d = characteristic_frequencies_dimless(ba.ModelParams())
    omega0 = ba.scales().omega0
    f_def = ba.characteristic_frequencies(ba.to_physical(ba.ModelParams()).speed_rpm)
    assert d.bpfo * omega0 == pytest.approx(f_def.bpfo, rel=1e-12)
    assert math.isclose(d.shaft, ba.ModelParams().omega / (2 * math.pi))


def test_public_accel_reproduces_the_sampled_accelerations():
    from bearing_app.dynamics.model import accel
    p = CASES["waviness"][0]
    tr = ba.simulate(p, ba.SimConfig(t_transient=50.0, n_samples=200))
    ax, ay, nc = accel(p, tr.t, tr.x, tr.y, tr.vx, tr.vy)
    np.testing.assert_allclose(ax, tr.ax, rtol=0, atol=1e-14 * np.max(np.abs(tr.ax)))
    np.testing.assert_allclose(ay, tr.ay, rtol=0, atol=1e-14 * np.max(np.abs(tr.ay)))
    np.testing.assert_array_equal(nc, tr.contacts)


def test_trace_table_has_both_units():
    tr = ba.simulate(ba.ModelParams(), ba.SimConfig(t_transient=10.0, n_samples=100))
    t = tr.table()
    assert list(t) == ["t", "t_s", "x", "x_um", "y", "y_um", "ax", "ax_m_s2", "ay", "ay_m_s2",
                       "contacts"]
    s = ba.scales()
    np.testing.assert_allclose(t["ax_m_s2"], np.asarray(tr.ax) * s.a0, rtol=1e-15)
    np.testing.assert_allclose(t["t_s"], np.asarray(tr.t) / s.omega0, rtol=1e-15)
    np.testing.assert_allclose(t["x_um"], np.asarray(tr.x) * 20.0, rtol=1e-15)


def test_fixed_clearance_takes_the_ramp_free_path_bit_for_bit():
    """A ramp too small to move ric by one ulp goes through the ramp's arithmetic and must give
    the fixed-clearance run bit for bit: the ramp adds nothing but ric_rate·τ."""
    p = ba.ModelParams(ric=2.1)
    cfg = ba.SimConfig(dt=0.2, n_samples=500, t_transient=200.0)
    a, b = ba.simulate(p, cfg), ba.simulate(p.replace(ric_rate=1e-300), cfg)
    for k, v in a.arrays().items():
        np.testing.assert_array_equal(v, b.arrays()[k])
    assert (a.n_rhs, a.n_steps) == (b.n_rhs, b.n_steps)


def test_ramp_moves_the_contact_deflections_with_time():
    p = ba.ModelParams(ric=1.0, ric_rate=0.002)
    d0 = contact_deflections(p, 0.0, 0.5, 0.0)
    d1 = contact_deflections(p, 100.0, 0.5, 0.0)
    # ψ moves with time too; the mean over the balls of X cos ψ is 0 for Z = 8 at X only
    assert np.mean(d0) - np.mean(d1) == pytest.approx(0.2, abs=1e-12)


def test_ramp_in_engineering_units():
    s = ba.scales()
    op = ba.OperatingPoint(ric_um=20.0, ric_rate_um_s=10.0)
    p = ba.to_model(op)
    assert p.ric_rate == pytest.approx(10.0 / (20.0 * s.omega0), rel=1e-14)
    assert ba.to_physical(p).ric_rate_um_s == pytest.approx(10.0, rel=1e-12)
    with pytest.raises(ValueError, match="ric_rate"):
        ba.ModelParams(ric_rate=0.02)
