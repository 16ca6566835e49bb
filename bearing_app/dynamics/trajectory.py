"""The result of a run: :class:`Trajectory`, the kept samples with the integrator's statistics
(:mod:`bearing_app.dynamics.integrator` computes it; docs/model.md §5)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .params import ModelParams, SimConfig

__all__ = ["Trajectory"]


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Trajectory:
    """The kept samples of one run (dimensionless), with the integrator's statistics.

    ``ax`` is X″ evaluated from the right-hand side at each sample: the vertical acceleration
    the paper analyses. ``contacts[k]`` is the number of balls with δ̃ > 0 at sample k. On
    failure (``success=False``) the arrays hold the samples reached before the failure
    (``n_valid`` of them) followed by NaN.
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    ax: np.ndarray
    ay: np.ndarray
    contacts: np.ndarray
    success: bool
    status: int
    message: str
    n_valid: int
    n_rhs: int
    n_steps: int
    n_rejected: int
    params: ModelParams = field(repr=False)
    config: SimConfig = field(repr=False)

    @property
    def contact_loss_fraction(self) -> float:
        """Fraction of valid samples at which no ball touches (shaft floating in the clearance)."""
        if self.n_valid == 0:
            return math.nan
        return float(np.mean(self.contacts[: self.n_valid] == 0))

    def arrays(self) -> dict[str, np.ndarray]:
        """The dimensionless sample arrays by name."""
        return {k: getattr(self, k) for k in ("t", "x", "y", "vx", "vy", "ax", "ay", "contacts")}

    def physical(self, bearing=None) -> dict[str, np.ndarray]:
        """The samples in engineering units: t [s], x, y [µm], vx, vy [m/s], ax, ay [m/s²]."""
        from .units import accel_si, scales, time_s
        b = {} if bearing is None else {"bearing": bearing}
        s = scales(**b)
        um = s.x0 * 1e6
        return {"t_s": time_s(self.t, **b), "x_um": self.x * um, "y_um": self.y * um,
                "vx_m_s": self.vx * s.x0 * s.omega0, "vy_m_s": self.vy * s.x0 * s.omega0,
                "ax_m_s2": accel_si(self.ax, **b), "ay_m_s2": accel_si(self.ay, **b)}

    def table(self, bearing=None) -> dict[str, np.ndarray]:
        """The columns of an exported trace, each quantity dimensionless and in SI units:
        t, t_s, x, x_um, y, y_um, ax, ax_m_s2, ay, ay_m_s2, contacts."""
        si = self.physical(bearing)
        return {"t": self.t, "t_s": si["t_s"], "x": self.x, "x_um": si["x_um"], "y": self.y,
                "y_um": si["y_um"], "ax": self.ax, "ax_m_s2": si["ax_m_s2"], "ay": self.ay,
                "ay_m_s2": si["ay_m_s2"], "contacts": self.contacts}
