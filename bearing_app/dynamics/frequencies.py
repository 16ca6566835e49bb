"""Characteristic bearing frequencies (docs/model.md §1), zero contact angle.

With f_s = Ω/2π the shaft frequency and γ = D/d_p:

    FTF  = f_s (1 − γ)/2          fundamental train (cage) frequency
    BPFO = Z · FTF                ball pass frequency, outer race
    BPFI = (Z/2) f_s (1 + γ)      ball pass frequency, inner race
    BSF  = f_s (d_p/2D)(1 − γ²)   ball spin frequency

:func:`characteristic_frequencies` returns them in Hz for a speed in rpm;
:func:`characteristic_frequencies_dimless` returns them in cycles per dimensionless time unit
(multiply by ω0 to get Hz), for spectra of the dimensionless signal.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from .._validation import check_int, check_real
from .params import Bearing, ModelParams

__all__ = ["CharacteristicFrequencies", "characteristic_frequencies",
           "characteristic_frequencies_dimless"]


@dataclass(frozen=True)
class CharacteristicFrequencies:
    shaft: float
    ftf: float
    bpfo: float
    bpfi: float
    bsf: float

    def as_dict(self) -> dict[str, float]:
        return asdict(self)

    def scaled(self, factor: float) -> "CharacteristicFrequencies":
        return CharacteristicFrequencies(**{k: v * factor for k, v in asdict(self).items()})


def _from_shaft(f_s: float, z: int, gamma: float) -> CharacteristicFrequencies:
    ftf = 0.5 * f_s * (1.0 - gamma)
    return CharacteristicFrequencies(
        shaft=f_s, ftf=ftf, bpfo=z * ftf, bpfi=0.5 * z * f_s * (1.0 + gamma),
        bsf=f_s / (2.0 * gamma) * (1.0 - gamma * gamma))


def characteristic_frequencies(speed_rpm: float, bearing: Bearing | None = None
                               ) -> CharacteristicFrequencies:
    """FTF, BPFO, BPFI, BSF (and the shaft frequency) in Hz at ``speed_rpm``."""
    bearing = Bearing() if bearing is None else bearing
    speed_rpm = check_real("speed_rpm", speed_rpm, 0.0, 1e6, unit="rpm")
    return _from_shaft(speed_rpm / 60.0, bearing.z, bearing.gamma)


def characteristic_frequencies_dimless(params: ModelParams) -> CharacteristicFrequencies:
    """The same in cycles per dimensionless time unit (f̃ = ω̃/2π for the shaft)."""
    z = check_int("z", params.z, 3, 64)
    gamma = check_real("gamma", params.gamma, 0.0, 1.0, lo_open=True, hi_open=True)
    return _from_shaft(params.omega / (2.0 * math.pi), z, gamma)
