"""Clearance sweep: RQA quantifiers against RIC for several damping laws (the paper's Figs. 5–8).

For every law and every clearance of the grid (µm), the point's ModelParams are the base
parameters with ``ric = RIC/x0`` and ``c = law(RIC)``; :func:`bearing_app.study.point.analyse_point`
does the rest. Points run in parallel on threads (the simulator and RQA kernels release the
GIL), results come back in grid order whatever order they finish in, and a point that fails is a
row with ``success=False`` and NaN measures — never an aborted sweep.

The whole sweep is cached (kind ``"sweep"``) and so is each point (kind ``"point"``), so a new
grid or law set reuses every point it shares with earlier sweeps.
"""

from __future__ import annotations

import concurrent.futures as cf
import io
import os
import sys
import threading
from dataclasses import dataclass
from typing import Callable, Iterable, Mapping

import numpy as np

from .._io import atomic_write_text, json_text, plain
from .._validation import check_finite_array, check_int
from .._version import __version__
from .point import STAT_COLUMNS, analyse_point, resolve_cache
from ..dynamics.damping import DampingLaw, as_law
from ..dynamics.params import Bearing, ModelParams, SimConfig, field_specs
from ..recurrence.measures import MEASURES, RQASettings
from ..dynamics.units import scales
from .presets import DEFAULT_GRID_UM, DEFAULT_LAWS

__all__ = ["sweep", "SweepResult", "DEFAULT_GRID_UM", "DEFAULT_LAWS", "COLUMNS", "point_params",
           "check_grid"]

COLUMNS = ("law", "ric_um", "c", "c_ns_m", *MEASURES, "eps", *STAT_COLUMNS, "success", "message")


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


@dataclass(frozen=True, eq=False)
class SweepResult:
    """A tidy table, one row per (law, RIC), columns :data:`COLUMNS`, plus the inputs."""

    columns: Mapping[str, np.ndarray]
    meta: Mapping

    def __len__(self) -> int:
        return len(self.columns["ric_um"])

    @property
    def laws(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(str(x) for x in self.columns["law"]))

    def curve(self, law: str, measure: str) -> tuple[np.ndarray, np.ndarray]:
        """(RIC in µm, values) of one measure for one law."""
        if measure not in self.columns:
            raise ValueError(f"measure = {measure!r} is not one of {', '.join(COLUMNS[4:-2])}")
        sel = self.columns["law"] == law
        if not np.any(sel):
            raise ValueError(f"law = {law!r} is not in this sweep ({', '.join(self.laws)})")
        return self.columns["ric_um"][sel], self.columns[measure][sel]

    def rows(self) -> list[dict]:
        keys = list(self.columns)
        return [{k: plain(self.columns[k][i]) for k in keys} for i in range(len(self))]

    def to_pandas(self):
        import pandas as pd
        return pd.DataFrame({k: np.asarray(v) for k, v in self.columns.items()})

    def to_json(self, path=None) -> str:
        """JSON with ``meta`` (all inputs, the package version) and ``rows``; NaN as null."""
        text = json_text({"meta": dict(self.meta), "rows": self.rows()})
        if path is not None:
            atomic_write_text(path, text)
        return text

    def to_csv(self, path=None) -> str:
        """CSV with the inputs as ``# {json}`` comment lines first (pandas: ``comment='#'``)."""
        buf = io.StringIO()
        buf.write(f"# bearing_app {__version__} clearance sweep\n")
        buf.write(f"# {json_text(dict(self.meta), indent=None)}\n")
        self.to_pandas().to_csv(buf, index=False, float_format="%.12g")
        text = buf.getvalue()
        if path is not None:
            atomic_write_text(path, text)
        return text


def _be_nicer(nice: int) -> None:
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


def sweep(ric_um: Iterable[float] = DEFAULT_GRID_UM, laws=DEFAULT_LAWS, base: ModelParams | None = None,
          sim: SimConfig | None = None, rqa: RQASettings | None = None, *,
          bearing: Bearing | None = None, progress: Callable[[int, int], None] | None = None,
          workers: int | None = None, cache="default",
          cancel: threading.Event | None = None, nice: int = 0) -> SweepResult:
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
        the points run on one worker thread, so the calling thread keeps its priority.
    """
    bearing = Bearing() if bearing is None else bearing
    grid = check_grid(list(ric_um) if not isinstance(ric_um, np.ndarray) else ric_um, bearing)
    law_objs = _check_laws(laws)
    base = ModelParams() if base is None else base
    sim = SimConfig() if sim is None else sim
    rqa = RQASettings() if rqa is None else rqa
    if not isinstance(base, ModelParams):
        raise ValueError(f"base must be a ModelParams, got {type(base).__name__}")
    rqa.check_length(sim.n_samples)
    workers = (os.cpu_count() or 1) if workers is None else int(workers)
    if workers < 1:
        raise ValueError(f"workers = {workers} is outside the allowed range [1, inf)")
    nice = check_int("nice", nice, 0, 19)
    store = resolve_cache(cache)

    # ric and c of the base are replaced at every point: keep them out of the key and the export
    base_inputs = {k: v for k, v in base.to_dict().items() if k not in ("ric", "c")}
    meta = {"version": __version__, "ric_um": [float(r) for r in grid],
            "laws": [law.to_dict() for law in law_objs], "base": base_inputs,
            "sim": sim.to_dict(), "rqa": rqa.to_dict(), "bearing": bearing.to_dict()}
    if store is not None:
        entry = store.get("sweep", meta)
        if entry is not None:
            if progress is not None:
                progress(len(law_objs) * len(grid), len(law_objs) * len(grid))
            return SweepResult(entry.arrays, meta)

    jobs = [(law, float(r)) for law in law_objs for r in grid]

    def run(i):
        law, r = jobs[i]
        return analyse_point(point_params(base, r, law, bearing), sim, rqa, bearing=bearing,
                             cache=store)

    results = _run_all(run, len(jobs), workers, nice, progress, cancel)
    cols = _columns(jobs, results, law_objs, bearing)
    if store is not None:
        cols = dict(store.put("sweep", meta, cols).arrays)
    else:
        for a in cols.values():
            a.setflags(write=False)
    return SweepResult(cols, meta)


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
                               initializer=_be_nicer, initargs=(nice,)) as pool:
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


def _columns(jobs, results, law_objs, bearing) -> dict[str, np.ndarray]:
    """The sweep's table (:data:`COLUMNS`), one row per (law, RIC) job."""
    cols: dict[str, np.ndarray] = {
        "law": np.array([_law_label(law, law_objs) for law, _ in jobs]),
        "ric_um": np.array([r for _, r in jobs]),
        "c": np.array([res.params.c for res in results]),
    }
    cols["c_ns_m"] = cols["c"] * scales(bearing).c0
    for k in MEASURES:
        cols[k] = np.array([res.measures[k] for res in results], dtype=float)
    cols["eps"] = np.array([res.eps for res in results], dtype=float)
    for k in STAT_COLUMNS:
        cols[k] = np.array([res.stats[k] for res in results], dtype=float)
    cols["success"] = np.array([res.success for res in results], dtype=bool)
    cols["message"] = np.array([res.message for res in results])
    return cols
