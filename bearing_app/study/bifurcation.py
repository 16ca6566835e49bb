"""The bifurcation (orbit) diagram over clearance: the shaft-period section at each RIC.

For each clearance of the grid (µm) the point's ModelParams are those of a sweep
(:func:`bearing_app.study.sweep.point_params`: ``ric = RIC/x0``, ``c = law(RIC)``), and
:func:`bearing_app.dynamics.poincare.poincare_section` gives x and y once per shaft revolution
after the transient, ``n_revolutions`` times. Plotting x of every section point against RIC is
the classic diagram: one dot per RIC where the motion is period-1, n dots for period-n, a
vertical smear where it is quasi-periodic or chaotic.

Each RIC's section is cached (kind ``"section"``), so :func:`bearing_app.study.regime_map` and
a later diagram share them. The number of distinct points is counted within ``tol_um`` (µm, in
both x and y, :func:`bearing_app.dynamics.poincare.count_distinct`); the regime is ``period-n``
when the sequence of points repeats with period n ≤ ``max_period`` over at least two cycles,
else ``quasi-periodic or chaotic`` (docs/model.md §8).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

from .._io import atomic_write_text, json_text, plain
from .._validation import check_int, check_real
from .._version import __version__
from ..dynamics.damping import as_law
from ..dynamics.params import Bearing, ModelParams, SimConfig
from ..dynamics.poincare import (MAX_REVOLUTIONS, classify_section, count_distinct,
                                 poincare_section)
from .cache import EntryKey, entry_key
from .exports import table_csv
from .point import resolve_cache
from .sweep import check_base, check_grid, point_params
from .tasks import run_points

__all__ = ["bifurcation", "BifurcationResult", "section_task", "section_inputs", "section_key",
           "DEFAULT_TOL_UM", "DEFAULT_MAX_PERIOD"]

#: Two section points closer than this in x and in y (µm) are the same point: 1/1000 of the
#: default length scale, far below the clearances and orbits of interest (0.1–100 µm) and far
#: above the integration error of the points (< 1e-6 of the orbit).
DEFAULT_TOL_UM = 0.02
#: The longest period looked for.
DEFAULT_MAX_PERIOD = 16


def section_inputs(params: ModelParams, sim: SimConfig, n_revolutions: int) -> dict:
    """The cache key's inputs of one section (the sampling step and length play no part)."""
    s = sim.to_dict()
    s.pop("dt")
    s.pop("n_samples")
    return {"params": params.to_dict(), "sim": s, "n_revolutions": int(n_revolutions)}


def section_task(spec) -> dict:
    """One section from plain data (``(params dict, sim dict, n_revolutions)``), as plain data:
    what a worker process runs."""
    params, sim, n = spec
    sec = poincare_section(ModelParams.from_dict(params), SimConfig.from_dict(sim), n)
    return {"x": np.asarray(sec.x), "y": np.asarray(sec.y), "success": bool(sec.success),
            "message": sec.message}


def section_key(params: ModelParams, sim: SimConfig, n_revolutions: int) -> EntryKey:
    """The cache key of one section (kind ``"section"``)."""
    return entry_key("section", section_inputs(params, sim, n_revolutions))


def section_from_cache(store, key: EntryKey) -> dict | None:
    if store is None:
        return None
    entry = store.get_keyed(key)
    if entry is None:
        return None
    return {"x": entry["x"], "y": entry["y"], "success": bool(entry["success"]),
            "message": str(entry.meta.get("message", ""))}


def section_to_cache(store, key: EntryKey, res: dict) -> None:
    if store is not None:
        store.put_keyed(key, {"x": res["x"], "y": res["y"], "success": np.bool_(res["success"])},
                        {"message": res["message"]})


def cached_sections(jobs: list, sim: SimConfig, n: int, store, *, executor=None,
                    progress=None, label=repr) -> list[dict]:
    """The section of every ModelParams of ``jobs``: from the cache, the rest computed on
    ``executor`` and cached one by one as they arrive."""
    keys = [None if store is None else section_key(p, sim, n) for p in jobs]
    out = [section_from_cache(store, k) for k in keys]
    todo = [i for i, r in enumerate(out) if r is None]
    specs = [(jobs[i].to_dict(), sim.to_dict(), n) for i in todo]

    def keep(j, res):
        out[todo[j]] = res
        section_to_cache(store, keys[todo[j]], res)

    run_points(section_task, specs, executor=executor, progress=progress, on_result=keep,
               label=lambda s: label(ModelParams.from_dict(s[0])))
    return out


def distinct_points(res: Mapping, x0_um: float, tol_um: float) -> int:
    """Distinct section points of one section result within ``tol_um`` (0 if it failed)."""
    if not res["success"]:
        return 0
    return count_distinct(np.c_[res["x"], res["y"]] * x0_um, tol_um)


@dataclass(frozen=True, eq=False)
class BifurcationResult:
    """Section points per RIC: ``x_um``, ``y_um`` of shape (n RIC, n revolutions)."""

    ric_um: np.ndarray
    x_um: np.ndarray
    y_um: np.ndarray
    n_distinct: np.ndarray
    regime: np.ndarray
    success: np.ndarray
    message: np.ndarray
    meta: Mapping

    def rows(self) -> list[dict]:
        """One row per (RIC, revolution)."""
        n = self.x_um.shape[1]
        return [{"ric_um": float(r), "revolution": k, "x_um": plain(float(self.x_um[i, k])),
                 "y_um": plain(float(self.y_um[i, k])), "n_distinct": int(self.n_distinct[i]),
                 "regime": str(self.regime[i])}
                for i, r in enumerate(self.ric_um) for k in range(n)]

    def to_pandas(self):
        import pandas as pd
        return pd.DataFrame(self.rows())

    def to_csv(self, path=None) -> str:
        """Long CSV (one row per section point) with the inputs as ``# {json}`` lines first."""
        return table_csv("bifurcation diagram", self.meta, self.to_pandas(), path)

    def to_json(self, path=None) -> str:
        doc = {"meta": dict(self.meta), "ric_um": self.ric_um.tolist(),
               "x_um": self.x_um.tolist(), "y_um": self.y_um.tolist(),
               "n_distinct": self.n_distinct.tolist(), "regime": self.regime.tolist(),
               "success": self.success.tolist(), "message": self.message.tolist()}
        text = json_text(doc)
        if path is not None:
            atomic_write_text(path, text)
        return text


def bifurcation(ric_um, law="stepped", base: ModelParams | None = None,
                sim: SimConfig | None = None, *, n_revolutions: int = 200,
                tol_um: float = DEFAULT_TOL_UM, max_period: int = DEFAULT_MAX_PERIOD,
                bearing: Bearing | None = None, executor=None,
                progress: Callable[[int, int], None] | None = None,
                cache="default") -> BifurcationResult:
    """The shaft-period section at each clearance of ``ric_um`` (µm, strictly increasing).

    ``law`` is one damping law (a name or a DampingLaw); ``base`` everything but ric and c;
    ``sim`` the transient and tolerances. ``executor``: None (threads on every core), a
    ``concurrent.futures.Executor`` or a ``dask.distributed.Client``
    (:mod:`bearing_app.study.tasks`).
    """
    bearing = Bearing() if bearing is None else bearing
    grid = check_grid(ric_um, bearing)
    law = as_law(law)
    base, sim, _ = check_base(base, sim, rqa=False)
    check_real("base.omega", base.omega, 0.0, 10.0, lo_open=True)
    n = check_int("n_revolutions", n_revolutions, 1, MAX_REVOLUTIONS)
    tol_um = check_real("tol_um", tol_um, 0.0, float("inf"), lo_open=True, unit="µm")
    max_period = check_int("max_period", max_period, 1, MAX_REVOLUTIONS)
    jobs = [point_params(base, float(r), law, bearing) for r in grid]
    secs = cached_sections(jobs, sim, n, resolve_cache(cache), executor=executor,
                           progress=progress,
                           label=lambda p: f"RIC = {p.ric * bearing.x0_um:g} µm")
    x0 = bearing.x0_um
    counts = np.array([distinct_points(s, x0, tol_um) for s in secs])
    meta = {"version": __version__, "ric_um": grid.tolist(), "law": law.to_dict(),
            "base": {k: v for k, v in base.to_dict().items() if k not in ("ric", "c")},
            "sim": section_inputs(base, sim, n)["sim"], "n_revolutions": n, "tol_um": tol_um,
            "max_period": max_period, "bearing": bearing.to_dict()}
    return BifurcationResult(
        ric_um=grid, x_um=np.array([s["x"] for s in secs]) * x0,
        y_um=np.array([s["y"] for s in secs]) * x0, n_distinct=counts,
        regime=np.array([classify_section(np.c_[s["x"], s["y"]] * x0, tol_um, max_period)
                         for s in secs]),
        success=np.array([s["success"] for s in secs]),
        message=np.array([s["message"] for s in secs]), meta=meta)
