"""The stroboscopic section against scipy's dense output and against cases with a known answer
(docs/model.md §8)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import bearing_app as ba
import naive
from bearing_app.dynamics.poincare import classify_section, count_distinct, simulate_with_section

# Contact and contact loss inside the compared revolutions (as the simulator's reference cases).
CASES = {
    "default": ba.ModelParams(),
    "contact-loss": ba.ModelParams(omega=0.4, ric=2.5, fx=0.01, ecc=0.1),
    "fast-large-ric": ba.ModelParams(omega=2.0, ric=2.1, fx=0.05),
}


def _scipy_section(p, t_transient, n):
    """DOP853 at rtol 1e-12 on the equations of docs/model.md, read off its dense output.
    Four revolutions: the impacting motion separates two integrations exponentially (at the
    default point the difference grows from 1e-9 to 2e-6 in six revolutions)."""
    t_k = t_transient + 2.0 * math.pi / p.omega * np.arange(n)
    sol = solve_ivp(naive.model_rhs, (0.0, t_k[-1]), [0.0, 0.0, 0.0, 0.0], method="DOP853",
                    rtol=1e-12, atol=1e-14, dense_output=True, args=(p,))
    assert sol.success, sol.message
    return t_k, sol.sol(t_k)


@pytest.mark.parametrize("name", CASES)
def test_section_matches_scipy_dense_output(name):
    p = CASES[name]
    t_k, ref = _scipy_section(p, 30.0, 4)
    sec = ba.poincare_section(p, ba.SimConfig(t_transient=30.0, rtol=1e-11, atol=1e-14), 4)
    assert sec.success, sec.message
    np.testing.assert_allclose(sec.t, t_k, rtol=0, atol=1e-12)
    for k, comp in enumerate((sec.x, sec.y, sec.vx, sec.vy)):
        scale = np.max(np.abs(ref[k]))
        assert np.max(np.abs(comp - ref[k])) <= 1e-6 * scale, (name, k)


def test_section_points_are_the_trajectory_at_those_instants():
    """A regular run whose sampling step is the shaft period gives the same points."""
    p = ba.ModelParams(omega=0.7)   # period 8.98: inside SimConfig's dt range (0, 10]
    cfg = ba.SimConfig(t_transient=50.0, dt=2 * math.pi / 0.7, n_samples=100)
    tr = ba.simulate(p, cfg)
    sec = ba.poincare_section(p, cfg, 100)
    np.testing.assert_array_equal(sec.x, tr.x)
    np.testing.assert_array_equal(sec.y, tr.y)


ONE_PASS = [   # (params, config, revolutions): the section ends after, before, with the samples
    (ba.ModelParams(), ba.SimConfig(t_transient=200.0, dt=0.2, n_samples=1520), 32),
    (ba.ModelParams(omega=2.0, ric=2.1, fx=0.05), ba.SimConfig(t_transient=200.0, dt=0.2), 16),
    (ba.ModelParams(omega=0.4, ric=2.5, fx=0.01, ecc=0.1), ba.SimConfig(t_transient=50.0), 200),
    (ba.ModelParams(omega=0.7), ba.SimConfig(t_transient=50.0, dt=2 * math.pi / 0.7,
                                             n_samples=100), 100),
    (ba.ModelParams(), ba.SimConfig(t_transient=0.0, dt=0.5, n_samples=100), 1),
    (ba.ModelParams(), ba.SimConfig(t_transient=0.0, dt=0.5, n_samples=100), 20),
    (ba.ModelParams(), ba.SimConfig(t_transient=200.0, max_steps=3000), 50),    # both fail
    (ba.ModelParams(), ba.SimConfig(t_transient=100.0, dt=0.2, n_samples=1000,
                                    max_steps=12000), 60),      # only the longer one fails
]


@pytest.mark.parametrize("p, cfg, n", ONE_PASS)
def test_one_pass_equals_the_two_runs_bit_for_bit(p, cfg, n):
    """The samples and the section of one run are those of simulate and poincare_section,
    every bit, the statistics and messages included."""
    tr, sec = simulate_with_section(p, cfg, n)
    ref_tr, ref_sec = ba.simulate(p, cfg), ba.poincare_section(p, cfg, n)
    for k in ("x", "y", "vx", "vy", "ax", "ay", "contacts"):
        np.testing.assert_array_equal(getattr(tr, k), getattr(ref_tr, k), err_msg=k)
    for k in ("success", "message", "n_valid", "n_rhs", "n_steps", "n_rejected"):
        assert getattr(tr, k) == getattr(ref_tr, k), k
    for k in ("t", "x", "y", "vx", "vy"):
        np.testing.assert_array_equal(getattr(sec, k), getattr(ref_sec, k), err_msg=k)
    assert (sec.success, sec.message, sec.n_valid) == (ref_sec.success, ref_sec.message,
                                                       ref_sec.n_valid)


def test_one_pass_cases_cover_what_they_claim():
    ends = [(cfg.t_end, cfg.t_transient + (n - 1) * 2 * math.pi / p.omega)
            for p, cfg, n in ONE_PASS]
    assert any(a < b for a, b in ends) and any(a > b for a, b in ends)
    assert any(math.isclose(a, b) for a, b in ends)
    ok = [(ba.simulate(p, c).success, ba.poincare_section(p, c, n).success)
          for p, c, n in ONE_PASS[-2:]]
    assert ok[0] == (False, False) and ok[1][0] != ok[1][1]


def test_free_shaft_is_period_one():
    """No load, clearance far larger than the unbalance orbit: no ball ever touches, the motion
    is the linear forced response X″ = ecc ω̃² cos ω̃τ − c̃X′, which is period-1 once the free
    velocity has decayed (e^(−c̃τ))."""
    p = ba.ModelParams(fx=0.0, ric=5.0, ecc=0.1, c=0.05)
    sec = ba.poincare_section(p, ba.SimConfig(t_transient=500.0), 50)
    pts = np.c_[sec.x, sec.y]
    assert count_distinct(pts, 1e-6) == 1
    # steady state X′ = ecc ω̃² (c̃ cos φ + ω̃ sin φ)/(ω̃² + c̃²), φ = ω̃τ = ω̃τ_transient (mod 2π)
    w, c, phi = p.omega, p.c, p.omega * 500.0
    expected = p.ecc * w ** 2 * (c * math.cos(phi) + w * math.sin(phi)) / (w ** 2 + c ** 2)
    assert sec.vx[-1] == pytest.approx(expected, rel=1e-6)
    assert classify_section(pts, 1e-6, 16) == "period-1"


def test_count_distinct_by_hand():
    pts = np.array([[0, 0], [1, 0], [0, 1e-4], [1, 2e-4], [0.5, 0.5]])
    assert count_distinct(pts, 1e-3) == 3
    assert count_distinct(pts, 1e-5) == 5
    assert count_distinct(np.array([[0.0, np.nan]]), 1.0) == 0
    cycle = np.array([[0.0, 0.0], [1.0, 0.5], [2.0, 0.0]])
    three = np.tile(cycle, (10, 1)) + 1e-5 * np.arange(30)[:, None] / 30
    assert classify_section(three, 1e-3, 16) == "period-3"
    assert classify_section(three, 1e-3, 2) == "quasi-periodic or chaotic"
    assert classify_section(three[:5], 1e-3, 16) == "quasi-periodic or chaotic"  # < 2 cycles
    ring = np.c_[np.cos(np.arange(40.0)), np.sin(np.arange(40.0))]    # an irrational rotation
    assert classify_section(ring, 1e-3, 16) == "quasi-periodic or chaotic"
    assert classify_section(np.array([[0.0, np.nan]] * 4), 1e-3, 16) == "failed"


@pytest.mark.parametrize("kw, match", [({"n_revolutions": 0}, "n_revolutions"),
                                       ({"params": ba.ModelParams(omega=0.0)}, "omega")])
def test_bad_input(kw, match):
    with pytest.raises(ValueError, match=match):
        ba.poincare_section(**kw)


def test_distinct_points_and_period_equal_the_plain_loops():
    from bearing_app.dynamics.poincare import section_period
    rng = np.random.default_rng(4)
    cases = [rng.normal(size=(32, 2)), rng.normal(size=(1, 2)), np.zeros((5, 2))]
    for period in (1, 2, 3, 5, 7, 16):
        base = rng.normal(size=(period, 2))
        cases.append(np.tile(base, (64 // period + 1, 1))[:64] + rng.normal(0, 1e-4, (64, 2)))
    for pts in cases:
        for tol in (1e-5, 1e-3, 0.5):
            assert count_distinct(pts, tol) == naive.count_distinct(pts, tol)
            assert section_period(pts, tol, 16) == naive.section_period(pts, tol, 16)
    assert section_period(np.tile([[1.0, 2.0], [3.0, 4.0]], (16, 1)), 0.0, 16) == 2
