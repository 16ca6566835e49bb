"""The simulator: adaptive Dormand–Prince 5(4) with dense output on the sample grid (docs/model.md §5).

:func:`simulate` validates, packs the parameters and calls the numba kernel :func:`_dopri5`, which

* starts from X = Y = X′ = Y′ = 0 at τ = 0,
* integrates with the Dormand–Prince 5(4) pair (the method of MATLAB's ode45 and scipy's RK45),
  error control in the RMS norm with scale atol + rtol·max(|y|, |y_new|), step-size control and
  initial step exactly as scipy's RK45 (so step counts are comparable),
* evaluates the 4th-order continuous extension of the pair at every sample instant
  τ_k = τ_transient + k·Δτ, k = 0..N−1, inside the step that covers it (steps are never shortened
  to hit samples, only the final step is cut to land on the last one),
* evaluates X″ (and Y″, and the contact count) from the right-hand side at each sampled state —
  the signal the paper analyses — not by differencing X,
* stops with a status instead of raising: step budget exhausted, step size underflow, or a
  diverging / non-finite state (|X| or |Y| > 1e6, i.e. 20 m at x0 = 20 µm).

The state is kept in four scalars (x, y, vx, vy); position stages are the velocities, so each
stage costs one evaluation of the forces. The trigonometric phases come from libm once per step
and are turned to the stage times by angle addition (:func:`bearing_app.dynamics.model._advance`).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import float64, int64, types

from .model import _accel, _advance, _forces, _phases, _set_ric, ball_table, pack
from .params import ModelParams, SimConfig
from .trajectory import Trajectory, _readonly

__all__ = ["simulate", "Trajectory", "STATUS_MESSAGES"]

# Dormand–Prince 5(4) tableau (scipy.integrate.RK45 / Hairer's DOPRI5).
_C2, _C3, _C4, _C5 = 1 / 5, 3 / 10, 4 / 5, 8 / 9
_A21 = 1 / 5
_A31, _A32 = 3 / 40, 9 / 40
_A41, _A42, _A43 = 44 / 45, -56 / 15, 32 / 9
_A51, _A52, _A53, _A54 = 19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729
_A61, _A62, _A63, _A64, _A65 = 9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656
_B1, _B3, _B4, _B5, _B6 = 35 / 384, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84
# Error estimate y5 − y4 (per unit h), stage 7 = f(t + h, y_new) (FSAL).
_E1, _E3, _E4, _E5, _E6, _E7 = (-71 / 57600, 71 / 16695, -71 / 1920, 17253 / 339200,
                                -22 / 525, 1 / 40)
# Continuous extension: y(t + θh) = y + h Σ_k K_k (P_k1 θ + P_k2 θ² + P_k3 θ³ + P_k4 θ⁴).
_P = np.array([
    [1, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0, 0, 0, 0],
    [0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
    [0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
])

_SAFETY, _MIN_FACTOR, _MAX_FACTOR, _ERR_EXP = 0.9, 0.2, 10.0, -1.0 / 5.0
_DIVERGED = 1e6

STATUS_OK, STATUS_MAX_STEPS, STATUS_STEP_UNDERFLOW, STATUS_DIVERGED = 0, 1, 2, 3
STATUS_PAUSED = -1        # internal: the kernel stopped at t_pause and can be resumed
STATUS_MESSAGES = {
    STATUS_OK: "ok",
    STATUS_MAX_STEPS: "step budget SimConfig.max_steps exhausted",
    STATUS_STEP_UNDERFLOW: "step size fell below the floating-point resolution of τ",
    STATUS_DIVERGED: "solution diverged (|X| or |Y| > 1e6, or not finite)",
}


@numba.njit(float64(float64, float64, float64, float64, float64, float64, float64, float64),
            cache=True, nogil=True)
def _rms4(e0, e1, e2, e3, s0, s1, s2, s3):
    """RMS norm of (e0..e3) scaled component-wise by (s0..s3)."""
    a, b, c, d = e0 / s0, e1 / s1, e2 / s2, e3 / s3
    return math.sqrt(0.25 * (a * a + b * b + c * c + d * d))


@numba.njit(types.void(float64[:, ::1], int64[::1], int64, float64, float64, float64, float64,
                       float64, float64, int64), cache=True, nogil=True)
def _store(out, contacts, k, x, y, vx, vy, ax, ay, nc):
    """Write sample k: state, accelerations, contact count."""
    out[0, k] = x
    out[1, k] = y
    out[2, k] = vx
    out[3, k] = vy
    out[4, k] = ax
    out[5, k] = ay
    contacts[k] = nc


@numba.njit(float64(float64[::1], float64[:, ::1], float64, float64, float64, float64, float64),
            cache=True, nogil=True)
def _initial_step(p, balls, ax1, ay1, t_end, rtol, atol):
    """The first step from rest (Hairer, as scipy.integrate._ivp.common.select_initial_step,
    order 4)."""
    t = 0.0
    x = y = vx = vy = 0.0
    s0 = atol + abs(x) * rtol
    s1 = atol + abs(y) * rtol
    s2 = atol + abs(vx) * rtol
    s3 = atol + abs(vy) * rtol
    d0 = _rms4(x, y, vx, vy, s0, s1, s2, s3)
    d1 = _rms4(vx, vy, ax1, ay1, s0, s1, s2, s3)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, t_end - t)
    xa, ya, vxa, vya = x + h0 * vx, y + h0 * vy, vx + h0 * ax1, vy + h0 * ay1
    axa, aya, nc = _accel(t + h0, xa, ya, vxa, vya, p, balls)
    d2 = _rms4(vxa - vx, vya - vy, axa - ax1, aya - ay1, s0, s1, s2, s3) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 5.0)
    return min(100.0 * h0, h1, t_end - t)


@numba.njit(int64(float64[::1], float64[:, ::1], float64[::1], int64[::1], int64[::1], float64,
                  float64[::1], int64[::1], float64, float64, float64, float64, int64,
                  float64[:, ::1], float64[:, ::1], int64[::1]),
            cache=True, nogil=True)
def _dopri5(p, balls, st, cnt, ks, t_transient, dts, ns, t_end, t_pause, rtol, atol, max_steps,
            P, out, contacts):
    """Integrate towards ``t_end``, writing sample k of grid g (τ = τ_transient + k·dts[g],
    k < ns[g]) into rows (x, y, vx, vy, ax, ay) of ``out``, column k for grid 0 and ns[0] + k
    for grid 1 (one array: choosing between two per step costs ~20 % of the run); returns the
    status.

    Resumable: ``st`` = (t, x, y, x′, y′, x″, y″, h) is the state at a step's start, ``cnt`` =
    (rhs calls of the steps, accepted, rejected, rhs calls of grid 0's samples, of grid 1's),
    ``ks`` the samples written per grid; all three are updated. ``cnt[0] == 0`` starts from
    rest. A step that would reach ``t_pause`` is not taken: the kernel saves the state and
    returns STATUS_PAUSED, so that a grid ending there can be finished by a run cut at its end
    and the other continued, each exactly as a run of its own (poincare.simulate_with_section).
    """
    k0, k1 = ks[0], ks[1]
    n0, n1 = ns[0], ns[1]
    dt0, dt1 = dts[0], dts[1]
    if cnt[0] == 0:
        ax1, ay1, nc = _accel(0.0, 0.0, 0.0, 0.0, 0.0, p, balls)
        # Samples at the initial instant (only when there is no transient).
        while k0 < n0 and t_transient + k0 * dt0 <= 0.0:
            _store(out, contacts, k0, 0.0, 0.0, 0.0, 0.0, ax1, ay1, nc)
            k0 += 1
        while k1 < n1 and t_transient + k1 * dt1 <= 0.0:
            _store(out, contacts, n0 + k1, 0.0, 0.0, 0.0, 0.0, ax1, ay1, nc)
            k1 += 1
        ks[0], ks[1] = k0, k1
        cnt[0] = 1
        if k0 >= n0 and k1 >= n1:
            return STATUS_OK
        st[:] = 0.0
        st[5], st[6] = ax1, ay1
        st[7] = _initial_step(p, balls, ax1, ay1, t_end, rtol, atol)
        cnt[0] = 2
    t, x, y, vx, vy, h = st[0], st[1], st[2], st[3], st[4], st[7]
    n_rhs, n_acc, n_rej, m0, m1 = cnt[0], cnt[1], cnt[2], cnt[3], cnt[4]
    status = STATUS_OK
    # K1 = f(t, y): velocities and accelerations of the current state (FSAL).
    k1x, k1y, k1vx, k1vy = vx, vy, st[5], st[6]
    while k0 < n0 or k1 < n1:
        if n_acc + n_rej >= max_steps:
            status = STATUS_MAX_STEPS
            break
        if t + h >= t_pause:
            status = STATUS_PAUSED
            break
        min_step = 10.0 * (np.nextafter(t, np.inf) - t)
        ph0 = _phases(t, p)
        rejected = False
        while True:
            if h < min_step:
                status = STATUS_STEP_UNDERFLOW
                break
            t_new = t + h
            if t_new >= t_end:
                t_new = t_end
            h = t_new - t
            # Stage 2
            x2 = x + h * (_A21 * k1x)
            y2 = y + h * (_A21 * k1y)
            vx2 = vx + h * (_A21 * k1vx)
            vy2 = vy + h * (_A21 * k1vy)
            _set_ric(p, t + _C2 * h)
            a2x, a2y, nc = _forces(x2, y2, vx2, vy2, p, balls, _advance(ph0, _C2 * h, p))
            # Stage 3
            x3 = x + h * (_A31 * k1x + _A32 * vx2)
            y3 = y + h * (_A31 * k1y + _A32 * vy2)
            vx3 = vx + h * (_A31 * k1vx + _A32 * a2x)
            vy3 = vy + h * (_A31 * k1vy + _A32 * a2y)
            _set_ric(p, t + _C3 * h)
            a3x, a3y, nc = _forces(x3, y3, vx3, vy3, p, balls, _advance(ph0, _C3 * h, p))
            # Stage 4
            x4 = x + h * (_A41 * k1x + _A42 * vx2 + _A43 * vx3)
            y4 = y + h * (_A41 * k1y + _A42 * vy2 + _A43 * vy3)
            vx4 = vx + h * (_A41 * k1vx + _A42 * a2x + _A43 * a3x)
            vy4 = vy + h * (_A41 * k1vy + _A42 * a2y + _A43 * a3y)
            _set_ric(p, t + _C4 * h)
            a4x, a4y, nc = _forces(x4, y4, vx4, vy4, p, balls, _advance(ph0, _C4 * h, p))
            # Stage 5
            x5 = x + h * (_A51 * k1x + _A52 * vx2 + _A53 * vx3 + _A54 * vx4)
            y5 = y + h * (_A51 * k1y + _A52 * vy2 + _A53 * vy3 + _A54 * vy4)
            vx5 = vx + h * (_A51 * k1vx + _A52 * a2x + _A53 * a3x + _A54 * a4x)
            vy5 = vy + h * (_A51 * k1vy + _A52 * a2y + _A53 * a3y + _A54 * a4y)
            _set_ric(p, t + _C5 * h)
            a5x, a5y, nc = _forces(x5, y5, vx5, vy5, p, balls, _advance(ph0, _C5 * h, p))
            # Stage 6
            x6 = x + h * (_A61 * k1x + _A62 * vx2 + _A63 * vx3 + _A64 * vx4 + _A65 * vx5)
            y6 = y + h * (_A61 * k1y + _A62 * vy2 + _A63 * vy3 + _A64 * vy4 + _A65 * vy5)
            vx6 = vx + h * (_A61 * k1vx + _A62 * a2x + _A63 * a3x + _A64 * a4x + _A65 * a5x)
            vy6 = vy + h * (_A61 * k1vy + _A62 * a2y + _A63 * a3y + _A64 * a4y + _A65 * a5y)
            ph1 = _advance(ph0, h, p)
            _set_ric(p, t + h)
            a6x, a6y, nc = _forces(x6, y6, vx6, vy6, p, balls, ph1)
            # 5th-order solution
            xn = x + h * (_B1 * k1x + _B3 * vx3 + _B4 * vx4 + _B5 * vx5 + _B6 * vx6)
            yn = y + h * (_B1 * k1y + _B3 * vy3 + _B4 * vy4 + _B5 * vy5 + _B6 * vy6)
            vxn = vx + h * (_B1 * k1vx + _B3 * a3x + _B4 * a4x + _B5 * a5x + _B6 * a6x)
            vyn = vy + h * (_B1 * k1vy + _B3 * a3y + _B4 * a4y + _B5 * a5y + _B6 * a6y)
            a7x, a7y, nc7 = _forces(xn, yn, vxn, vyn, p, balls, ph1)
            n_rhs += 6
            # Error estimate and norm
            ex = h * (_E1 * k1x + _E3 * vx3 + _E4 * vx4 + _E5 * vx5 + _E6 * vx6 + _E7 * vxn)
            ey = h * (_E1 * k1y + _E3 * vy3 + _E4 * vy4 + _E5 * vy5 + _E6 * vy6 + _E7 * vyn)
            evx = h * (_E1 * k1vx + _E3 * a3x + _E4 * a4x + _E5 * a5x + _E6 * a6x + _E7 * a7x)
            evy = h * (_E1 * k1vy + _E3 * a3y + _E4 * a4y + _E5 * a5y + _E6 * a6y + _E7 * a7y)
            err = _rms4(ex, ey, evx, evy,
                        atol + max(abs(x), abs(xn)) * rtol, atol + max(abs(y), abs(yn)) * rtol,
                        atol + max(abs(vx), abs(vxn)) * rtol, atol + max(abs(vy), abs(vyn)) * rtol)
            if err < 1.0:
                if err == 0.0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * err ** _ERR_EXP)
                if rejected:
                    factor = min(1.0, factor)
                h_next = h * factor
                break
            if not math.isfinite(err):
                # Non-finite stages: shrink hard; divergence is caught below if it persists.
                h *= _MIN_FACTOR
            else:
                h *= max(_MIN_FACTOR, _SAFETY * err ** _ERR_EXP)
            rejected = True
            n_rej += 1
            if n_acc + n_rej >= max_steps:
                status = STATUS_MAX_STEPS
                break
        if status != STATUS_OK:
            break
        n_acc += 1
        # Samples inside (t, t_new] of each grid: dense output, then the rhs at the sample.
        for g in range(1 if k1 >= n1 else 2):      # grid 1 only while it has samples to take
            kg = k0 if g == 0 else k1
            ng = n0 if g == 0 else n1
            dtg = dt0 if g == 0 else dt1
            col = 0 if g == 0 else n0
            while kg < ng:
                ts = t_transient + kg * dtg
                if ts > t_new:
                    break
                if ts == t_new:
                    sx, sy, svx, svy = xn, yn, vxn, vyn
                    sax, say, snc = a7x, a7y, nc7
                else:
                    th = (ts - t) / h
                    w0 = th * (P[0, 0] + th * (P[0, 1] + th * (P[0, 2] + th * P[0, 3])))
                    w2 = th * (P[2, 0] + th * (P[2, 1] + th * (P[2, 2] + th * P[2, 3])))
                    w3 = th * (P[3, 0] + th * (P[3, 1] + th * (P[3, 2] + th * P[3, 3])))
                    w4 = th * (P[4, 0] + th * (P[4, 1] + th * (P[4, 2] + th * P[4, 3])))
                    w5 = th * (P[5, 0] + th * (P[5, 1] + th * (P[5, 2] + th * P[5, 3])))
                    w6 = th * (P[6, 0] + th * (P[6, 1] + th * (P[6, 2] + th * P[6, 3])))
                    sx = x + h * (w0 * k1x + w2 * vx3 + w3 * vx4 + w4 * vx5 + w5 * vx6 + w6 * vxn)
                    sy = y + h * (w0 * k1y + w2 * vy3 + w3 * vy4 + w4 * vy5 + w5 * vy6 + w6 * vyn)
                    svx = vx + h * (w0 * k1vx + w2 * a3x + w3 * a4x + w4 * a5x + w5 * a6x
                                    + w6 * a7x)
                    svy = vy + h * (w0 * k1vy + w2 * a3y + w3 * a4y + w4 * a5y + w5 * a6y
                                    + w6 * a7y)
                    sax, say, snc = _accel(ts, sx, sy, svx, svy, p, balls)
                    if g == 0:
                        m0 += 1
                    else:
                        m1 += 1
                _store(out, contacts, col + kg, sx, sy, svx, svy, sax, say, snc)
                kg += 1
            if g == 0:
                k0 = kg
            else:
                k1 = kg
        t = t_new
        x, y, vx, vy = xn, yn, vxn, vyn
        k1x, k1y, k1vx, k1vy = vxn, vyn, a7x, a7y
        h = h_next
        if not (abs(x) <= _DIVERGED and abs(y) <= _DIVERGED
                and math.isfinite(vx) and math.isfinite(vy)):
            status = STATUS_DIVERGED
            break
    st[0], st[1], st[2], st[3], st[4] = t, x, y, vx, vy
    st[5], st[6], st[7] = k1vx, k1vy, h
    cnt[0], cnt[1], cnt[2], cnt[3], cnt[4] = n_rhs, n_acc, n_rej, m0, m1
    ks[0], ks[1] = k0, k1
    return status


def _call(p, balls, config, st, cnt, ks, dts, ns, t_end, t_pause, out, contacts) -> int:
    return int(_dopri5(p, balls, st, cnt, ks, config.t_transient, dts, ns, t_end, t_pause,
                       config.rtol, config.atol, config.max_steps, _P, out, contacts))


def _run_grids(p: np.ndarray, balls: np.ndarray, config: SimConfig, grids) -> list[tuple]:
    """One run from rest sampled on one or two grids ``(dt, n)`` after config's transient, per
    grid ``(out, contacts, status, samples, rhs calls, accepted, rejected)``: each grid's
    numbers exactly (bit for bit) those of a run of its own. The step sequence does not depend
    on the end time except for the step cut to land on it, so the run pauses before the
    shorter grid's final step, finishes that grid from a copy of the state, and continues."""
    dts = np.array([g[0] for g in grids] + [1.0] * (2 - len(grids)))
    ns = np.array([g[1] for g in grids] + [0] * (2 - len(grids)), dtype=np.int64)
    out = np.full((6, ns[0] + ns[1]), np.nan)
    cons = np.full(ns[0] + ns[1], -1, dtype=np.int64)
    ends = [config.t_transient + (n - 1) * dt for dt, n in grids]
    st, cnt, ks = np.zeros(8), np.zeros(5, dtype=np.int64), np.zeros(2, dtype=np.int64)
    if len(grids) == 1 or ends[0] == ends[1]:
        res = [(_call(p, balls, config, st, cnt, ks, dts, ns, max(ends), math.inf, out, cons),
                ks, cnt)] * len(grids)
    elif min(ends) < 1e-3:       # the first step from rest (≤ 1e-4) may be cut by that end
        return [_run_grids(p, balls, config, [g])[0] for g in grids]
    else:
        short = int(ends[1] < ends[0])
        status = _call(p, balls, config, st, cnt, ks, dts, ns, max(ends), ends[short], out,
                       cons)
        res = [(status, ks, cnt)] * 2
        if status == STATUS_PAUSED:
            st2, cnt2, ks2 = st.copy(), cnt.copy(), ks.copy()
            ks2[1 - short] = ns[1 - short]
            res[short] = (_call(p, balls, config, st2, cnt2, ks2, dts, ns, ends[short],
                                math.inf, out, cons), ks2, cnt2)
            ks[short] = ns[short]
            res[1 - short] = (_call(p, balls, config, st, cnt, ks, dts, ns, max(ends), math.inf,
                                    out, cons), ks, cnt)
    cols = [slice(0, ns[0]), slice(ns[0], ns[0] + ns[1])]
    return [(out[:, cols[g]], cons[cols[g]], status, int(k[g]), int(c[0] + c[3 + g]), int(c[1]),
             int(c[2])) for g, (status, k, c) in enumerate(res)]


def _run(p: np.ndarray, balls: np.ndarray, config: SimConfig):
    """Call the kernel on packed parameters (no validation: tests use it to force failures)."""
    return _run_grids(p, balls, config, [(config.dt, config.n_samples)])[0]


def simulate(params: ModelParams | None = None, config: SimConfig | None = None) -> Trajectory:
    """Simulate the model from rest and return the steady-state samples.

    Parameters
    ----------
    params : ModelParams, default ``ModelParams()``
    config : SimConfig, default ``SimConfig()``

    Returns
    -------
    Trajectory
        Never raises for a run that fails numerically: ``success`` is False and ``message`` says
        why (step budget, step underflow, divergence).
    """
    params = ModelParams() if params is None else params
    config = SimConfig() if config is None else config
    if not isinstance(params, ModelParams):
        raise ValueError(f"params must be a ModelParams, got {type(params).__name__}")
    if not isinstance(config, SimConfig):
        raise ValueError(f"config must be a SimConfig, got {type(config).__name__}")
    return _trajectory(params, config, _run(pack(params), ball_table(params), config))


def _trajectory(params: ModelParams, config: SimConfig, run: tuple) -> Trajectory:
    """The Trajectory of one grid's result of :func:`_run_grids`."""
    out, contacts, status, k, n_rhs, n_acc, n_rej = run
    t = config.t_transient + np.arange(config.n_samples) * config.dt
    message = STATUS_MESSAGES[status]
    if status != STATUS_OK:
        t_reached = config.t_transient + (k - 1) * config.dt if k else 0.0
        message = (f"{message}: {k} of {config.n_samples} samples computed "
                   f"({n_acc} steps accepted, {n_rej} rejected"
                   + (f", last sample τ = {t_reached:g}" if k else ", no sample reached") + ")")
    return Trajectory(
        t=_readonly(t), x=_readonly(out[0]), y=_readonly(out[1]), vx=_readonly(out[2]),
        vy=_readonly(out[3]), ax=_readonly(out[4]), ay=_readonly(out[5]),
        contacts=_readonly(contacts), success=status == STATUS_OK, status=status,
        message=message, n_valid=k, n_rhs=n_rhs, n_steps=n_acc, n_rejected=n_rej,
        params=params, config=config)

def _warm() -> None:
    simulate(ModelParams(), SimConfig(t_transient=1.0, n_samples=100))

