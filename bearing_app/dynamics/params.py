"""Parameter sets as frozen dataclasses; bounds, units and labels live in the field metadata.

* :class:`ModelParams` — the dimensionless model of docs/model.md §3 (what the integrator solves).
* :class:`SimConfig` — the simulation protocol of docs/model.md §5 (sampling, transient, tolerances).
* :class:`Bearing` — geometry, contact constant, mass and length scale (SI side, docs/model.md §1).

:class:`bearing_app.dynamics.units.OperatingPoint` is the same set as ModelParams in engineering units
(µm, rpm, N, N·s/m); :mod:`bearing_app.dynamics.units` converts between the two.

Every field carries ``metadata["spec"]``, a :class:`~bearing_app._fields.FieldSpec` with its
allowed range, unit and label; the UI builds its sliders from the same specs, so controls and validation never disagree.
Validation happens in ``__post_init__``: an instance that exists is valid.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from .._fields import FieldSpec, field_specs
from .._fields import spec_field as _f

__all__ = [
    "FieldSpec",
    "ModelParams",
    "SimConfig",
    "Bearing",
    "field_specs",
    "GAMMA_6309",
    "is_close_params",
    "LAW_NAMES",
]

#: Damping-law names, in the order of their integer codes inside the kernels
#: (``ModelParams`` carries the resolved c̃; :mod:`.damping` implements the laws).
LAW_NAMES = ("constant", "stepped", "linear", "table")

#: D/d_p of the 6309 (docs/model.md §1): 17.462 mm / 72.5 mm.
GAMMA_6309 = 17.462 / 72.5


def _validate(obj) -> None:
    """Check and normalise every field of a frozen parameter dataclass (ints stay ints)."""
    prefix = type(obj).__name__
    for name, spec in field_specs(obj).items():
        value = spec.check(f"{prefix}.{name}", getattr(obj, name))
        object.__setattr__(obj, name, value)


class _Params:
    """Mixin: validation on construction, ``replace`` and plain-dict round trip."""

    def __post_init__(self):
        _validate(self)

    def replace(self, **changes):
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        # every field is a number: a shallow dict equals dataclasses.asdict, without its
        # deep copies (~40 µs a call, 0.3 s of a 1650-cell map's set-up)
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    @classmethod
    def from_dict(cls, d: dict[str, Any]):
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise ValueError(f"{cls.__name__}: unknown parameter(s) {sorted(unknown)}; "
                             f"known: {sorted(names)}")
        return cls(**d)


@dataclass(frozen=True)
class ModelParams(_Params):
    """The dimensionless 2-DOF model (docs/model.md §3). Lengths in units of x0 = 20 µm, time in 1/ω0.

    Defaults: the 6309 at the app's default operating point (see ``bearing_app.study.presets``).
    """

    z: int = _f(8, 3, 64, "", "number of balls Z", integer=True)
    gamma: float = _f(GAMMA_6309, 0.0, 1.0, "", "D/d_p (ball / pitch diameter)",
                      lo_open=True, hi_open=True)
    # Defaults of the operating point: chosen in notebooks/04_operating_point.ipynb (numbers
    # there and in bearing_app.study.presets). Each value's reason:
    # ω̃ = 0.38 ≈ 8060 rpm, 95 % of the 6309's 8500 rpm limiting speed: in the speed band
    # ω̃ ≈ 0.32–0.40 where, at this light load, the paper's Fig. 3/4 contrast holds in two
    # independent windows (full contact and long diagonals at 15 µm, impacts and more isolated
    # recurrences at 42 µm, stepped damping), and where variable damping smooths the curves
    # most (median point-to-point jitter 0.32× the constant law's at ω̃ = 0.38, 0.38–0.91× at
    # the speeds tried below ω̃ = 0.36). Above ω̃ ≈ 0.42 the 42 µm bearing hardly loses contact.
    omega: float = _f(0.38, 0.0, 10.0, "", "shaft speed ω̃ = Ω/ω0")
    # fx = 0.1 ≈ 118 N: the weight of the 11.96 kg rotor and nothing else. Clearance matters
    # most for a lightly loaded bearing; at fx = 0.3 (354 N) the shaft stays in contact in
    # ≥ 91 % of the samples at every clearance up to 50 µm and the 42 µm response is smaller
    # than the 15 µm one (RMS ratio 0.3); at fx = 0.15 the Fig. 3/4 contrast is already lost.
    fx: float = _f(0.1, -20.0, 20.0, "", "vertical load fx = W_x/F0")
    # fy = 0: no horizontal load (the paper names none).
    fy: float = _f(0.0, -20.0, 20.0, "", "horizontal load fy = W_y/F0")
    # ecc = 0.1 = 2 µm: the paper's Table I.
    ecc: float = _f(0.1, 0.0, 5.0, "", "eccentricity ecc = e/x0")
    ric: float = _f(0.75, 0.0, 5.0, "", "radial internal clearance ric = RIC/x0",
                    plain="clearance in model units (RIC ÷ length scale)")
    # A clearance drifting during a run (thermal growth or wear): ric(τ) = ric + ric_rate·τ,
    # from the start at rest (docs/model.md §3). ±0.01 per time unit ↔ ±444 µm/s for the 6309,
    # far beyond any thermal drift; a ramp that closes the clearance is a preload, allowed.
    ric_rate: float = _f(0.0, -0.01, 0.01, "", "clearance ramp ric_rate = d ric/dτ")
    c: float = _f(0.01, 0.0, 5.0, "", "damping c̃ = c/(m·ω0)",
                  plain="damping coefficient (model units)")
    # Waviness off (a = 0): the paper gives no amplitudes; 0.2–1 µm of order 9 (= Z + 1, the
    # order that moves the shaft radially, kept as the default order) on either race weakened
    # the 15/42 µm contrast in the exploration (notebook 04) instead of adding anything.
    a_in: float = _f(0.0, 0.0, 2.5, "", "inner-race waviness amplitude a_in = A_in/x0")
    n_in: int = _f(9, 0, 200, "", "inner-race waviness order n_in", integer=True)
    a_out: float = _f(0.0, 0.0, 2.5, "", "outer-race waviness amplitude a_out = A_out/x0")
    n_out: int = _f(9, 0, 200, "", "outer-race waviness order n_out", integer=True)

    @property
    def cage_speed(self) -> float:
        """Dimensionless cage angular velocity ω̃_c = (ω̃/2)(1 − γ) (paper Eq. 1)."""
        return 0.5 * self.omega * (1.0 - self.gamma)


@dataclass(frozen=True)
class SimConfig(_Params):
    """Simulation protocol (docs/model.md §5), all in dimensionless time.

    ``t_transient`` defaults to 1000: the free response decays like exp(−c̃τ/2), so with the
    smallest damping of the paper (c̃ = 0.01) 1000 time units are five e-folding times 2/c̃
    (residual amplitude e⁻⁵ ≈ 0.7 %), and far more for the larger damping of the variable laws.

    Default tolerances (rtol 1e-10, atol 1e-13) make the sampled X″ agree with scipy's DOP853 at
    rtol 1e-12 to ≤ 8.2e-7 relative over τ ∈ [30, 40] on five parameter sets (the y-load case
    is the worst; tests/test_simulate.py); rtol 1e-9 gives up to 3.1e-5 there, 1e-8 up to 1.4e-4. Over long horizons the impacting dynamics are sensitive to initial
    conditions: two runs at different tolerances agree statistically, not sample by sample,
    after τ ≈ 1000 (two runs with the same settings are bitwise identical).
    """

    # the ranges of dt, rtol and atol are those that give a meaningful run (docs/model.md §5)
    dt: float = _f(0.01, 1e-6, 10.0, "", "sampling step Δτ",
                   plain="sampling step (time units)")
    n_samples: int = _f(1500, 100, 1_000_000, "", "number of kept samples N", integer=True,
                        plain="number of samples kept")
    t_transient: float = _f(1000.0, 0.0, 1.0e6, "", "discarded transient τ_transient",
                            plain="start of the run left out (time units)")
    rtol: float = _f(1e-10, 1e-13, 1e-6, "", "relative tolerance")
    atol: float = _f(1e-13, 1e-16, 1e-6, "", "absolute tolerance")
    max_steps: int = _f(2_000_000, 1, 100_000_000, "", "step budget (accepted + rejected)",
                        integer=True)

    @property
    def t_end(self) -> float:
        """Time of the last kept sample."""
        return self.t_transient + (self.n_samples - 1) * self.dt


@dataclass(frozen=True)
class Bearing(_Params):
    """The bearing and the scales of the dimensionless form (defaults: 6309, docs/model.md §1)."""

    z: int = _f(8, 3, 64, "", "number of balls Z", integer=True)
    ball_diameter_mm: float = _f(17.462, 0.0, 1000.0, "mm", "ball diameter D", lo_open=True)
    pitch_diameter_mm: float = _f(72.5, 0.0, 5000.0, "mm", "pitch diameter d_p", lo_open=True)
    k_b: float = _f(1.32e10, 0.0, 1e14, "N/m^1.5", "Hertz contact constant K_b", lo_open=True)
    mass_kg: float = _f(11.96, 0.0, 1e5, "kg", "rotor + inner-ring mass m", lo_open=True)
    x0_um: float = _f(20.0, 0.0, 1e4, "µm", "length scale x0", lo_open=True)
    limiting_speed_rpm: float = _f(8500.0, 0.0, 1e6, "rpm",
                                   "limiting speed (warning threshold)", lo_open=True,
                                   doc="SKF catalogue limiting speed of an open 6309")

    def __post_init__(self):
        super().__post_init__()
        if self.ball_diameter_mm >= self.pitch_diameter_mm:
            raise ValueError(
                f"Bearing.ball_diameter_mm = {self.ball_diameter_mm:g} must be smaller than "
                f"pitch_diameter_mm = {self.pitch_diameter_mm:g} (D/d_p must lie in (0, 1))")

    @property
    def gamma(self) -> float:
        """D/d_p."""
        return self.ball_diameter_mm / self.pitch_diameter_mm


def is_close_params(a, b, rel: float = 1e-12) -> bool:
    """Field-wise closeness of two parameter dataclasses of the same type (for round-trip tests)."""
    if type(a) is not type(b):
        return False
    for f in dataclasses.fields(a):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if isinstance(va, float) or isinstance(vb, float):
            if not math.isclose(va, vb, rel_tol=rel, abs_tol=1e-300):
                return False
        elif va != vb:
            return False
    return True
