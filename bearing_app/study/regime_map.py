"""Regime maps: RQA, vibration level, contact loss and the section's distinct points over
clearance × shaft speed or clearance × load.

At each (law, RIC, speed or load) the point's ModelParams are the sweep's
(:func:`bearing_app.study.sweep.point_params`) with ω̃ or fx set from the grid. Each point is
the K windows of :func:`bearing_app.study.windows.analyse_windows` (the same cache entries,
kinds ``"point"`` and ``"window"``, so a map reuses every point of a sweep lying on it with the
same K, and the reverse) plus the shaft-period section of :mod:`bearing_app.study.bifurcation`
(kind ``"section"``). Only the missing parts are computed, batched on threads, a process pool or
a dask cluster (:mod:`bearing_app.study.tasks`); windows and section come from one run
(:func:`bearing_app.dynamics.poincare.simulate_with_section`, the same numbers as two). The
cache is written as results arrive, so a map cut short keeps what it finished.

With K > 1 windows, a cell's measures, ε and statistics are their mean over the windows that
could be analysed (``peak`` too: the mean of the windows' peaks), and :meth:`RegimeMap.std`
is their spread (sample standard deviation over the windows, NaN for K = 1); a cell succeeds
when every window and the section do.

Quantities (:data:`QUANTITIES`): the 13 measures, ε, RMS and peak of X″ (dimensionless and
m/s²), the fraction of samples with no ball in contact, the number of distinct section
points within ``tol_um`` (0 where the section failed) and the section's period (1…max_period;
0: none, i.e. quasi-periodic or chaotic, or failed; docs/model.md §8).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

from .._io import atomic_write_text, json_text, plain
from .._validation import check_finite_array, check_int, check_real
from .._version import __version__
from ..dynamics.params import Bearing, ModelParams, SimConfig, field_specs
from ..dynamics.integrator import simulate
from ..dynamics.poincare import MAX_REVOLUTIONS, section_period, simulate_with_section
from ..dynamics.units import scales
from ..recurrence.measures import MEASURES, RQASettings
from .bifurcation import (DEFAULT_MAX_PERIOD, DEFAULT_TOL_UM, distinct_points, section_from_cache,
                          section_key, section_task, section_to_cache)
from .cache import entry_key
from .exports import table_csv
from .point import (STAT_COLUMNS, get_point, point_arrays, point_from_arrays, point_inputs,
                    put_point, resolve_cache)
from .presets import DEFAULT_LAWS
from .sweep import _check_laws, _law_label, check_base, check_grid, point_params
from .tasks import run_points
from .windows import check_windows, window_keys, window_points

__all__ = ["regime_map", "RegimeMap", "QUANTITIES", "WINDOWED", "AXES", "map_point_task",
           "DEFAULT_MAP_REVOLUTIONS"]

QUANTITIES = (*MEASURES, "eps", *STAT_COLUMNS, "n_distinct", "period", "success")
#: The quantities that are a mean over windows (and have a spread).
WINDOWED = (*MEASURES, "eps", *STAT_COLUMNS)
#: The variable axis of a map: name -> (ModelParams field, label, unit)
AXES = {"speed_rpm": ("omega", "shaft speed", "rpm"), "load_n": ("fx", "vertical load", "N")}
#: Section length of a map point: 32 revolutions tell period-1 to period-16 apart and cost about
#: as much integration as the point itself at mid speeds (a 200-revolution section is 4–15×).
DEFAULT_MAP_REVOLUTIONS = 32


def _axis_scale(axis: str, bearing: Bearing) -> float:
    """Engineering units per model unit of the map's axis."""
    s = scales(bearing)
    return s.omega0 * 60.0 / (2.0 * math.pi) if axis == "speed_rpm" else s.f0


def check_axis(axis: str, values, bearing: Bearing) -> np.ndarray:
    """A valid speed (rpm) or load (N) grid: non-empty, finite, strictly increasing, inside the
    range of its ModelParams field (``omega`` needs > 0: a section needs a turning shaft)."""
    field_name, label, unit = AXES[axis]
    grid = check_finite_array(axis, np.atleast_1d(np.asarray(values, dtype=float)))
    if np.any(np.diff(grid) <= 0):
        k = int(np.flatnonzero(np.diff(grid) <= 0)[0])
        raise ValueError(f"{axis} must be strictly increasing: {grid[k]:g} {unit} is followed by "
                         f"{grid[k + 1]:g} {unit} (index {k + 1})")
    spec = field_specs(ModelParams)[field_name]
    f = _axis_scale(axis, bearing)
    for v in grid:
        check_real(axis, v, spec.lo * f, spec.hi * f, lo_open=spec.lo_open or axis == "speed_rpm",
                   hi_open=spec.hi_open, unit=unit)
    return grid


def _model_values(axis: str, grid: np.ndarray, base: ModelParams, bearing: Bearing) -> list:
    """Grid → ω̃ or fx; a value equal to the base's to 1e-12 is the base's exactly, so the points
    of a sweep at the base point are the map's row there, bit for bit, and share its cache."""
    field_name = AXES[axis][0]
    ref = getattr(base, field_name)
    vals = [float(v) / _axis_scale(axis, bearing) for v in grid]
    return [ref if math.isclose(v, ref, rel_tol=1e-12) else v for v in vals]


def map_point_task(spec) -> dict:
    """One map point from plain data, as plain data (what a worker runs):
    ``(params, sim, rqa, bearing, n_revolutions, windows, need_windows, need_section)``:
    the windows asked for (``need_windows[k]``) and the section, from one run."""
    params, sim, rqa, bearing, n, n_win, need_win, need_section = spec
    p, s = ModelParams.from_dict(params), SimConfig.from_dict(sim)
    run = s if n_win == 1 else s.replace(n_samples=n_win * s.n_samples)
    out: dict = {"windows": None, "section": None}
    if any(need_win):
        if need_section:
            tr, sec = simulate_with_section(p, run, n)
            out["section"] = {"x": np.asarray(sec.x), "y": np.asarray(sec.y),
                              "success": bool(sec.success), "message": sec.message}
        else:
            tr = simulate(p, run)
        res = window_points(tr, p, RQASettings.from_dict(rqa), Bearing.from_dict(bearing),
                            n_win, need_win)
        out["windows"] = [None if r is None else (point_arrays(r), r.message) for r in res]
    elif need_section:
        out["section"] = section_task((params, s.to_dict(), n))
    return out


@dataclass(frozen=True, eq=False)
class RegimeMap:
    """``values[law][quantity]``: arrays of shape (len(axis values), len(ric_um)), rows along
    the speed or load, columns along RIC; ``messages[law]`` likewise; ``meta`` all inputs."""

    ric_um: np.ndarray
    axis: str
    axis_values: np.ndarray
    values: Mapping[str, Mapping[str, np.ndarray]]
    messages: Mapping[str, np.ndarray]
    meta: Mapping
    #: ``spread[law][q]``: the sample standard deviation over the windows of each
    #: :data:`WINDOWED` quantity (NaN for K = 1)
    spread: Mapping[str, Mapping[str, np.ndarray]] = None

    @property
    def windows(self) -> int:
        return int(self.meta["windows"])

    def std(self, law: str, quantity: str) -> np.ndarray:
        """The spread over windows of a measure, ε or statistic (:data:`WINDOWED`)."""
        self.get(law, quantity)
        if quantity not in WINDOWED:
            raise ValueError(f"quantity = {quantity!r} has no spread over windows; these do: "
                             f"{', '.join(WINDOWED)}")
        return self.spread[law][quantity]

    @property
    def laws(self) -> tuple[str, ...]:
        return tuple(self.values)

    @property
    def axis_label(self) -> str:
        _, label, unit = AXES[self.axis]
        return f"{label} [{unit}]"

    def get(self, law: str, quantity: str) -> np.ndarray:
        if law not in self.values:
            raise ValueError(f"law = {law!r} is not in this map ({', '.join(self.laws)})")
        if quantity not in self.values[law]:
            raise ValueError(f"quantity = {quantity!r} is not one of {', '.join(QUANTITIES)}")
        return self.values[law][quantity]

    def rows(self) -> list[dict]:
        """The long table: one row per (law, axis value, RIC)."""
        out = []
        for law, q in self.values.items():
            for i, a in enumerate(self.axis_values):
                for j, r in enumerate(self.ric_um):
                    row = {"law": law, self.axis: float(a), "ric_um": float(r),
                           **{k: plain(q[k][i, j].item()) for k in QUANTITIES}}
                    if self.windows > 1:
                        row.update({f"{k}_std": plain(self.spread[law][k][i, j].item())
                                    for k in WINDOWED})
                    out.append({**row, "message": str(self.messages[law][i, j])})
        return out

    def to_pandas(self):
        import pandas as pd
        return pd.DataFrame(self.rows())

    def to_csv(self, path=None) -> str:
        """Long CSV with the inputs as ``# {json}`` comment lines first (pandas: ``comment='#'``)."""
        return table_csv("regime map", self.meta, self.to_pandas(), path)

    def to_json(self, path=None) -> str:
        """JSON: ``meta``, the axes, and per law and quantity the 2-D array (rows = axis)."""
        doc = {"meta": dict(self.meta), "ric_um": self.ric_um.tolist(), "axis": self.axis,
               self.axis: self.axis_values.tolist(),
               "values": {law: {k: v.tolist() for k, v in q.items()}
                          for law, q in self.values.items()},
               "messages": {law: m.tolist() for law, m in self.messages.items()}}
        if self.windows > 1:
            doc["std"] = {law: {k: v.tolist() for k, v in q.items()}
                          for law, q in self.spread.items()}
        text = json_text(doc)
        if path is not None:
            atomic_write_text(path, text)
        return text


def _check_one_axis(speed_rpm, load_n) -> str:
    if (speed_rpm is None) == (load_n is None):
        raise ValueError("give exactly one of speed_rpm and load_n as the map's grid "
                         f"(got {'both' if speed_rpm is not None else 'neither'}); the other is "
                         "taken from base")
    return "speed_rpm" if speed_rpm is not None else "load_n"


def regime_map(ric_um, speed_rpm=None, load_n=None, laws=DEFAULT_LAWS, windows: int = 1,
               base: ModelParams | None = None, sim: SimConfig | None = None,
               rqa: RQASettings | None = None, executor=None,
               progress: Callable[[int, int], None] | None = None, cache="default", *,
               bearing: Bearing | None = None, n_revolutions: int = DEFAULT_MAP_REVOLUTIONS,
               tol_um: float = DEFAULT_TOL_UM, max_period: int = DEFAULT_MAX_PERIOD) -> RegimeMap:
    """The map over ``ric_um`` (µm) × ``speed_rpm`` (rpm) or × ``load_n`` (vertical load, N).

    Exactly one of ``speed_rpm`` and ``load_n`` is given (a strictly increasing grid); the
    other comes from ``base``. ``windows``: K consecutive windows of ``sim.n_samples``
    samples after one transient (:mod:`bearing_app.study.windows`; K·n_samples inside
    SimConfig.n_samples' range), the cell their mean. ``executor``: None (threads on every
    core), a ``concurrent.futures.Executor`` or a ``dask.distributed.Client``; the result is
    the same bit for bit. ``progress(done, total)`` counts the points computed.
    """
    bearing = Bearing() if bearing is None else bearing
    axis = _check_one_axis(speed_rpm, load_n)
    grid = check_grid(ric_um, bearing)
    values = check_axis(axis, speed_rpm if axis == "speed_rpm" else load_n, bearing)
    law_objs = _check_laws(laws)
    base, sim, rqa = check_base(base, sim, rqa)
    windows = check_windows(windows, sim.n_samples)
    n = check_int("n_revolutions", n_revolutions, 1, MAX_REVOLUTIONS)
    tol_um = check_real("tol_um", tol_um, 0.0, math.inf, lo_open=True, unit="µm")
    max_period = check_int("max_period", max_period, 1, MAX_REVOLUTIONS)
    store = resolve_cache(cache)
    field_name = AXES[axis][0]
    jobs = [(law, a, float(r), point_params(base, float(r), law, bearing).replace(**{field_name: v}))
            for law in law_objs for a, v in zip(values, _model_values(axis, values, base, bearing))
            for r in grid]
    points, sections = _compute(jobs, sim, rqa, bearing, n, windows, store, executor, progress,
                                axis)
    cols = _assemble(points, sections, law_objs, len(values), len(grid), bearing, tol_um,
                     max_period)
    meta = {"version": __version__, "ric_um": grid.tolist(), "axis": axis,
            axis: values.tolist(), "laws": [law.to_dict() for law in law_objs],
            "windows": windows,
            "base": {k: v for k, v in base.to_dict().items() if k not in ("ric", "c", field_name)},
            "sim": sim.to_dict(), "rqa": rqa.to_dict(), "bearing": bearing.to_dict(),
            "n_revolutions": n, "tol_um": tol_um, "max_period": max_period}
    return RegimeMap(grid, axis, values, cols[0], cols[1], meta, cols[2])


def _compute(jobs, sim, rqa, bearing, n, n_win, store, executor, progress, axis):
    """Per job its K window results and its section: cached ones read, the rest computed."""
    # each entry's key is made once, for its lookup and for its store
    keys = [None] * len(jobs)
    points, sections = [[None] * n_win for _ in jobs], [None] * len(jobs)
    for i, (_, _, _, p) in enumerate(jobs if store is not None else ()):
        keys[i] = ([entry_key(kind, inp)
                    for kind, inp in window_keys(point_inputs(p, sim, rqa, bearing), n_win)],
                   section_key(p, sim, n))
        points[i] = [get_point(store, k, p) for k in keys[i][0]]
        sections[i] = section_from_cache(store, keys[i][1])
    todo = [i for i in range(len(jobs))
            if any(w is None for w in points[i]) or sections[i] is None]
    sim_d, rqa_d, bearing_d = sim.to_dict(), rqa.to_dict(), bearing.to_dict()
    specs = [(jobs[i][3].to_dict(), sim_d, rqa_d, bearing_d, n, n_win,
              tuple(w is None for w in points[i]), sections[i] is None) for i in todo]
    unit = AXES[axis][2]

    def keep(j, res):
        i = todo[j]
        p = jobs[i][3]
        for k, got in enumerate(res["windows"] or ()):
            if got is not None:
                points[i][k] = point_from_arrays(got[0], got[1], p)
                if store is not None:
                    put_point(store, keys[i][0][k], points[i][k])
        if res["section"] is not None:
            sections[i] = res["section"]
            if store is not None:
                section_to_cache(store, keys[i][1], res["section"])

    def label(spec):
        i = todo[specs.index(spec)] if spec in specs else 0
        law, a, r, _ = jobs[i]
        return f"(law {law.name}, RIC {r:g} µm, {axis} {a:g} {unit})"

    run_points(map_point_task, specs, executor=executor, progress=progress, on_result=keep,
               label=label)
    return points, sections


def _window_table(pts: list) -> dict[str, np.ndarray]:
    """(points, windows) arrays of every WINDOWED quantity."""
    q = {k: np.array([[w.measures[k] for w in ws] for ws in pts], dtype=float) for k in MEASURES}
    q["eps"] = np.array([[w.eps for w in ws] for ws in pts], dtype=float)
    for k in STAT_COLUMNS:
        q[k] = np.array([[w.stats[k] for w in ws] for ws in pts], dtype=float)
    return q


def _assemble(points, sections, law_objs, n_axis, n_ric, bearing, tol_um, max_period):
    values, messages, spread = {}, {}, {}
    per_law = n_axis * n_ric
    for li, law in enumerate(law_objs):
        name = _law_label(law, law_objs)
        sl = slice(li * per_law, (li + 1) * per_law)
        pts, secs = points[sl], sections[sl]
        win = _window_table(pts)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)     # a cell with no finite window
            q = {k: np.nanmean(v, axis=1) for k, v in win.items()}
            sd = {k: (np.nanstd(v, axis=1, ddof=1) if v.shape[1] > 1
                      else np.full(len(v), np.nan)) for k, v in win.items()}
        q["n_distinct"] = np.array([distinct_points(s, bearing.x0_um, tol_um) for s in secs])
        q["period"] = np.array([section_period(np.c_[s["x"], s["y"]] * bearing.x0_um, tol_um,
                                               max_period) for s in secs])
        q["success"] = np.array([all(w.success for w in ws) and s["success"]
                                 for ws, s in zip(pts, secs)])
        values[name], spread[name] = _grids(q, n_axis, n_ric), _grids(sd, n_axis, n_ric)
        messages[name] = np.array([_message(ws, s) for ws, s in zip(pts, secs)]).reshape(
            n_axis, n_ric)
    return values, messages, spread


def _grids(q: dict, n_axis: int, n_ric: int) -> dict[str, np.ndarray]:
    out = {k: v.reshape(n_axis, n_ric) for k, v in q.items()}
    for v in out.values():
        v.setflags(write=False)
    return out


def _message(windows, section) -> str:
    if not section["success"]:
        return f"section: {section['message']}"
    bad = [(k, w.message) for k, w in enumerate(windows) if not w.success]
    if not bad:
        return "ok"
    return bad[0][1] if len(windows) == 1 else f"window {bad[0][0]}: {bad[0][1]}"
