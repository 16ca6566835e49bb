"""Named settings: the app's default operating point and the paper's settings.

Numba-free (the command line reads these for its ``--help``). A :class:`Preset` is everything that defines a point and its analysis apart from the clearance
and the damping law: the operating point (engineering units), the sampling (SimConfig) and the
RQA settings, plus N, the number of RQA vectors (the simulation keeps N + (m − 1)τ samples).

* ``DEFAULT`` — the app's default. The paper leaves speed, load, waviness, sampling step and
  transient unstated; the values here come from the exploration in
  ``notebooks/04_operating_point.ipynb`` (the reasons are written next to each value).
* ``PAPER`` — the paper's stated settings: Δτ = 0.01, τ = 5, m = 5, RR = 5 %, N = 1500,
  Euclidean norm, with the default operating point.
"""

from __future__ import annotations

from dataclasses import MISSING, dataclass, replace

from .._fields import FieldSpec, field_specs, spec_field
from ..dynamics.params import SimConfig
from ..dynamics.units import OperatingPoint
from ..recurrence.settings import RQASettings
from ..recurrence.thresholds import FixedRecurrenceRate

__all__ = ["Preset", "DEFAULT", "PAPER", "PRESETS", "DEFAULT_GRID_UM", "DEFAULT_LAWS",
           "DIAGNOSE_WINDOWS", "DEFAULT_DIAGNOSE_WINDOWS",
           "WINDOWS_SPEC"]

#: The sweep's default clearance grid: 1, 2, …, 50 µm, the range of the paper's Figs. 5–8.
DEFAULT_GRID_UM = tuple(float(r) for r in range(1, 51))
#: Windows per clearance in a diagnosis's reference (docs/diagnose.md §3): at least 2 (a
#: scatter needs two), at most 64 (≈ 9 s of simulated motion; the reference's cost grows with K).
DIAGNOSE_WINDOWS = FieldSpec(2, 64, "windows", "reference windows per clearance K", integer=True)
DEFAULT_DIAGNOSE_WINDOWS = 8
#: The sweep's default damping laws: the paper's constant and variable (stepped) laws.
DEFAULT_LAWS = ("constant", "stepped")
#: Windows per sweep point K (docs/rqa.md §5). The binding limit is usually K·n_samples within
#: SimConfig.n_samples' range (checked with the sweep's n_samples). Interactive front ends stop
#: at 32: a 100-point sweep of 32 windows takes ≈ 10–15 s on two cores.
WINDOWS_SPEC = FieldSpec(1, 10_000, "", "windows per point K", integer=True, ui_hi=32)


@dataclass(frozen=True)
class Preset:
    name: str
    operating: OperatingPoint
    sim: SimConfig
    rqa: RQASettings
    # N from SimConfig.n_samples' range: with m = 1 the simulation keeps exactly N samples.
    # Interactive front ends stop at 5000 (``ui_hi``): the RQA's cost grows like N², and at
    # N = 5000 one point takes ≈ 0.1 s here and a 100-point sweep ≈ 10 s on two cores.
    n_rp: int = spec_field(MISSING, field_specs(SimConfig)["n_samples"].lo,
                           field_specs(SimConfig)["n_samples"].hi, "vectors",
                           "number of RQA vectors N", integer=True, ui_hi=5000)
    description: str = ""

    def __post_init__(self):
        object.__setattr__(self, "n_rp", field_specs(self)["n_rp"].check("n_rp", self.n_rp))

    def sim_for(self, rqa: RQASettings | None = None) -> SimConfig:
        """The SimConfig keeping exactly ``n_rp`` embedded vectors for ``rqa``."""
        rqa = self.rqa if rqa is None else rqa
        return self.sim.replace(n_samples=self.n_rp + (rqa.m - 1) * rqa.tau)


DEFAULT = Preset(
    name="default",
    operating=OperatingPoint(),
    # Δτ = 0.2 ↔ 11.1 kHz sampling (CWRU's bearing data are at 12 kHz): the window of N samples
    # is 304 time units = 137 ms ≈ 18 shaft revolutions, the delay τ = 5 samples = 1 time unit
    # (the first minimum of the mutual information of X″ is at 1.4–2.3). Against Δτ = 0.1 the
    # curves over RIC are more reproducible between two windows of the same steady state
    # (median reproducibility of the nine measures 0.86 vs 0.70, stepped damping) with the
    # same 15/42 µm contrast; at the paper's Δτ = 0.01 the window is 6.8 ms, DET ≈ LAM ≈ 1 and
    # the curves are mostly window noise (reproducibility 0.1–0.3). Nothing above 2.5 cycles per
    # time unit (the Nyquist frequency here) carries more than 1e-5 of the signal's power.
    # τ_transient = 1000 (0.45 s): five decay times 2/c̃ at the smallest damping c̃ = 0.01;
    # windows after 2000, 3000 or 5000 time units give the same levels within the noise.
    sim=SimConfig(dt=0.2, t_transient=1000.0),
    # m = 5, τ = 5, RR = 5 %, Euclidean: the paper's RQA settings, unchanged.
    rqa=RQASettings(m=5, tau=5, threshold=FixedRecurrenceRate(0.05)),
    # N = 1500 vectors, as in the paper (RQA cost grows like N²).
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
