"""The state of the app's Maps section: its controls, its results and the background computation
that makes them. Param only (no panel), testable without a browser.

:class:`MapState` serves one :class:`~bearing_app.ui.state.AppState` (``app``): the regime map
(:func:`bearing_app.study.regime_map.regime_map`) of the app's current damping law over the
RIC range of the app's sweep × shaft speed or vertical load, and the bifurcation diagram
(:func:`bearing_app.study.bifurcation.bifurcation`) over the same RIC range, both at the app's
other settings (operating point, sampling, RQA; one window).

What starts a computation: opening the section when it shows no map of the current settings,
and the Compute button. Nothing else does — a 25 × 17 map takes a few seconds, a 50 × 33 one
15–30 s. A change of any setting the map depends on (everything but the RIC, and the speed or
load of its own axis, which the marker follows) marks the map shown as stale; Compute brings it
up to date. Cancel (or a new Compute) stops a running one within one batch of points; the
points it finished stay cached. Points run on threads :attr:`NICE` steps nicer than the server,
so the slider's own point keeps its share of the CPU.

Controls are URL state like the app's (names ``map_*``, checked by :func:`.inputs.apply`);
the grid's cross-checks (lower end below the upper, at most :attr:`MAX_CELLS` cells) are said
in :attr:`map_error` when Compute is asked for.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import threading
import time
from typing import Callable

import numpy as np
import param

from ..dynamics.params import field_specs
from ..dynamics.units import OperatingPoint
from ..recurrence.measures import MEASURES
from ..study.bifurcation import bifurcation
from ..study.regime_map import regime_map
from ..study.sweep import start_worker

__all__ = ["MapState", "MAP_QUANTITIES", "QUANTITY_LABELS", "Cancelled"]

_OP = field_specs(OperatingPoint)

#: What the map can show, and how the select names it.
QUANTITY_LABELS = {**{m: m for m in MEASURES}, "rms_m_s2": "RMS of X″ [m/s²]",
                   "peak_m_s2": "peak of X″ [m/s²]", "contact_loss": "contact-loss fraction",
                   "n_distinct": "distinct Poincaré points"}
MAP_QUANTITIES = tuple(QUANTITY_LABELS)
#: The map's second axis: control value → (regime_map argument, AppState parameter).
AXIS_ARGS = {"speed": ("speed_rpm", "speed_rpm"), "load": ("load_n", "load_n")}


class Cancelled(Exception):
    """Raised from the progress callback to stop a running map."""


def _range(spec, default: float, label: str, lo_open: bool = False):
    lo, hi = spec.ui_range
    return param.Number(default=default, bounds=(lo, hi), label=label,
                        inclusive_bounds=(not (spec.lo_open or lo_open), not spec.hi_open))


class MapState(param.Parameterized):
    """Controls and results of the Maps section of ``app``."""

    map_open = param.Boolean(default=False, label="Maps section open")
    map_quantity = param.Selector(default="DET", objects=list(MAP_QUANTITIES),
                                  label="Map quantity")
    map_axis = param.Selector(default="speed", objects=list(AXIS_ARGS), label="Map axis")
    map_ric_n = param.Integer(default=25, bounds=(2, 100), label="Map RIC points")
    map_axis_n = param.Integer(default=17, bounds=(2, 60), label="Map speed or load points")
    # a section needs a turning shaft: speeds above 0
    map_speed_lo = _range(_OP["speed_rpm"], 2000.0, "Map speed from [rpm]", lo_open=True)
    map_speed_hi = _range(_OP["speed_rpm"], 10000.0, "Map speed to [rpm]", lo_open=True)
    map_load_lo = _range(_OP["load_x_n"], 20.0, "Map load from [N]")
    map_load_hi = _range(_OP["load_x_n"], 500.0, "Map load to [N]")

    input_error = param.String(default="", precedence=-1)
    map_result = param.Parameter(default=None, precedence=-1)
    bif_result = param.Parameter(default=None, precedence=-1)
    map_running = param.Boolean(default=False, precedence=-1)
    map_progress = param.Number(default=0.0, bounds=(0, 1), precedence=-1)
    map_error = param.String(default="", precedence=-1)
    #: The map shown is of other settings than the controls' (Compute brings it up to date).
    map_stale = param.Boolean(default=False, precedence=-1)

    #: Most cells a map may have (~30 s on two idle cores at the default sampling).
    MAX_CELLS = 2500
    #: Section points per RIC of the bifurcation diagram.
    REVOLUTIONS = 200
    NICE = 10
    PROGRESS_INTERVAL_S = 0.25
    #: Settings that change the map but are not map controls (the marker's two are not here).
    GRID_CONTROLS = ("map_axis", "map_ric_n", "map_axis_n", "map_speed_lo", "map_speed_hi",
                     "map_load_lo", "map_load_hi")

    def __init__(self, app, **params):
        super().__init__(**params)
        self.app = app
        #: How results reach the page: the app's (its session's event loop when served).
        self.dispatch: Callable[[Callable[[], None]], None] = lambda fn: self.app.dispatch(fn)
        self._lock = threading.Lock()
        self._generation = 0
        self._cancel: threading.Event | None = None
        self._thread: threading.Thread | None = None
        self._shown: tuple | None = None        # the settings of the map shown
        self._closed = False
        #: False until the page is up (the view says when): opening computes only then.
        self.started = True
        app.param.watch(self._on_settings, [n for n in app.SWEEP_INPUTS + ("damping",)
                                            if n not in app.BAND_INPUTS])
        self.param.watch(self._on_settings, list(self.GRID_CONTROLS))
        self.param.watch(self._on_open, ["map_open"])

    @classmethod
    def control_names(cls) -> list[str]:
        """The URL-visible controls (results have negative precedence)."""
        return [n for n, p in cls.param.objects("existing").items()
                if n != "name" and (p.precedence is None or p.precedence >= 0)]

    # --- the grid ---------------------------------------------------------------------------
    def axis_param(self) -> str:
        """The AppState parameter of the map's second axis (``speed_rpm`` or ``load_n``)."""
        return AXIS_ARGS[self.map_axis][1]

    def grid_problem(self) -> str:
        """What is wrong with the grid the controls describe ("" when nothing)."""
        lo, hi = (self.map_speed_lo, self.map_speed_hi) if self.map_axis == "speed" else \
            (self.map_load_lo, self.map_load_hi)
        names = ("speed", "rpm") if self.map_axis == "speed" else ("load", "N")
        if not lo < hi:
            return (f"Map {names[0]} from {lo:g} to {hi:g} {names[1]}: the upper end must be "
                    "above the lower one.")
        cells = self.map_ric_n * self.map_axis_n
        if cells > self.MAX_CELLS:
            return (f"Map grid {self.map_ric_n} × {self.map_axis_n} = {cells} cells: at most "
                    f"{self.MAX_CELLS} are computed in the app (bearing-app map computes "
                    "larger ones).")
        return ""

    def grids(self) -> tuple[np.ndarray, np.ndarray]:
        """(RIC µm, speed rpm or load N) of the map: evenly spaced, rounded to 0.01 µm and
        1 rpm or 0.1 N, so a clicked cell moves the app to a value one can type (the axis
        unrounded where rounding would merge two of its values)."""
        g = self.app.grid_um
        speed = self.map_axis == "speed"
        lo, hi = (self.map_speed_lo, self.map_speed_hi) if speed else \
            (self.map_load_lo, self.map_load_hi)
        axis = np.linspace(lo, hi, self.map_axis_n)
        rounded = np.round(axis, 0 if speed else 1)
        return (np.round(np.linspace(min(g), max(g), self.map_ric_n), 2),
                rounded if np.all(np.diff(rounded) > 0) else axis)

    def settings(self) -> tuple:
        """Everything the map depends on (compared to mark the map shown stale)."""
        a = self.app
        skip = {self.axis_param(), "ric_um"}
        app = tuple((n, getattr(a, n)) for n in a.SWEEP_INPUTS + ("damping",)
                    if n not in a.BAND_INPUTS and n not in skip)
        return app + tuple((n, getattr(self, n)) for n in self.GRID_CONTROLS)

    def inputs(self) -> tuple[dict, dict]:
        """The arguments of regime_map and of bifurcation for the current settings."""
        a = self.app
        ric, axis = self.grids()
        law = a.point_law()
        common = dict(base=a.model_params(), sim=a.sim_config(), bearing=a.bearing)
        arg = AXIS_ARGS[self.map_axis][0]
        m = dict(ric_um=ric, laws=(law,), rqa=a.rqa_settings(), **{arg: axis}, **common)
        n_bif = min(200, 2 * self.map_ric_n)
        b = dict(ric_um=np.linspace(ric[0], ric[-1], n_bif), law=law,
                 n_revolutions=self.REVOLUTIONS, **common)
        return m, b

    # --- computing --------------------------------------------------------------------------
    def _on_open(self, event) -> None:
        if event.new:
            self._compute_if_needed()

    def _compute_if_needed(self) -> None:
        if self.started and (self.map_result is None or self.map_stale) and \
                not self.map_running:
            self.compute()

    def start(self) -> None:
        """The page is up: from now on opening the section computes (and now, if it is open)."""
        self.started = True
        if self.map_open:
            self._compute_if_needed()

    def _on_settings(self, *events) -> None:
        if self._shown is not None:
            stale = self.settings() != self._shown
            if stale != self.map_stale:
                self.map_stale = stale

    def compute(self) -> None:
        """Cancel a running map and start one of the current settings in a thread."""
        problem = self.grid_problem()
        try:
            inputs = None if problem else self.inputs()
        except ValueError as exc:
            problem = str(exc)
        with self._lock:
            if self._closed:
                return
            self._supersede()
            gen = self._generation
            if not problem:
                cancel = self._cancel = threading.Event()
                self._thread = threading.Thread(
                    target=self._work, args=(gen, inputs, self.settings(), cancel),
                    name=f"map-{gen}", daemon=True)
        if problem:
            self.param.update(map_error=problem, map_running=False)
            return
        self.param.update(map_error="", map_running=True, map_progress=0.0)
        self._thread.start()

    def cancel(self) -> None:
        """Stop the running map (its finished points stay cached)."""
        with self._lock:
            self._supersede()
        self.param.update(map_running=False)

    def close(self) -> None:
        with self._lock:
            self._supersede()
            self._closed = True
        self.dispatch = lambda fn: None

    def wait(self, timeout: float = 120.0) -> bool:
        """Block until the running map has finished (tests, notebooks)."""
        t = self._thread
        if t is not None:
            t.join(timeout)
            return not t.is_alive()
        return True

    def _supersede(self) -> None:
        if self._cancel is not None:
            self._cancel.set()
        self._generation += 1

    def _current(self, gen: int) -> bool:
        return gen == self._generation and not self._closed

    def _work(self, gen, inputs, settings, cancel) -> None:
        m_args, b_args = inputs
        n_map = len(m_args["ric_um"]) * len(next(v for k, v in m_args.items()
                                                 if k in ("speed_rpm", "load_n")))
        n_all = n_map + len(b_args["ric_um"])
        last = [-1e9]

        def progress(offset):
            def report(done, total):
                if cancel.is_set():
                    raise Cancelled
                now = time.monotonic()
                if now - last[0] >= self.PROGRESS_INTERVAL_S:
                    last[0] = now
                    self.dispatch(lambda: self._publish(gen, map_progress=(offset + done) / n_all))
            return report

        pool = cf.ThreadPoolExecutor(max_workers=os.cpu_count() or 1, thread_name_prefix="map",
                                     initializer=start_worker, initargs=(self.NICE,))
        try:
            res = regime_map(**m_args, executor=pool, progress=progress(0))
            bif = bifurcation(**b_args, executor=pool, progress=progress(n_map))
        except Cancelled:
            return
        except Exception as exc:  # noqa: BLE001 - said in the page, never raised into it
            msg = str(exc) if isinstance(exc, ValueError) else \
                f"Unexpected error ({type(exc).__name__}): {exc}"
            self.dispatch(lambda: self._publish(gen, map_error=msg, map_running=False))
            return
        finally:
            pool.shutdown(wait=False, cancel_futures=True)

        def done():
            if self._current(gen):
                self._shown = settings
                self._publish(gen, map_result=res, bif_result=bif, map_running=False,
                              map_progress=1.0, map_stale=self.settings() != settings)
        self.dispatch(done)

    def _publish(self, gen: int, **values) -> None:
        if self._current(gen):
            with self.app.batch():
                self.param.update(**values)

    # --- the current point and clicks ---------------------------------------------------------
    def marker(self) -> tuple[float, float]:
        """(RIC µm, speed rpm or load N) of the app's current point, on the axis of the map
        shown (of the controls while none is)."""
        axis = self.axis_param() if self.map_result is None else self.map_result.axis
        return float(self.app.ric_um), float(getattr(self.app, axis))

    def cell_at(self, ric: float, value: float) -> tuple[float, float] | None:
        """The grid point of the map shown nearest to (ric, value), or None without a map."""
        m = self.map_result
        if m is None:
            return None
        i = int(np.argmin(np.abs(m.ric_um - ric)))
        j = int(np.argmin(np.abs(m.axis_values - value)))
        return float(m.ric_um[i]), float(m.axis_values[j])
