"""Dimensionless ↔ engineering units (docs/model.md §3). Every conversion of the project lives here.

Scales of the dimensionless form, from a :class:`~bearing_app.dynamics.params.Bearing`:

* length  x0 (20 µm by default),
* time    1/ω0 with ω0 = sqrt(K_b·x0^(1/2)/m)  (≈ 2221.7 rad/s, so one time unit ≈ 0.45 ms),
* force   F0 = K_b·x0^(3/2)                     (≈ 1180.6 N),
* damping c0 = m·ω0                              (≈ 26 571 N·s/m),
* acceleration a0 = x0·ω0²                      (≈ 98.7 m/s²).

With the 6309 defaults these give the paper's Table I pairs: ric 0.05 ↔ 1 µm, 2.5 ↔ 50 µm,
ecc 0.1 ↔ 2 µm, c̃ 0.01 ↔ 265.7 N·s/m. (Table I also prints 0.1 ↔ 2657.0 N·s/m, which is ten
times the rounded 265.7; the exact product m·ω0·0.1 is 2657.1 N·s/m.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .params import Bearing, ModelParams, _f, _Params, field_specs

__all__ = [
    "Scales",
    "scales",
    "OperatingPoint",
    "to_model",
    "to_physical",
    "rpm_to_omega",
    "omega_to_rpm",
    "sampling_rate_hz",
    "accel_si",
    "time_s",
]

_DEFAULT_BEARING = Bearing()


@dataclass(frozen=True)
class Scales:
    """The reference quantities that make the model dimensionless (SI units)."""

    x0: float       #: length [m]
    omega0: float   #: angular frequency [rad/s]
    f0: float       #: force [N]
    c0: float       #: damping [N·s/m]
    a0: float       #: acceleration [m/s²]

    @property
    def t0(self) -> float:
        """Time unit 1/ω0 [s]."""
        return 1.0 / self.omega0


def scales(bearing: Bearing = _DEFAULT_BEARING) -> Scales:
    """Scales of the dimensionless form for ``bearing``."""
    x0 = bearing.x0_um / 1e6
    omega0 = math.sqrt(bearing.k_b * math.sqrt(x0) / bearing.mass_kg)
    return Scales(x0=x0, omega0=omega0, f0=bearing.k_b * x0 ** 1.5,
                  c0=bearing.mass_kg * omega0, a0=x0 * omega0 ** 2)


def rpm_to_omega(speed_rpm: float, bearing: Bearing = _DEFAULT_BEARING) -> float:
    """Shaft speed in rpm → dimensionless ω̃ = Ω/ω0."""
    return speed_rpm * (2.0 * math.pi / 60.0) / scales(bearing).omega0


def omega_to_rpm(omega: float, bearing: Bearing = _DEFAULT_BEARING) -> float:
    """Dimensionless ω̃ → shaft speed in rpm."""
    return omega * scales(bearing).omega0 * 60.0 / (2.0 * math.pi)


def sampling_rate_hz(dt: float, bearing: Bearing = _DEFAULT_BEARING) -> float:
    """Sampling step Δτ (dimensionless) → sampling rate in Hz, 1/(Δτ·t0) = ω0/Δτ."""
    return scales(bearing).omega0 / dt


def accel_si(a, bearing: Bearing = _DEFAULT_BEARING):
    """Dimensionless acceleration X″ → m/s² (ẍ = X″·x0·ω0²). Works on arrays."""
    return a * scales(bearing).a0


def time_s(t, bearing: Bearing = _DEFAULT_BEARING):
    """Dimensionless time τ → seconds. Works on arrays."""
    return t / scales(bearing).omega0


_MS = field_specs(ModelParams)
_S = scales(_DEFAULT_BEARING)
_RPM = _S.omega0 * 60.0 / (2.0 * math.pi)
_X0 = _DEFAULT_BEARING.x0_um


def _img(model_name: str, factor: float, unit: str, label: str):
    """A physical field whose default and bounds are the images of a ModelParams field."""
    spec = _MS[model_name]
    default = getattr(ModelParams(), model_name)
    return _f(default * factor, spec.lo * factor, spec.hi * factor, unit, label)


@dataclass(frozen=True)
class OperatingPoint(_Params):
    """The model's inputs in engineering units.

    Defaults and bounds are the exact images of ``ModelParams()`` and its bounds for the default
    :class:`Bearing` (6309): e.g. RIC 0–100 µm because ric ∈ [0, 5] and x0 = 20 µm.
    """

    speed_rpm: float = _img("omega", _RPM, "rpm", "shaft speed")
    load_x_n: float = _img("fx", _S.f0, "N", "vertical force W_x (weight + load)")
    load_y_n: float = _img("fy", _S.f0, "N", "horizontal force W_y")
    ecc_um: float = _img("ecc", _X0, "µm", "eccentricity e")
    ric_um: float = _img("ric", _X0, "µm", "radial internal clearance RIC")
    ric_rate_um_s: float = _img("ric_rate", _X0 * _S.omega0, "µm/s",
                                "clearance ramp dRIC/dt (from the start at rest)")
    damping_ns_m: float = _img("c", _S.c0, "N·s/m", "viscous damping c")
    a_in_um: float = _img("a_in", _X0, "µm", "inner-race waviness amplitude")
    n_in: int = _f(ModelParams().n_in, 0, 200, "", "inner-race waviness order", integer=True)
    a_out_um: float = _img("a_out", _X0, "µm", "outer-race waviness amplitude")
    n_out: int = _f(ModelParams().n_out, 0, 200, "", "outer-race waviness order", integer=True)


def to_model(op: OperatingPoint, bearing: Bearing = _DEFAULT_BEARING, *, damping=None) -> ModelParams:
    """Engineering units → :class:`ModelParams`.

    ``damping`` optionally overrides ``op.damping_ns_m`` with a damping law
    (:mod:`bearing_app.dynamics.damping`) evaluated at ``op.ric_um``; the result is validated against the
    ModelParams bounds, so an out-of-range physical value fails with the dimensionless range named.
    """
    s = scales(bearing)
    if damping is None:
        c = op.damping_ns_m / s.c0
    else:
        from .damping import as_law
        c = as_law(damping).c(op.ric_um)
    return ModelParams(
        z=bearing.z, gamma=bearing.gamma,
        omega=op.speed_rpm * (2.0 * math.pi / 60.0) / s.omega0,
        fx=op.load_x_n / s.f0, fy=op.load_y_n / s.f0,
        ecc=op.ecc_um / bearing.x0_um, ric=op.ric_um / bearing.x0_um,
        ric_rate=op.ric_rate_um_s / (bearing.x0_um * s.omega0), c=c,
        a_in=op.a_in_um / bearing.x0_um, n_in=op.n_in,
        a_out=op.a_out_um / bearing.x0_um, n_out=op.n_out)


def to_physical(params: ModelParams, bearing: Bearing = _DEFAULT_BEARING) -> OperatingPoint:
    """:class:`ModelParams` → engineering units (the inverse of :func:`to_model`).

    The geometry (Z, γ) is not part of an operating point; it belongs to ``bearing``. If they
    disagree, the conversion is refused rather than silently mixing two bearings.
    """
    if params.z != bearing.z or not math.isclose(params.gamma, bearing.gamma, rel_tol=1e-12):
        raise ValueError(
            f"ModelParams (z={params.z}, gamma={params.gamma:.6g}) do not describe this Bearing "
            f"(z={bearing.z}, gamma={bearing.gamma:.6g}); pass the matching Bearing")
    s = scales(bearing)
    return OperatingPoint(
        speed_rpm=params.omega * s.omega0 * 60.0 / (2.0 * math.pi),
        load_x_n=params.fx * s.f0, load_y_n=params.fy * s.f0,
        ecc_um=params.ecc * bearing.x0_um, ric_um=params.ric * bearing.x0_um,
        ric_rate_um_s=params.ric_rate * bearing.x0_um * s.omega0,
        damping_ns_m=params.c * s.c0,
        a_in_um=params.a_in * bearing.x0_um, n_in=params.n_in,
        a_out_um=params.a_out * bearing.x0_um, n_out=params.n_out)
