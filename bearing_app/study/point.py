"""One operating point, end to end and cached: simulate, take X″, run the RQA, summarise.

This is what a sweep does at each (law, RIC) and what ``bearing-app rqa`` does for one point;
both go through the point cache. (The app computes its current point itself, because it also
needs the recurrence matrix for the plot; it caches only the trajectory.)

* :func:`cached_simulate` — a :class:`~bearing_app.dynamics.integrator.Trajectory`, cached by (params, sim).
* :func:`analyse_point` — a :class:`PointResult`: the 13 RQA measures of the steady-state
  vertical acceleration, the ε used, signal statistics (RMS and peak of X″, dimensionless and
  in m/s²; fraction of samples with no ball in contact) and the success flag. A failed
  simulation or an RQA that cannot be computed gives ``success=False`` and NaN measures.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

from ._flight import FLIGHT
from .cache import EntryKey, ResultCache, default_cache, entry_key
from ..dynamics.params import Bearing, ModelParams, SimConfig
from ..recurrence.measures import MEASURES, RQASettings, rqa
from ..dynamics.integrator import Trajectory, simulate
from ..dynamics.units import scales

__all__ = ["PointResult", "analyse_point", "cached_simulate", "STAT_COLUMNS", "resolve_cache",
           "analyse_samples", "failed_point", "point_inputs", "get_point", "put_point",
           "compute_point", "point_arrays", "point_from_arrays"]

#: Signal statistics reported next to the measures.
STAT_COLUMNS = ("rms", "peak", "rms_m_s2", "peak_m_s2", "contact_loss")

_TRAJ_FIELDS = ("t", "x", "y", "vx", "vy", "ax", "ay", "contacts")
_TRAJ_STATS = ("status", "n_valid", "n_rhs", "n_steps", "n_rejected")


def resolve_cache(cache) -> ResultCache | None:
    """``"default"`` → the process cache, None/False → no caching, a ResultCache → itself."""
    if cache == "default":
        return default_cache()
    if cache is None or cache is False:
        return None
    if isinstance(cache, ResultCache):
        return cache
    raise ValueError(f"cache = {cache!r} must be 'default', None or a ResultCache")


def _sim_inputs(params: ModelParams, sim: SimConfig) -> dict:
    return {"params": params.to_dict(), "sim": sim.to_dict()}


def cached_simulate(params: ModelParams, sim: SimConfig, cache="default") -> Trajectory:
    """:func:`~bearing_app.dynamics.integrator.simulate`, through the cache (kind ``"trajectory"``).
    Concurrent calls for the same run share one computation (:mod:`._flight`)."""
    store = resolve_cache(cache)
    if store is None:
        return simulate(params, sim)
    inputs = _sim_inputs(params, sim)

    def stored():
        entry = store.get("trajectory", inputs)
        if entry is None:
            return None
        a = entry.arrays
        stats = {k: int(a[k]) for k in _TRAJ_STATS}
        return Trajectory(**{k: a[k] for k in _TRAJ_FIELDS}, success=stats["status"] == 0,
                          message=str(entry.meta.get("message", "")), params=params,
                          config=sim, **stats)

    def compute():
        tr = stored()            # a flight that has just landed stored it
        if tr is None:
            tr = simulate(params, sim)
            store.put("trajectory", inputs,
                      {**tr.arrays(), **{k: np.array(getattr(tr, k)) for k in _TRAJ_STATS}},
                      {"message": tr.message})
        return tr
    tr = stored()
    if tr is not None:
        return tr
    return FLIGHT.do(json.dumps(["trajectory", inputs, id(store)], sort_keys=True,
                                default=str), compute)


@dataclass(frozen=True)
class PointResult:
    """RQA measures and signal statistics of one operating point."""

    measures: dict[str, float]
    eps: float
    stats: dict[str, float]
    success: bool
    message: str
    params: ModelParams = field(repr=False)


def _nan_measures() -> dict[str, float]:
    return {k: math.nan for k in MEASURES}


def _compute_point(params: ModelParams, sim: SimConfig, settings: RQASettings,
                   bearing: Bearing) -> PointResult:
    # The point result is what gets cached; its trajectory is not (a sweep would write 100
    # trajectories of ~100 kB that nothing reads back).
    tr = simulate(params, sim)
    if not tr.success:
        return failed_point(params, f"simulation failed: {tr.message}")
    return analyse_samples(np.asarray(tr.ax), np.asarray(tr.contacts), params, settings, bearing)


def failed_point(params: ModelParams, message: str) -> PointResult:
    """The result of a point whose samples could not be computed: NaN everywhere."""
    return PointResult(_nan_measures(), math.nan, {k: math.nan for k in STAT_COLUMNS}, False,
                       message, params)


def analyse_samples(ax: np.ndarray, contacts: np.ndarray, params: ModelParams,
                    settings: RQASettings, bearing: Bearing) -> PointResult:
    """RQA and statistics of samples of X″ (and the matching contact counts)."""
    a0 = scales(bearing).a0
    rms, peak = float(np.sqrt(np.mean(ax * ax))), float(np.max(np.abs(ax)))
    stats = {"rms": rms, "peak": peak, "rms_m_s2": rms * a0, "peak_m_s2": peak * a0,
             "contact_loss": float(np.mean(contacts == 0))}
    try:
        res = rqa(ax, settings=settings)
    except ValueError as exc:
        return PointResult(_nan_measures(), math.nan, stats, False, f"RQA failed: {exc}", params)
    return PointResult({k: float(res[k]) for k in MEASURES}, float(res.eps), stats, True, "ok",
                       params)


def point_inputs(params: ModelParams, sim: SimConfig, settings: RQASettings,
                 bearing: Bearing) -> dict:
    """The cache inputs of one point (kind ``"point"``)."""
    return {**_sim_inputs(params, sim), "rqa": settings.to_dict(), "bearing": bearing.to_dict()}


def point_arrays(res: PointResult) -> dict[str, np.ndarray]:
    """A PointResult as the arrays of its cache entry (its message goes in the entry's meta)."""
    return {**{k: np.float64(v) for k, v in res.measures.items()}, "eps": np.float64(res.eps),
            **{k: np.float64(v) for k, v in res.stats.items()}, "success": np.bool_(res.success)}


def point_from_arrays(a, message: str, params: ModelParams) -> PointResult:
    """The inverse of :func:`point_arrays`."""
    return PointResult({k: float(a[k]) for k in MEASURES}, float(a["eps"]),
                       {k: float(a[k]) for k in STAT_COLUMNS}, bool(a["success"]), str(message),
                       params)


def get_point(store: ResultCache, key: EntryKey, params: ModelParams):
    """The PointResult cached under ``key`` (:func:`~bearing_app.study.cache.entry_key`), or
    None."""
    entry = store.get_keyed(key)
    if entry is None:
        return None
    return point_from_arrays(entry.arrays, entry.meta.get("message", ""), params)


def put_point(store: ResultCache, key: EntryKey, res: PointResult) -> None:
    store.put_keyed(key, point_arrays(res), {"message": res.message})


def compute_point(params: ModelParams, sim: SimConfig, settings: RQASettings,
                  bearing: Bearing) -> PointResult:
    """The point computed, not cached (what a worker of a distributed map runs)."""
    settings.check_length(sim.n_samples)
    return _compute_point(params, sim, settings, bearing)


def analyse_point(params: ModelParams, sim: SimConfig | None = None,
                  settings: RQASettings | None = None, *, bearing: Bearing | None = None,
                  cache="default") -> PointResult:
    """Simulate ``params``, run the RQA of X″ and summarise (cached, kind ``"point"``)."""
    sim = SimConfig() if sim is None else sim
    settings = RQASettings() if settings is None else settings
    bearing = Bearing() if bearing is None else bearing
    settings.check_length(sim.n_samples)
    store = resolve_cache(cache)
    if store is not None:
        key = entry_key("point", point_inputs(params, sim, settings, bearing))
        hit = get_point(store, key, params)
        if hit is not None:
            return hit
    res = _compute_point(params, sim, settings, bearing)
    if store is not None:
        put_point(store, key, res)
    return res
