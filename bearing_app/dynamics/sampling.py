"""The sampling of a record in an engineer's terms — a rate in kHz and a window in ms — and in
the model's: the step Δτ and the number of samples N (docs/model.md §3, docs/diagnose.md §1).

Time in the model is τ = ω0·t (:func:`~bearing_app.dynamics.units.scales`), so a rate f gives
Δτ = ω0/f and a window of T seconds N = round(T·f) samples. Both directions are here, for one
bearing, with the ranges the front ends offer (:data:`RATE_KHZ`, :data:`WINDOW_MS`).
"""

from __future__ import annotations

from dataclasses import dataclass

from .._fields import FieldSpec
from .params import Bearing, SimConfig, field_specs
from .units import scales

__all__ = ["RATE_KHZ", "WINDOW_MS", "Sampling", "from_rate", "from_model"]

#: Sampling rate of the model grid, kHz: above 0, at most 1 MHz.
RATE_KHZ = FieldSpec(0.0, 1000.0, "kHz", "sampling rate", lo_open=True)
#: Length of one analysis window, ms: above 0, at most 60 s.
WINDOW_MS = FieldSpec(0.0, 60_000.0, "ms", "window length", lo_open=True)
_SIM = field_specs(SimConfig)

_DEFAULT = Bearing()


@dataclass(frozen=True)
class Sampling:
    """One sampling, both ways: ``dt`` (Δτ) and ``n_samples`` (N), ``rate_khz`` and
    ``window_ms`` (the window as N samples, so it may differ from the one asked by < 1 step)."""

    dt: float
    n_samples: int
    rate_khz: float
    window_ms: float

    def text(self) -> str:
        return (f"{self.rate_khz:.4g} kHz, {self.window_ms:.4g} ms ↔ Δτ = {self.dt:.4g}, "
                f"N = {self.n_samples} samples")


def from_rate(rate_khz, window_ms, bearing: Bearing = _DEFAULT) -> Sampling:
    """Δτ and N of a rate (kHz) and a window (ms) for ``bearing``; a ValueError names the
    parameter when Δτ or N falls outside SimConfig's ranges."""
    rate_khz = RATE_KHZ.check("rate_khz", rate_khz)
    window_ms = WINDOW_MS.check("window_ms", window_ms)
    omega0 = scales(bearing).omega0
    dt = omega0 / (1e3 * rate_khz)
    n = int(round(window_ms * rate_khz))
    spec_dt, spec_n = _SIM["dt"], _SIM["n_samples"]
    if not (spec_dt.lo < dt <= spec_dt.hi):
        lo_khz = omega0 / spec_dt.hi / 1e3
        raise ValueError(f"rate_khz = {rate_khz:g} kHz gives Δτ = {dt:.3g}, outside "
                         f"({spec_dt.lo:g}, {spec_dt.hi:g}]: the rate must be at least "
                         f"{lo_khz:.3g} kHz for this bearing")
    if not (spec_n.lo <= n <= spec_n.hi):
        raise ValueError(f"window_ms = {window_ms:g} ms at {rate_khz:g} kHz is {n} samples; "
                         f"N must lie in [{spec_n.lo:g}, {spec_n.hi:g}]: a window of "
                         f"{spec_n.lo / rate_khz:.3g} to {spec_n.hi / rate_khz:.4g} ms")
    return Sampling(dt, n, 1e-3 * omega0 / dt, n / rate_khz)


def from_model(dt, n_samples, bearing: Bearing = _DEFAULT) -> Sampling:
    """The rate (kHz) and window (ms) of a model sampling Δτ, N for ``bearing``."""
    dt = _SIM["dt"].check("dt", dt)
    n = _SIM["n_samples"].check("n_samples", n_samples)
    rate_khz = scales(bearing).omega0 / dt / 1e3
    return Sampling(dt, n, rate_khz, n / rate_khz)
