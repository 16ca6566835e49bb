"""One operating point as K consecutive windows of one run, with surrogates (cached per window).

The run of a point with ``windows = K`` is one simulation from rest: the transient, then K·n
samples, n = ``sim.n_samples`` (the samples one RQA needs). Window k is samples [k·n, (k+1)·n)
after the transient; each window gets its own RQA and statistics. For K = 1 this is exactly
:func:`bearing_app.study.point.analyse_point` (same run, same numbers, same cache entry).

Why the cache is per window and knows which window is the last: the adaptive integrator's step
sequence does not depend on where the run ends except for its final step, which is shortened to
land on the last sample. So every window but the last is bit for bit the same in any longer run,
and is cached under (point, k, interior); the last window of a run is cached under (point, k,
final). A sweep with more windows reuses the RQA of every interior window a smaller K computed
(the simulation itself is run again: its state at the end of the shorter run is not kept).

Surrogates (``surrogates = S``): S iAAFT surrogates of each window
(:func:`bearing_app.recurrence.surrogates.iaaft`), each analysed with the same RQA settings;
cached per (window, S, seed). Their seed is derived from ``seed``, the window's index and the
point's cache key, so two points or two windows never share random phases and the same inputs
give the same surrogates.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from .._fields import field_specs
from .._priority import checkpoint
from .._validation import check_int
from .presets import WINDOWS_SPEC
from ..dynamics.integrator import simulate
from ..dynamics.params import Bearing, ModelParams, SimConfig
from ..recurrence.measures import MEASURES, RQASettings, rqa
from ..recurrence.surrogates import check_seed, check_surrogate_count, iaaft
from ._flight import FLIGHT
from .cache import entry_key, make_key
from .point import (PointResult, analyse_samples, failed_point, get_point, point_inputs,
                    put_point, resolve_cache)

__all__ = ["WindowsResult", "analyse_windows", "check_windows", "check_surrogates",
           "SURROGATE_MAX_ITER", "window_keys", "window_points"]

#: iAAFT rounds per surrogate at most in a sweep (docs/rqa.md §5: the spectrum is within ≈ 7 % at
#: 100 rounds for the impacting bearing, ≈ 5 % at the fixed point after ≈ 500, for 5× the time).
SURROGATE_MAX_ITER = 100


def check_windows(windows, n_samples: int) -> int:
    """K: an integer ≥ 1 with K·n_samples inside SimConfig.n_samples' range."""
    hi = int(field_specs(SimConfig)["n_samples"].hi) // int(n_samples)
    hi = max(1, min(int(WINDOWS_SPEC.hi), hi))
    k = check_int("windows", windows, 1, hi)
    return k


def check_surrogates(surrogates) -> int:
    return check_surrogate_count("surrogates", surrogates)


@dataclass(frozen=True)
class WindowsResult:
    """The K windows of one point and, per window, the RQA measures of its S surrogates."""

    windows: tuple[PointResult, ...]
    surrogate_measures: np.ndarray      # (K, S, len(MEASURES))
    surrogate_eps: np.ndarray           # (K, S)
    params: ModelParams


def _window_inputs(base: dict, k: int, final: bool) -> tuple[str, dict]:
    if k == 0 and final:          # the K = 1 run: today's point entry
        return "point", base
    return "window", {**base, "window": k, "final": final}


def window_keys(base: dict, n_win: int) -> list[tuple[str, dict]]:
    """The cache (kind, inputs) of each of the K windows of the point whose
    :func:`~bearing_app.study.point.point_inputs` are ``base``."""
    return [_window_inputs(base, k, k == n_win - 1) for k in range(n_win)]


def window_points(tr, params: ModelParams, settings: RQASettings, bearing: Bearing,
                  n_win: int, need) -> list:
    """The PointResult of each window k of the run ``tr`` (K·n samples) with ``need[k]``,
    None for the others; a window the run did not reach is a failed point."""
    n = tr.config.n_samples // n_win
    ax, contacts = np.asarray(tr.ax), np.asarray(tr.contacts)
    out = []
    for k in range(n_win):
        if need[k]:
            checkpoint()      # background work: an interactive point first
        valid = tr.success if n_win == 1 else tr.n_valid >= (k + 1) * n
        sl = slice(k * n, (k + 1) * n)
        out.append(None if not need[k] else
                   analyse_samples(np.ascontiguousarray(ax[sl]), contacts[sl], params, settings,
                                   bearing) if valid
                   else failed_point(params, f"simulation failed: {tr.message}"))
    return out


def _surrogate_seed(seed: int, kind: str, inputs: dict, k: int) -> int:
    word = int(make_key(kind, inputs)[:15], 16)
    state = np.random.SeedSequence([seed, k, word]).generate_state(2, np.uint32)
    return int(state[0]) << 31 | int(state[1]) >> 1


def analyse_windows(params: ModelParams, sim: SimConfig, settings: RQASettings, *,
                    windows: int = 1, surrogates: int = 0, seed: int = 0,
                    bearing: Bearing | None = None, cache="default") -> WindowsResult:
    """The K windows of ``params``' run and their surrogates (module docstring)."""
    bearing = Bearing() if bearing is None else bearing
    settings.check_length(sim.n_samples)
    n_win = check_windows(windows, sim.n_samples)
    n_sur = check_surrogates(surrogates)
    seed = check_seed(seed)
    store = resolve_cache(cache)
    base = point_inputs(params, sim, settings, bearing)
    keys = window_keys(base, n_win)
    sur_keys = [(kind, {**inp, "surrogates": n_sur, "seed": seed,
                        "max_iter": SURROGATE_MAX_ITER}) for kind, inp in keys]

    def lookup_or_compute():
        got, sur, cached = [None] * n_win, [None] * n_win, None
        if store is not None:
            # each entry's key made once, for its lookup and, if missing, its store
            cached = ([entry_key(kind, inp) for kind, inp in keys],
                      [entry_key(f"{kind}-surrogates", inp) for kind, inp in sur_keys]
                      if n_sur else [])
            got = [get_point(store, key, params) for key in cached[0]]
            if n_sur:
                sur = [store.get_keyed(key) for key in cached[1]]
        if any(g is None for g in got) or (n_sur and any(s is None for s in sur)):
            _compute_missing(params, sim, settings, bearing, store, keys, cached, got, sur,
                             n_sur, seed)
        return got, sur

    # the sessions of one server asking for this point at once share one computation
    flight_key = json.dumps([base, n_win, n_sur, seed, id(store)], sort_keys=True, default=str)
    got, sur = FLIGHT.do(flight_key, lookup_or_compute)
    s_meas = np.full((n_win, n_sur, len(MEASURES)), math.nan)
    s_eps = np.full((n_win, n_sur), math.nan)
    for k in range(n_win):
        if n_sur and sur[k] is not None:
            s_meas[k] = np.asarray(sur[k]["measures"]).reshape(n_sur, len(MEASURES))
            s_eps[k] = sur[k]["eps"]
    return WindowsResult(tuple(got), s_meas, s_eps, params)


def _compute_missing(params, sim, settings, bearing, store, keys, cached, got, sur, n_sur,
                     seed) -> None:
    """Simulate the whole run once and fill in the windows (and surrogates) not cached;
    ``cached``: the windows' and the surrogates' entry keys (None without a store)."""
    n_win, n = len(keys), sim.n_samples
    run = sim if n_win == 1 else sim.replace(n_samples=n_win * n)
    checkpoint()
    tr = simulate(params, run)
    ax = np.asarray(tr.ax)
    fresh = window_points(tr, params, settings, bearing, n_win, [g is None for g in got])
    for k, (kind, inp) in enumerate(keys):
        valid = tr.success if n_win == 1 else tr.n_valid >= (k + 1) * n
        sl = slice(k * n, (k + 1) * n)
        if got[k] is None:
            got[k] = fresh[k]
            if store is not None:
                put_point(store, cached[0][k], got[k])
        if n_sur and sur[k] is None:
            meas, eps = _surrogate_rqa(ax[sl] if valid else None, n_sur,
                                       _surrogate_seed(seed, kind, inp, k), settings)
            sur[k] = {"measures": meas, "eps": eps}
            if store is not None:
                store.put_keyed(cached[1][k], sur[k])


def _surrogate_rqa(x, n_sur: int, seed: int, settings: RQASettings):
    meas = np.full((n_sur, len(MEASURES)), math.nan)
    eps = np.full(n_sur, math.nan)
    if x is None or np.all(x == x[0]):
        return meas, eps
    # one thread: the sweep's workers already run in parallel, and they run nicer than the
    # page's event loop, which the shared thread pool's threads would not
    for i, s in enumerate(iaaft(x, n_sur, seed=seed, max_iter=SURROGATE_MAX_ITER, threads=1)):
        checkpoint()
        try:
            res = rqa(s, settings=settings)
        except ValueError:        # an RQA that cannot be computed: NaN, as for the window
            continue
        meas[i] = [res[m] for m in MEASURES]
        eps[i] = res.eps
    return meas, eps
