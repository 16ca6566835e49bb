"""Clearance sweep: RQA quantifiers against RIC for several damping laws (the paper's Figs. 5–8).

For every law and every clearance of the grid (µm), the point's ModelParams are the base
parameters with ``ric = RIC/x0`` and ``c = law(RIC)``; :func:`bearing_app.study.point.analyse_point`
does the rest. Points run in parallel on threads (the simulator and RQA kernels release the
GIL), results come back in grid order whatever order they finish in, and a point that fails is a
row with ``success=False`` and NaN measures — never an aborted sweep.

With ``windows = K`` each point is one run analysed in K consecutive windows, and with
``surrogates = S`` each window also gets the RQA of S iAAFT surrogates
(:mod:`bearing_app.study.windows`); the result carries the per-window table, its summary and
the η² of each measure (:mod:`bearing_app.study.sweep_result`, :mod:`bearing_app.study.spread`).

The whole sweep is cached (kind ``"sweep"``, keyed by every input, K, S and the seed included)
and so is each window of each point (kinds ``"point"`` and ``"window"``), so a new grid, law set
or a larger K reuses every window it shares with earlier sweeps.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import sys
import threading
import warnings
from typing import Callable, Iterable

import numpy as np

from .._priority import mark_background
from .._validation import check_finite_array, check_int
from .._version import __version__
from ..recurrence import _parallel
from ..recurrence.surrogates import check_seed
from .point import STAT_COLUMNS, resolve_cache
from .sweep_result import COLUMNS, SURROGATE_COLUMNS, WINDOW_COLUMNS, SweepResult
from .windows import analyse_windows, check_surrogates, check_windows
from ..dynamics.damping import DampingLaw, as_law
from ..dynamics.params import Bearing, ModelParams, SimConfig, field_specs
from ..recurrence.measures import MEASURES, RQASettings
from ..dynamics.units import scales
from .presets import DEFAULT_GRID_UM, DEFAULT_LAWS

__all__ = ["sweep", "SweepResult", "DEFAULT_GRID_UM", "DEFAULT_LAWS", "COLUMNS", "point_params",
           "be_nicer", "start_worker", "check_grid", "WINDOW_COLUMNS", "SURROGATE_COLUMNS"]

# the per-window and surrogate tables share the sweep's cache entry under these prefixes
_WIN, _SUR = "windows__", "surrogates__"


def check_base(base, sim, rqa=None):
    """(base, sim, rqa) with the defaults for None; ``base`` must be a ModelParams and, when an
    RQA is asked for, ``sim`` long enough for it. ``rqa`` False: no RQA (returned as None)."""
    base = ModelParams() if base is None else base
    sim = SimConfig() if sim is None else sim
    if not isinstance(base, ModelParams):
        raise ValueError(f"base must be a ModelParams, got {type(base).__name__}")
    if rqa is False:
        return base, sim, None
    rqa = RQASettings() if rqa is None else rqa
    rqa.check_length(sim.n_samples)
    return base, sim, rqa


def check_grid(ric_um, bearing: Bearing | None = None) -> np.ndarray:
    """A valid clearance grid in µm: non-empty, finite, strictly increasing, inside the model's
    clearance range (ModelParams.ric bounds times x0)."""
    bearing = Bearing() if bearing is None else bearing
    try:
        grid = check_finite_array("ric_um", np.atleast_1d(np.asarray(ric_um, dtype=float)))
    except ValueError as exc:
        raise ValueError(f"{exc} (a non-empty list of clearances in µm is needed)") from None
    if np.any(np.diff(grid) <= 0):
        k = int(np.flatnonzero(np.diff(grid) <= 0)[0])
        raise ValueError(f"ric_um must be strictly increasing: {grid[k]:g} µm is followed by "
                         f"{grid[k + 1]:g} µm (index {k + 1})")
    spec = field_specs(ModelParams)["ric"]
    lo, hi = spec.lo * bearing.x0_um, spec.hi * bearing.x0_um
    bad = (grid < lo) | (grid > hi)
    if np.any(bad):
        raise ValueError(f"ric_um = {grid[bad][0]:g} is outside the allowed range "
                         f"[{lo:g}, {hi:g}] (µm)")
    return grid


def _check_laws(laws) -> tuple[DampingLaw, ...]:
    if isinstance(laws, (str, DampingLaw)):
        laws = (laws,)
    out = tuple(as_law(x) for x in laws)
    if not out:
        raise ValueError("laws must name at least one damping law")
    names = [law.name for law in out]
    if len(set(map(str, (law.to_dict() for law in out)))) != len(out):
        raise ValueError(f"laws contains the same law twice: {names}")
    return out


def _law_label(law: DampingLaw, laws: tuple[DampingLaw, ...]) -> str:
    same = [x for x in laws if x.name == law.name]
    return law.name if len(same) == 1 else f"{law.name}#{same.index(law) + 1}"


def point_params(base: ModelParams, ric_um: float, law: DampingLaw, bearing: Bearing) -> ModelParams:
    """The ModelParams of one sweep point."""
    return base.replace(ric=ric_um / bearing.x0_um, c=law.c(ric_um))


def be_nicer(nice: int) -> None:
    """Make the calling (worker) thread ``nice`` steps nicer, capped at 19. On Linux a thread
    is a task with its own niceness; elsewhere ``setpriority`` would change the whole process,
    so nothing is done there."""
    if nice <= 0 or not sys.platform.startswith("linux"):
        return
    tid = threading.get_native_id()
    try:
        os.setpriority(os.PRIO_PROCESS, tid, min(19, os.getpriority(os.PRIO_PROCESS, tid) + nice))
    except OSError:   # not permitted here: run at the normal priority
        pass


def start_worker(nice: int) -> None:
    """Initializer of a worker thread of a sweep (or of the app's maps): ``nice`` steps nicer,
    and its RQA passes on its own thread (the workers are already one per core); nicer than
    its caller, it is background work (it pauses for interactive points,
    :mod:`bearing_app._priority`)."""
    be_nicer(nice)
    _parallel.limit_threads(1)
    if nice > 0:
        mark_background()


def sweep(ric_um: Iterable[float] = DEFAULT_GRID_UM, laws=DEFAULT_LAWS, base: ModelParams | None = None,
          sim: SimConfig | None = None, rqa: RQASettings | None = None, *,
          bearing: Bearing | None = None, progress: Callable[[int, int], None] | None = None,
          workers: int | None = None, cache="default",
          cancel: threading.Event | None = None, nice: int = 0, windows: int = 1,
          surrogates: int = 0, seed: int = 0) -> SweepResult:
    """RQA of the vertical acceleration at each (law, RIC).

    Parameters
    ----------
    ric_um : clearances in µm, strictly increasing (default 1, 2, …, 50)
    laws : damping law names or :class:`~bearing_app.dynamics.damping.DampingLaw` values
    base : ModelParams of everything but ric and c (default ``ModelParams()``; its ric and c are
        ignored, and are not part of the cache key)
    sim, rqa : SimConfig and RQASettings (defaults: their defaults)
    progress : called as ``progress(done, total)`` in the calling thread as points finish
    workers : threads (default: all cores; 1 = serial)
    cache : "default", None (no caching) or a ResultCache
    cancel : an Event; when set, pending points are dropped and the sweep raises
        ``concurrent.futures.CancelledError``
    nice : 0–19; the worker threads run that much nicer than the caller, so a background sweep
        takes only the CPU that interactive work leaves (the app's sweep uses 10). Linux only,
        where each thread has its own niceness; elsewhere it is ignored. With ``workers=1``
        the points run on one worker thread, so the calling thread keeps its priority. With
        ``nice > 0`` the workers are background work: between the pieces of a point they
        pause while an interactive point of any session computes and is drawn
        (:mod:`bearing_app._priority`); the numbers are the same.
    windows : K ≥ 1 consecutive windows of ``sim.n_samples`` samples per point, after one
        transient (K·n_samples within SimConfig.n_samples' range); 1 is one window, as before
    surrogates : S ≥ 0 iAAFT surrogates per window, analysed like the window (0: none)
    seed : integer in [0, 2**63 − 1], the surrogates' seed (same seed, same surrogates)
    """
    bearing = Bearing() if bearing is None else bearing
    grid = check_grid(list(ric_um) if not isinstance(ric_um, np.ndarray) else ric_um, bearing)
    law_objs = _check_laws(laws)
    base, sim, rqa = check_base(base, sim, rqa)
    workers = (os.cpu_count() or 1) if workers is None else int(workers)
    if workers < 1:
        raise ValueError(f"workers = {workers} is outside the allowed range [1, inf)")
    nice = check_int("nice", nice, 0, 19)
    n_win = check_windows(windows, sim.n_samples)
    n_sur = check_surrogates(surrogates)
    seed = check_seed(seed)
    store = resolve_cache(cache)

    # ric and c of the base are replaced at every point: keep them out of the key and the export
    base_inputs = {k: v for k, v in base.to_dict().items() if k not in ("ric", "c")}
    meta = {"version": __version__, "ric_um": [float(r) for r in grid],
            "laws": [law.to_dict() for law in law_objs], "base": base_inputs,
            "sim": sim.to_dict(), "rqa": rqa.to_dict(), "bearing": bearing.to_dict(),
            "windows": n_win, "surrogates": n_sur, "seed": seed}
    if store is not None:
        entry = store.get("sweep", meta)
        if entry is not None:
            if progress is not None:
                progress(len(law_objs) * len(grid), len(law_objs) * len(grid))
            return _result(dict(entry.arrays), meta)

    jobs = [(law, float(r)) for law in law_objs for r in grid]

    def run(i):
        law, r = jobs[i]
        return analyse_windows(point_params(base, r, law, bearing), sim, rqa, windows=n_win,
                               surrogates=n_sur, seed=seed, bearing=bearing, cache=store)

    results = _run_all(run, len(jobs), workers, nice, progress, cancel)
    flat = _tables(jobs, results, law_objs, bearing, n_win, n_sur)
    if store is not None:
        flat = dict(store.put("sweep", meta, flat).arrays)
    else:
        for a in flat.values():
            a.setflags(write=False)
    return _result(flat, meta)


def _result(flat: dict, meta: dict) -> SweepResult:
    """A SweepResult from the flat dict of arrays the cache stores."""
    cols = {k: flat[k] for k in COLUMNS}
    win = {k: flat[_WIN + k] for k in WINDOW_COLUMNS} if _WIN + "law" in flat else None
    sur = {k: flat[_SUR + k] for k in SURROGATE_COLUMNS} if _SUR + "law" in flat else None
    return SweepResult(cols, meta, win, sur)


def _run_all(run, total: int, workers: int, nice: int, progress, cancel) -> list:
    """``[run(0), …, run(total − 1)]``, serially or on a thread pool; ``progress`` and
    ``cancel`` are served in the calling thread as points finish."""
    results: list = [None] * total
    done = 0
    if workers == 1 and nice == 0:
        for i in range(total):
            if cancel is not None and cancel.is_set():
                raise cf.CancelledError("sweep cancelled")
            results[i] = run(i)
            done += 1
            if progress is not None:
                progress(done, total)
        return results
    with cf.ThreadPoolExecutor(max_workers=workers, thread_name_prefix="sweep",
                               initializer=start_worker, initargs=(nice,)) as pool:
        futures = {pool.submit(run, i): i for i in range(total)}
        try:
            for fut in cf.as_completed(futures):
                results[futures[fut]] = fut.result()
                done += 1
                if progress is not None:
                    progress(done, total)
                if cancel is not None and cancel.is_set():
                    raise cf.CancelledError("sweep cancelled")
        except BaseException:
            for f in futures:
                f.cancel()
            raise
    return results


def _tables(jobs, results, law_objs, bearing, n_win: int, n_sur: int) -> dict[str, np.ndarray]:
    """The points' table (:data:`COLUMNS`) and, for K > 1 or S > 0, the windows' and
    surrogates' tables under their prefixes, as one flat dict."""
    labels = [_law_label(law, law_objs) for law, _ in jobs]
    rics = [r for _, r in jobs]
    c = np.array([res.params.c for res in results])
    wins = [w for res in results for w in res.windows]
    win = {"law": np.repeat(np.array(labels), n_win), "ric_um": np.repeat(np.array(rics), n_win),
           "window": np.tile(np.arange(n_win, dtype=np.int64), len(jobs)),
           "c": np.repeat(c, n_win)}
    win["c_ns_m"] = win["c"] * scales(bearing).c0
    for k in MEASURES:
        win[k] = np.array([w.measures[k] for w in wins], dtype=float)
    win["eps"] = np.array([w.eps for w in wins], dtype=float)
    for k in STAT_COLUMNS:
        win[k] = np.array([w.stats[k] for w in wins], dtype=float)
    win["success"] = np.array([w.success for w in wins], dtype=bool)
    win["message"] = np.array([w.message for w in wins])
    if n_win == 1 and n_sur == 0:
        return {k: win[k] for k in COLUMNS}
    flat = _median_points(win, labels, rics, c, bearing, n_win)
    flat.update({_WIN + k: win[k] for k in WINDOW_COLUMNS})
    flat.update({_SUR + k: v for k, v in _surrogate_table(labels, rics, results, n_win,
                                                           n_sur).items()})
    return flat


def _median_points(win, labels, rics, c, bearing, n_win: int) -> dict[str, np.ndarray]:
    """Per point: the median over its windows of each measure, ε and statistic."""
    cols = {"law": np.array(labels), "ric_um": np.array(rics), "c": c,
            "c_ns_m": c * scales(bearing).c0}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)      # a point with no finite window
        for k in (*MEASURES, "eps", *STAT_COLUMNS):
            cols[k] = np.nanmedian(win[k].reshape(len(labels), n_win), axis=1)
    ok = win["success"].reshape(len(labels), n_win)
    cols["success"] = np.all(ok, axis=1)
    msgs = win["message"].reshape(len(labels), n_win)
    cols["message"] = np.array([row[~o][0] if not o.all() else "ok" for row, o in zip(msgs, ok)])
    return cols


def _surrogate_table(labels, rics, results, n_win: int, n_sur: int) -> dict[str, np.ndarray]:
    n_pts, per = len(labels), n_win * n_sur
    out = {"law": np.repeat(np.array(labels), per), "ric_um": np.repeat(np.array(rics), per),
           "window": np.tile(np.repeat(np.arange(n_win, dtype=np.int64), n_sur), n_pts),
           "surrogate": np.tile(np.arange(n_sur, dtype=np.int64), n_pts * n_win)}
    meas = np.concatenate([r.surrogate_measures.reshape(per, len(MEASURES)) for r in results]) \
        if n_pts else np.zeros((0, len(MEASURES)))
    for j, k in enumerate(MEASURES):
        out[k] = np.ascontiguousarray(meas[:, j])
    out["eps"] = np.concatenate([r.surrogate_eps.reshape(per) for r in results])
    return out
