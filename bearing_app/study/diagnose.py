"""Which clearance would make a measured vibration? A posterior over RIC from RQA windows
(docs/diagnose.md).

:func:`diagnose` takes a record of vertical acceleration, its sampling rate and the machine's
speed and load, and

1. checks the record (:func:`bearing_app.study.signal_checks.check_signal`), converts it to the
   model's dimensionless X″ and brings it to the model's sampling grid Δτ of the default preset
   (band-limited and resampled with ``scipy.signal.resample_poly``): the signal moves to the
   reference's grid, not the reverse, because one cached reference serves every record taken at
   that operating point;
2. splits it into consecutive windows of N + (m − 1)τ samples and runs the RQA of each;
3. builds (or loads from the cache) the reference: :func:`bearing_app.study.sweep.sweep` with
   ``windows = K`` over a fine RIC grid at the same bearing, speed and load
   (:mod:`bearing_app.study.reference`);
4. scores the record's windows at each grid RIC with the reference's density (a Gaussian with
   shrunk, locally pooled covariance, in standardised quantifier space), turns the scores into a
   posterior (flat prior unless given), and reports MAP, the 90 % credible interval, the
   posterior mass of each clearance class, which measures carried the decision, whether the
   windows resemble any simulated clearance at all, and a trend over blocks of windows;
5. tempers the likelihood by the λ that makes the reference's own held-out runs covered by
   their 90 % intervals 90 % of the time (:mod:`bearing_app.study.calibration`).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from .._fields import field_specs
from .._validation import check_choice, check_int
from ..dynamics.damping import as_law
from ..dynamics.params import SimConfig
from ..dynamics.units import OperatingPoint, scales, to_model
from ..recurrence.measures import MEASURES, RQASettings, rqa
from .bearings import BearingType, bearing_type
from .calibration import calibrate
from .diagnosis import Diagnosis
from .presets import DEFAULT
from .reference import (DEFAULT_MEASURES, DEFAULT_WINDOWS, WINDOWS, Density, build_reference,
                        check_measures)
from .signal_checks import FS_HZ, check_signal
from .point import resolve_cache
from .sweep import check_grid

__all__ = ["diagnose", "UNITS", "G0", "to_model_grid", "window_quantifiers",
           "TREND_BLOCK", "P_IN_RANGE"]

#: Standard gravity, m/s² per g (ISO 80000-3).
G0 = 9.80665
UNITS = {"m/s2": 1.0, "g": G0}
#: Windows per block of the trend (≈ 1 s of signal at the default sampling).
TREND_BLOCK = 7
#: The windows lie outside the reference when the χ² test of their Mahalanobis distances to
#: the best clearance's density has a p-value below this (docs/diagnose.md §4).
P_IN_RANGE = 1e-3


def _default_grid(bt: BearingType) -> np.ndarray:
    """0.5 µm over the span of the bearing's clearance classes."""
    cls = bt.classes
    lo, hi = min(c.lo_um for c in cls), max(c.hi_um for c in cls)
    return np.round(np.arange(lo, hi + 0.25, 0.5), 10)


def to_model_grid(x: np.ndarray, fs_hz: float, fs_model_hz: float) -> tuple[np.ndarray, float]:
    """``x`` band-limited and resampled from ``fs_hz`` to ≈ ``fs_model_hz`` (polyphase, the
    ratio a fraction of denominator ≤ 1000); returns the samples and the rate reached."""
    from scipy.signal import resample_poly
    ratio = Fraction(fs_model_hz / fs_hz).limit_denominator(1000)
    if ratio == 1:
        return np.array(x, dtype=np.float64), fs_hz
    y = resample_poly(x, ratio.numerator, ratio.denominator)
    return y, fs_hz * ratio.numerator / ratio.denominator


def window_quantifiers(y: np.ndarray, n: int, settings: RQASettings, a0: float) -> dict:
    """Per consecutive window of ``n`` samples of the dimensionless ``y``: the 13 measures,
    ``rms_m_s2`` and ``peak_m_s2`` (``a0`` m/s² per unit), as arrays of one value per window."""
    n_win = y.size // n
    out = {k: np.empty(n_win) for k in (*MEASURES, "rms_m_s2", "peak_m_s2")}
    for w in range(n_win):
        seg = y[w * n:(w + 1) * n]
        try:
            res = rqa(seg, settings=settings)
            vals = {k: float(res[k]) for k in MEASURES}
        except ValueError:          # a window the RQA cannot take (e.g. constant): NaN
            vals = {k: math.nan for k in MEASURES}
        for k, v in vals.items():
            out[k][w] = v
        out["rms_m_s2"][w] = math.sqrt(float(np.mean(seg * seg))) * a0
        out["peak_m_s2"][w] = float(np.max(np.abs(seg))) * a0
    return out


def _check_inputs(fs_hz, speed_rpm, load_n, units, law):
    fs_hz = FS_HZ.check("fs_hz", fs_hz)
    op = OperatingPoint()
    specs = field_specs(OperatingPoint)
    speed_rpm = specs["speed_rpm"].check("speed_rpm", speed_rpm)
    load_n = specs["load_x_n"].check("load_n", load_n)
    if speed_rpm <= 0:
        raise ValueError(f"speed_rpm = {speed_rpm:g} must be above 0 (rpm): a still shaft "
                         "makes no clearance-dependent vibration")
    units = check_choice("units", units, tuple(UNITS))
    law = as_law(law)
    return fs_hz, op.replace(speed_rpm=speed_rpm, load_x_n=load_n), units, law


def _sim(settings: RQASettings, dt, n_rp):
    """The preset's simulation with ``dt`` and ``n_rp`` vectors (None: the preset's)."""
    specs = field_specs(SimConfig)
    n = DEFAULT.n_rp if n_rp is None else field_specs(DEFAULT)["n_rp"].check("n_rp", n_rp)
    sim = DEFAULT.sim if dt is None else DEFAULT.sim.replace(dt=specs["dt"].check("dt", dt))
    return sim.replace(n_samples=n + (settings.m - 1) * settings.tau)


def _record_windows(signal, units, fs_hz, fs_model, sim, settings, s):
    """The checked record in m/s², the rate it was resampled to, and its windows' quantifiers."""
    if fs_hz < fs_model * (1 - 1e-9):
        raise ValueError(f"fs_hz = {fs_hz:g} Hz is below the model's sampling rate "
                         f"{fs_model:.6g} Hz (Δτ = {sim.dt:g}): the record lacks the upper band "
                         "the reference has; record at a higher rate")
    n_win = sim.n_samples
    x = check_signal(signal, "signal") * UNITS[units]
    need = int(math.ceil(n_win * fs_hz / fs_model)) + 1
    if x.size < need:
        raise ValueError(f"signal has {x.size} samples ({1e3 * x.size / fs_hz:.3g} ms at "
                         f"{fs_hz:g} Hz); one RQA window needs {need} ({1e3 * need / fs_hz:.3g} "
                         "ms): record longer")
    y, fs_reached = to_model_grid(x, fs_hz, fs_model)
    quant = window_quantifiers(y / s.a0, n_win, settings, s.a0)
    return x, fs_reached, quant


def _check_prior(prior, n: int) -> np.ndarray:
    if prior is None:
        return np.full(n, 1.0 / n)
    p = np.asarray(prior, dtype=float)
    if p.shape != (n,) or not np.all(np.isfinite(p)) or np.any(p < 0) or p.sum() <= 0:
        raise ValueError(f"prior must be {n} finite non-negative weights, one per grid "
                         "clearance, not all zero")
    return p / p.sum()


def diagnose(signal, fs_hz, speed_rpm, load_n, *, units="m/s2", bearing=None, law="stepped",
             ric_um=None, windows=None, measures=None, rqa=None, prior=None, dt=None,
             n_rp=None, trend_block: int = TREND_BLOCK, cache="default",
             workers=None, progress=None, nice: int = 0) -> Diagnosis:
    """A posterior over the radial internal clearance of the bearing that made ``signal``.

    Parameters
    ----------
    signal : 1-D vertical acceleration, in ``units`` ("m/s2" or "g")
    fs_hz : its sampling rate; at least the model's rate (≈ 11.1 kHz for the 6309)
    speed_rpm, load_n : shaft speed and vertical load (weight + radial load) of the record
    bearing : None (the 6309), a designation of :data:`bearing_app.study.bearings.BEARINGS` or a
        :class:`~bearing_app.study.bearings.BearingType`
    law : the damping law of the reference ("stepped", "constant", … or a DampingLaw)
    ric_um : the reference's clearance grid in µm (default: 0.5 µm over the span of the
        bearing's C2–C4 classes)
    windows : K, windows per clearance in the reference (default 8)
    measures : the quantifiers compared (default :data:`~bearing_app.study.reference.DEFAULT_MEASURES`)
    rqa : RQASettings of the windows and the reference (default: the app's)
    dt, n_rp : the model grid Δτ and the RQA vectors N per window (default: the app's 0.2 and
        1500); :func:`bearing_app.dynamics.sampling.from_rate` converts a rate in kHz and a
        window in ms to them
    prior : weights over the grid (default flat)
    trend_block : windows per block of :attr:`Diagnosis.trend`
    cache, workers, nice : as for :func:`~bearing_app.study.sweep.sweep`
    progress : ``progress(done, total)`` as the reference's clearances are computed (a cached
        reference: once, done = total)
    """
    fs_hz, op, units, law_obj = _check_inputs(fs_hz, speed_rpm, load_n, units, law)
    bt = bearing_type("6309" if bearing is None else bearing)
    model_bearing = bt.model()
    settings = DEFAULT.rqa if rqa is None else rqa
    if not isinstance(settings, RQASettings):
        raise ValueError(f"rqa must be an RQASettings, got {type(settings).__name__}")
    k_ref = DEFAULT_WINDOWS if windows is None else WINDOWS.check("windows", windows)
    names = check_measures(DEFAULT_MEASURES if measures is None else measures)
    trend_block = check_int("trend_block", trend_block, 1, 10 ** 6)
    grid = _default_grid(bt) if ric_um is None else check_grid(ric_um, bt.model())
    prior_w = _check_prior(prior, grid.size)

    sim = _sim(settings, dt, n_rp)
    s = scales(model_bearing)
    fs_model = s.omega0 / sim.dt
    x, fs_reached, quant = _record_windows(signal, units, fs_hz, fs_model, sim, settings, s)
    n_win = sim.n_samples

    base = to_model(op, model_bearing, damping=law_obj)
    ref = build_reference(grid, law_obj, base, sim, settings, model_bearing, k_ref, names,
                          cache=cache, workers=workers, progress=progress, nice=nice)
    density = Density(ref)
    yq = np.column_stack([quant[k] for k in density.names])
    ok = np.all(np.isfinite(yq), axis=1)
    store = resolve_cache(cache)
    n_ok = int(ok.sum())
    cal = calibrate(ref, n_ok, store)
    cal_block = calibrate(ref, trend_block, store) if n_ok >= 2 * trend_block else None
    inputs = {"fs_hz": fs_hz, "speed_rpm": op.speed_rpm, "load_n": op.load_x_n, "units": units,
              "bearing": bt.name, "bearing_model": model_bearing.to_dict(),
              "bearing_source": bt.source, "law": law_obj.to_dict(), "ric_um": [float(r) for r in grid],
              "windows": k_ref, "measures": list(names), "rqa": settings.to_dict(),
              "prior": None if prior is None else [float(p) for p in prior_w],
              "trend_block": trend_block, "n_samples": int(x.size),
              "resampled_hz": fs_reached, "model_dt": sim.dt, "window_samples": n_win,
              "n_rp": n_win - (settings.m - 1) * settings.tau}
    return Diagnosis.from_scores(density, yq[ok], prior_w, inputs, bt.classes,
                                 calibration=cal, block_calibration=cal_block,
                                 window_rows={k: v[ok] for k, v in quant.items()},
                                 window_index=np.flatnonzero(ok),
                                 n_dropped=int((~ok).sum()), block=trend_block,
                                 window_s=n_win / fs_model, p_in_range=P_IN_RANGE)
