"""The stroboscopic (Poincaré) section of the steady state: the state once per shaft revolution.

The unbalance forces the shaft at ω̃, so sampling the motion at τ_k = τ_transient + 2πk/ω̃,
k = 0..n−1, gives the classic section of a periodically forced oscillator (docs/model.md §8):
one point for a period-1 orbit, n points for a period-n orbit, a closed curve for a
quasi-periodic motion, a scattered cloud for a chaotic one. The points come from the
integrator's dense output inside its adaptive steps (the steps are not shortened to hit
them), as the regular samples do.

The ball passage adds a second forcing frequency Z·ω̃_c = ω̃·Z(1 − γ)/2, which is not an integer
multiple of ω̃ in general (3.04 ω̃ for the 6309): whenever a ball touches, the motion is
driven at two incommensurate frequencies and the section at the shaft period is, strictly, a
torus section. :func:`count_distinct` therefore counts points within a stated tolerance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np
from numba import float64, int64

from .._validation import check_int, check_real
from .integrator import STATUS_MESSAGES, STATUS_OK, _run_grids, _trajectory
from .model import ball_table, pack
from .params import ModelParams, SimConfig
from .trajectory import Trajectory, _readonly

__all__ = ["poincare_section", "simulate_with_section", "PoincareSection", "count_distinct",
           "classify_section", "section_period", "MAX_REVOLUTIONS"]

MAX_REVOLUTIONS = 100_000


@dataclass(frozen=True, eq=False)
class PoincareSection:
    """x, y, x′, y′ (dimensionless) at τ_k = τ_transient + 2πk/ω̃; NaN after a failure."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    success: bool
    message: str
    n_valid: int
    params: ModelParams = field(repr=False)
    config: SimConfig = field(repr=False)

    @property
    def period(self) -> float:
        """The shaft period 2π/ω̃ (dimensionless time)."""
        return 2.0 * math.pi / self.params.omega


def poincare_section(params: ModelParams | None = None, config: SimConfig | None = None,
                     n_revolutions: int = 200) -> PoincareSection:
    """The state once per shaft revolution after ``config.t_transient``, ``n_revolutions`` times.

    ``config`` gives the transient and the tolerances; its ``dt`` and ``n_samples`` are not used.
    Needs ω̃ > 0 (a shaft that does not turn has no revolution). Never raises for a run that
    fails numerically: ``success`` is False and ``message`` says why.
    """
    params = ModelParams() if params is None else params
    config = SimConfig() if config is None else config
    n = _check(params, config, n_revolutions)
    period = 2.0 * math.pi / params.omega
    run = _run_grids(pack(params), ball_table(params), config, [(period, n)])[0]
    return _section(params, config, n, run)


def simulate_with_section(params: ModelParams | None = None, config: SimConfig | None = None,
                          n_revolutions: int = 200) -> tuple[Trajectory, PoincareSection]:
    """``(simulate(params, config), poincare_section(params, config, n_revolutions))`` from one
    run: one transient instead of two, and both results bit for bit those of the two calls
    (the samples and the section points are read from the same steps' dense output)."""
    params = ModelParams() if params is None else params
    config = SimConfig() if config is None else config
    n = _check(params, config, n_revolutions)
    period = 2.0 * math.pi / params.omega
    samples, section = _run_grids(pack(params), ball_table(params), config,
                                  [(config.dt, config.n_samples), (period, n)])
    return _trajectory(params, config, samples), _section(params, config, n, section)


def _check(params, config, n_revolutions) -> int:
    if not isinstance(params, ModelParams):
        raise ValueError(f"params must be a ModelParams, got {type(params).__name__}")
    if not isinstance(config, SimConfig):
        raise ValueError(f"config must be a SimConfig, got {type(config).__name__}")
    check_real("params.omega", params.omega, 0.0, 10.0, lo_open=True)
    return check_int("n_revolutions", n_revolutions, 1, MAX_REVOLUTIONS)


def _section(params: ModelParams, config: SimConfig, n: int, run: tuple) -> PoincareSection:
    out, _, status, k, _, n_acc, n_rej = run
    period = 2.0 * math.pi / params.omega
    message = STATUS_MESSAGES[status]
    if status != STATUS_OK:
        message = f"{message}: {k} of {n} revolutions reached ({n_acc} steps accepted, {n_rej} rejected)"
    t = config.t_transient + np.arange(n) * period
    return PoincareSection(t=_readonly(t), x=_readonly(out[0]), y=_readonly(out[1]),
                           vx=_readonly(out[2]), vy=_readonly(out[3]),
                           success=status == STATUS_OK, message=message, n_valid=k,
                           params=params, config=config)

def count_distinct(points: np.ndarray, tol: float) -> int:
    """Number of distinct points of ``points`` (n, d) within ``tol`` (max-norm): each point
    joins the first earlier representative within ``tol``, else becomes one. 0 if any is NaN."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or len(pts) == 0 or not np.all(np.isfinite(pts)):
        return 0
    return int(_count_distinct(np.ascontiguousarray(pts), float(tol)))


def section_period(points: np.ndarray, tol: float, max_period: int) -> int:
    """The smallest n ≤ max_period with |p_(k+n) − p_k| ≤ tol (max-norm) for every k, seen
    over at least two cycles (n ≤ len/2); 0 if there is none or a point is NaN."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or len(pts) < 2 or not np.all(np.isfinite(pts)):
        return 0
    return int(_section_period(np.ascontiguousarray(pts), float(tol), int(max_period)))


# Kernels: a map asks these of every cell, where NumPy's small-array calls per point cost
# ~0.3 ms (a tenth of the map's serial assembly); loops in numba with the same comparisons.
@numba.njit(int64(float64[:, ::1], float64), cache=True, nogil=True)
def _count_distinct(pts, tol):
    n, d = pts.shape
    reps = np.empty(n, dtype=np.int64)
    k = 0
    for q in range(n):
        new = True
        for r in range(k):
            near = True
            for c in range(d):
                if abs(pts[reps[r], c] - pts[q, c]) > tol:
                    near = False
                    break
            if near:
                new = False
                break
        if new:
            reps[k] = q
            k += 1
    return k


@numba.njit(int64(float64[:, ::1], float64, int64), cache=True, nogil=True)
def _section_period(pts, tol, max_period):
    n, d = pts.shape
    for p in range(1, min(max_period, n // 2) + 1):
        ok = True
        for k in range(n - p):
            for c in range(d):
                if abs(pts[k + p, c] - pts[k, c]) > tol:
                    ok = False
                    break
            if not ok:
                break
        if ok:
            return p
    return 0


def classify_section(points: np.ndarray, tol: float, max_period: int) -> str:
    """``"period-n"`` when the section repeats with period n ≤ max_period
    (:func:`section_period`), else ``"quasi-periodic or chaotic"`` (a shaft-period section
    alone does not tell the two apart); ``"failed"`` when a point is missing."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or len(pts) == 0 or not np.all(np.isfinite(pts)):
        return "failed"
    n = section_period(pts, tol, max_period)
    return f"period-{n}" if n else "quasi-periodic or chaotic"
