"""A mystery bearing: a simulated vibration record at a hidden clearance, for trying
:func:`bearing_app.study.diagnose.diagnose` on a case whose answer is known but sealed (docs/diagnose.md).

:func:`mystery_signal` draws, from its seed alone,

* the clearance RIC uniformly over 1–50 µm (the range of the paper's sweep) and the damping law
  ("constant" or "stepped", even odds) — both **sealed**;
* the shaft speed (6800–8400 rpm, to 10 rpm) and the vertical load (100–140 N, to 1 N), the
  band where the 6309's response depends on its clearance (notebooks/04_operating_point.ipynb) —
  **given**, as a tachometer and the machine's weight would give them;
* the length of the discarded run-in (τ 1000–2000, so the record is not the reference's window
  of the motion) and white sensor noise of 0–10 % of the signal's RMS — sealed.

The record is X″ in m/s² sampled at ``fs_hz`` (25.6 kHz by default, a common accelerometer
rate). The answer's ``repr`` shows nothing until :meth:`SealedAnswer.reveal`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._validation import check_int, check_real
from ..dynamics.damping import as_law
from ..dynamics.integrator import simulate
from ..dynamics.params import Bearing, SimConfig
from ..dynamics.units import OperatingPoint, accel_si, scales, to_model
from .signal_checks import FS_HZ

__all__ = ["mystery_signal", "MysterySignal", "SealedAnswer", "MYSTERY_RANGES"]

#: What a mystery may be: (low, high) of each drawn quantity.
MYSTERY_RANGES = {"ric_um": (1.0, 50.0), "speed_rpm": (6800.0, 8400.0), "load_n": (100.0, 140.0),
                  "noise_rms_fraction": (0.0, 0.1), "t_transient": (1000.0, 2000.0)}


class SealedAnswer:
    """The hidden truth of a mystery signal; its repr tells nothing until :meth:`reveal`."""

    def __init__(self, values: dict):
        self._values = dict(values)
        self._revealed = False

    def reveal(self) -> dict:
        """The clearance (µm), damping law, noise level and run-in of the mystery."""
        self._revealed = True
        return dict(self._values)

    def __repr__(self) -> str:
        if not self._revealed:
            return "SealedAnswer(hidden: call .reveal() to see the clearance)"
        return f"SealedAnswer({self._values})"


@dataclass(frozen=True, eq=False)
class MysterySignal:
    """A mystery record with what an engineer would know about it, and the sealed answer."""

    signal: np.ndarray = field(repr=False)
    fs_hz: float
    speed_rpm: float
    load_n: float
    units: str
    seed: int
    answer: SealedAnswer

    @property
    def duration_s(self) -> float:
        return self.signal.size / self.fs_hz


def mystery_signal(seed: int, *, duration_s: float = 1.0, fs_hz: float = 25600.0,
                   noise: float | None = None, law: str | None = None, ric_um: float | None = None,
                   speed_rpm: float | None = None, load_n: float | None = None,
                   ric_rate_um_s: float = 0.0) -> MysterySignal:
    """A simulated record at a hidden clearance (see the module's description).

    ``noise`` (fraction of the RMS), ``law``, ``ric_um``, ``speed_rpm`` and ``load_n`` override what the
    seed draws (a benchmark sweeping one of them); ``ric_rate_um_s`` lets the clearance drift
    during the record (0: fixed). Everything else comes from ``seed`` alone.
    """
    seed = check_int("seed", seed, 0, 2 ** 63 - 1)
    duration_s = check_real("duration_s", duration_s, 0.01, 600.0, unit="s")
    fs_hz = FS_HZ.check("fs_hz", fs_hz)
    rng = np.random.default_rng(seed)
    draw = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in MYSTERY_RANGES.items()}
    law_name = ("constant", "stepped")[int(rng.integers(2))]
    truth = {
        "ric_um": draw["ric_um"] if ric_um is None else check_real("ric_um", ric_um, 0, 100, unit="µm"),
        "law": law_name if law is None else as_law(law).name,
        "noise_rms_fraction": draw["noise_rms_fraction"] if noise is None
        else check_real("noise", noise, 0.0, 1.0),
        "t_transient": draw["t_transient"], "ric_rate_um_s": float(ric_rate_um_s), "seed": seed}
    speed = round(draw["speed_rpm"], -1) if speed_rpm is None else float(speed_rpm)
    load = float(round(draw["load_n"])) if load_n is None else float(load_n)
    bearing = Bearing()
    op = OperatingPoint(speed_rpm=speed, load_x_n=load, ric_um=truth["ric_um"],
                        ric_rate_um_s=truth["ric_rate_um_s"])
    params = to_model(op, bearing, damping=truth["law"])
    n = int(round(duration_s * fs_hz))
    dt = scales(bearing).omega0 / fs_hz
    tr = simulate(params, SimConfig(dt=dt, n_samples=max(n, 100), t_transient=truth["t_transient"]))
    if not tr.success:        # not reached in the drawn ranges; said plainly if it ever is
        raise RuntimeError(f"the mystery simulation failed: {tr.message}")
    x = accel_si(np.asarray(tr.ax[:n]), bearing)
    rms = math.sqrt(float(np.mean(x * x)))
    x = x + truth["noise_rms_fraction"] * rms * rng.standard_normal(x.size)
    x.setflags(write=False)
    return MysterySignal(signal=x, fs_hz=fs_hz, speed_rpm=speed, load_n=load, units="m/s2",
                         seed=seed, answer=SealedAnswer(truth))
