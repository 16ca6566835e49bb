"""Named settings: the app's default operating point and the paper's settings.

A :class:`Preset` is everything that defines a point and its analysis apart from the clearance
and the damping law: the operating point (engineering units), the sampling (SimConfig) and the
RQA settings, plus N, the number of RQA vectors (the simulation keeps N + (m − 1)τ samples).

* ``DEFAULT`` — the app's default. The paper leaves speed, load, waviness, sampling step and
  transient unstated; the values here come from the exploration in
  ``notebooks/04_operating_point.ipynb`` (the reasons are written next to each value).
* ``PAPER`` — the paper's stated settings: Δτ = 0.01, τ = 5, m = 5, RR = 5 %, N = 1500,
  Euclidean norm, with the default operating point.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from .params import SimConfig
from .recurrence import FixedRecurrenceRate
from .rqa import RQASettings
from .units import OperatingPoint

__all__ = ["Preset", "DEFAULT", "PAPER", "PRESETS"]


@dataclass(frozen=True)
class Preset:
    name: str
    operating: OperatingPoint
    sim: SimConfig
    rqa: RQASettings
    n_rp: int
    description: str = ""

    def sim_for(self, rqa: RQASettings | None = None) -> SimConfig:
        """The SimConfig keeping exactly ``n_rp`` embedded vectors for ``rqa``."""
        rqa = self.rqa if rqa is None else rqa
        return self.sim.replace(n_samples=self.n_rp + (rqa.m - 1) * rqa.tau)


DEFAULT = Preset(
    name="default",
    operating=OperatingPoint(),
    sim=SimConfig(dt=0.1, t_transient=1000.0),
    rqa=RQASettings(m=5, tau=5, threshold=FixedRecurrenceRate(0.05)),
    n_rp=1500,
    description="the app's default operating point (see notebooks/04_operating_point.ipynb)",
)

PAPER = replace(
    DEFAULT, name="paper", sim=replace(DEFAULT.sim, dt=0.01),
    rqa=RQASettings(m=5, tau=5, threshold=FixedRecurrenceRate(0.05), metric="euclidean"),
    n_rp=1500,
    description="the paper's settings: Δτ = 0.01, τ = 5, m = 5, RR = 5 %, N = 1500",
)

PRESETS = {p.name: p for p in (DEFAULT, PAPER)}
