"""The right-hand side of the dimensionless 2-DOF model (docs/model.md §3), and nothing else.

    δ̃_i = X cos ψ_i + Y sin ψ_i − ric(τ) − a_in sin(n_in(ψ_i − ω̃τ)) − a_out sin(n_out ψ_i)
    ψ_i  = 2π(i − 1)/Z + ω̃_c τ,         ω̃_c = (ω̃/2)(1 − γ)
    X″  = fx + ecc ω̃² cos(ω̃τ) − Σ_i [δ̃_i]_+^(3/2) cos ψ_i − c̃ X′
    Y″  = fy + ecc ω̃² sin(ω̃τ) − Σ_i [δ̃_i]_+^(3/2) sin ψ_i − c̃ Y′
    ric(τ) = ric + ric_rate·τ   (a drifting clearance; ric_rate = 0 by default)

The kernel :func:`_accel` returns (X″, Y″, number of balls in contact). It calls no trig per ball:
with θ = ω̃_c τ, cos ψ_i and sin ψ_i follow from cos θ, sin θ and the fixed ball offsets
φ_i = 2π(i − 1)/Z by the angle-addition formulas, and likewise the waviness phases
n_out ψ_i = n_out θ + n_out φ_i and n_in(ψ_i − ω̃τ) = n_in(θ − ω̃τ) + n_in φ_i. So one right-hand
side costs at most four sin/cos pairs whatever Z is (:func:`_phases`), and [δ]^(3/2) is δ·sqrt(δ).

Inside an integration step the integrator goes further: it takes the phases at the start of the
step from libm once and turns them to each stage time with :func:`_advance` (angle addition with
a short Taylor polynomial for the small stage angles), then calls :func:`_forces`. Rounding
differences to evaluating cos(θ(τ)) directly are of the order of the ulp of θ.

Parameters travel to kernels as one float64 array (:func:`pack`) plus a (6, Z) table of the ball
offsets (:func:`ball_table`); the layout is given by the ``P_*`` indices. With a clearance ramp,
:func:`_set_ric` writes the clearance of an instant into that array before the forces at that
instant are evaluated (``P_RIC0`` keeps ric itself); at a fixed clearance it writes nothing, so
the kernels compute exactly what they compute without the ramp.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import float64, int64, types

from .params import ModelParams

__all__ = ["pack", "ball_table", "accel", "contact_deflections"]

# Layout of the packed parameter array.
(P_FX, P_FY, P_ECC, P_RIC, P_C, P_OMEGA, P_OMEGA_C, P_A_IN, P_N_IN, P_A_OUT, P_N_OUT,
 P_RIC_RATE, P_RIC0) = range(13)
N_PACKED = 13


def pack(params: ModelParams) -> np.ndarray:
    """ModelParams → the float64 parameter array the kernels read."""
    p = np.empty(N_PACKED)
    p[P_FX], p[P_FY], p[P_ECC], p[P_RIC], p[P_C] = params.fx, params.fy, params.ecc, params.ric, params.c
    p[P_OMEGA], p[P_OMEGA_C] = params.omega, params.cage_speed
    p[P_A_IN], p[P_N_IN], p[P_A_OUT], p[P_N_OUT] = params.a_in, params.n_in, params.a_out, params.n_out
    p[P_RIC_RATE], p[P_RIC0] = params.ric_rate, params.ric
    return p


@numba.njit(types.void(float64[::1], float64), cache=True, nogil=True)
def _set_ric(p, t):
    """The clearance at time ``t`` into ``p`` (a ramp only; a fixed clearance is left alone)."""
    if p[P_RIC_RATE] != 0.0:
        p[P_RIC] = p[P_RIC0] + p[P_RIC_RATE] * t


def ball_table(params: ModelParams) -> np.ndarray:
    """(6, Z) table: cos/sin of φ_i, of n_in·φ_i and of n_out·φ_i, φ_i = 2π(i − 1)/Z."""
    phi = 2.0 * np.pi * np.arange(params.z) / params.z
    return np.ascontiguousarray(np.stack([
        np.cos(phi), np.sin(phi),
        np.cos(params.n_in * phi), np.sin(params.n_in * phi),
        np.cos(params.n_out * phi), np.sin(params.n_out * phi),
    ]))


#: The phases of one instant, as cos/sin pairs: cage angle θ = ω̃_c τ, shaft angle ω̃τ,
#: inner-race waviness phase n_in(θ − ω̃τ), outer-race waviness phase n_out θ.
Phases = types.UniTuple(float64, 8)


@numba.njit(Phases(float64, float64[::1]), cache=True, nogil=True)
def _phases(t, p):
    """Phases at time ``t`` from libm's cos/sin."""
    omega = p[P_OMEGA]
    th = p[P_OMEGA_C] * t
    wt = omega * t
    ci = si = co = so = 0.0
    if p[P_A_IN] != 0.0:
        ph = p[P_N_IN] * (th - wt)
        ci, si = math.cos(ph), math.sin(ph)
    if p[P_A_OUT] != 0.0:
        ph = p[P_N_OUT] * th
        co, so = math.cos(ph), math.sin(ph)
    return math.cos(th), math.sin(th), math.cos(wt), math.sin(wt), ci, si, co, so


# Reciprocals of the Taylor denominators (multiplications, not a chain of divisions).
_R2, _R6, _R12, _R20, _R30, _R42, _R56, _R72, _R90 = (1.0 / k for k in (2, 6, 12, 20, 30, 42, 56, 72, 90))


@numba.njit(types.UniTuple(float64, 2)(float64), cache=True, nogil=True)
def _cos_sin_small(a):
    """(cos a, sin a); Taylor polynomials for |a| < 1/8 (truncation < 1e-19), libm otherwise."""
    if abs(a) >= 0.125:
        return math.cos(a), math.sin(a)
    a2 = a * a
    c = 1.0 - a2 * _R2 * (1.0 - a2 * _R12 * (1.0 - a2 * _R30 * (1.0 - a2 * _R56 * (1.0 - a2 * _R90))))
    s = a * (1.0 - a2 * _R6 * (1.0 - a2 * _R20 * (1.0 - a2 * _R42 * (1.0 - a2 * _R72))))
    return c, s


@numba.njit(Phases(Phases, float64, float64[::1]), cache=True, nogil=True)
def _advance(ph, dt, p):
    """The phases ``dt`` later than ``ph``, by the angle-addition formulas (no libm call for
    the small angles of one integration step). Each phase turns at a constant rate."""
    ct, st, cw, sw, ci, si, co, so = ph
    wc, w = p[P_OMEGA_C], p[P_OMEGA]
    c1, s1 = _cos_sin_small(wc * dt)
    c2, s2 = _cos_sin_small(w * dt)
    ct, st = ct * c1 - st * s1, st * c1 + ct * s1
    cw, sw = cw * c2 - sw * s2, sw * c2 + cw * s2
    if p[P_A_IN] != 0.0:
        c3, s3 = _cos_sin_small(p[P_N_IN] * (wc - w) * dt)
        ci, si = ci * c3 - si * s3, si * c3 + ci * s3
    if p[P_A_OUT] != 0.0:
        c4, s4 = _cos_sin_small(p[P_N_OUT] * wc * dt)
        co, so = co * c4 - so * s4, so * c4 + co * s4
    return ct, st, cw, sw, ci, si, co, so


@numba.njit(types.Tuple((float64, float64, int64))(
    float64, float64, float64, float64, float64[::1], float64[:, ::1], Phases),
    cache=True, nogil=True)
def _forces(x, y, vx, vy, p, balls, ph):
    """(X″, Y″, balls in contact) for the state (x, y, vx, vy) at the instant of phases ``ph``."""
    ct, st, cw, sw, ci, si, co, so = ph
    a_in, a_out = p[P_A_IN], p[P_A_OUT]
    ric = p[P_RIC]
    fx_c = 0.0
    fy_c = 0.0
    n_contact = 0
    for i in range(balls.shape[1]):
        cb, sb = balls[0, i], balls[1, i]
        cpsi = cb * ct - sb * st
        spsi = sb * ct + cb * st
        d = x * cpsi + y * spsi - ric
        if a_in != 0.0:
            d -= a_in * (si * balls[2, i] + ci * balls[3, i])
        if a_out != 0.0:
            d -= a_out * (so * balls[4, i] + co * balls[5, i])
        if d > 0.0:
            q = d * math.sqrt(d)
            fx_c += q * cpsi
            fy_c += q * spsi
            n_contact += 1
    omega = p[P_OMEGA]
    ecc_w2 = p[P_ECC] * omega * omega
    c = p[P_C]
    ax = p[P_FX] + ecc_w2 * cw - fx_c - c * vx
    ay = p[P_FY] + ecc_w2 * sw - fy_c - c * vy
    return ax, ay, n_contact


@numba.njit(types.Tuple((float64, float64, int64))(
    float64, float64, float64, float64, float64, float64[::1], float64[:, ::1]),
    cache=True, nogil=True)
def _accel(t, x, y, vx, vy, p, balls):
    """(X″, Y″, balls in contact) at time ``t`` and state (x, y, vx, vy)."""
    _set_ric(p, t)
    return _forces(x, y, vx, vy, p, balls, _phases(t, p))


@numba.njit(float64[:, ::1](float64[::1], float64[:, ::1], float64[::1], float64[:, ::1]),
            cache=True, nogil=True)
def _accel_many(t, state, p, balls):
    """(3, n) array of X″, Y″ and contact count at n states (rows of ``state``: x, y, vx, vy)."""
    n = t.shape[0]
    out = np.empty((3, n))
    for k in range(n):
        ax, ay, nc = _accel(t[k], state[0, k], state[1, k], state[2, k], state[3, k], p, balls)
        out[0, k] = ax
        out[1, k] = ay
        out[2, k] = nc
    return out


def accel(params: ModelParams, t, x, y, vx, vy):
    """X″, Y″ and the number of balls in contact at given times and states (arrays).

    The public face of the kernel, for plots and for checking a trajectory against the equations.
    """
    t = np.array(t, dtype=np.float64, ndmin=1)  # copies: read-only input (a Trajectory) is fine
    state = np.array(np.broadcast_arrays(
        *(np.atleast_1d(np.asarray(v, dtype=np.float64)) for v in (x, y, vx, vy)), t)[:4])
    out = _accel_many(t, state, pack(params), ball_table(params))
    return out[0], out[1], out[2].astype(np.int64)


def contact_deflections(params: ModelParams, t: float, x: float, y: float) -> np.ndarray:
    """δ̃_i of every ball at one instant (not clipped), for teaching plots of the contact law."""
    psi = 2.0 * np.pi * np.arange(params.z) / params.z + params.cage_speed * t
    return (x * np.cos(psi) + y * np.sin(psi) - (params.ric + params.ric_rate * t)
            - params.a_in * np.sin(params.n_in * (psi - params.omega * t))
            - params.a_out * np.sin(params.n_out * psi))
