"""The app's state: every control as a ``param`` parameter, and the results they produce.

Plain param + the core: no panel, no holoviews, so the app's logic is testable without a
browser and reusable from a notebook (``AppState().param.update(ric_um=42)``, then read
``.trajectory``, ``.point``, ``.rp``, ``.sweep_result``).

* Ranges, one rule: a control's ``bounds`` (open ends included) are the core's range, read
  from its ``FieldSpec`` (OperatingPoint, ModelParams, SimConfig, RQASettings,
  FixedRecurrenceRate, ``Preset.n_rp``); where the core has no upper end (m, τ, N) the bound
  is the spec's ``ui_hi``, a practical maximum kept in the core next to the range with its
  reason, and the Theiler window stops at N − 1. ``softbounds`` exist only for sliders, as the
  useful range the slider spans; each such slider has a number input beside it that takes the
  whole range (``.controls``), so every value a link may carry can also be entered.
  Values a user enters go through :func:`.inputs.apply` (rounded, checked, refusals reported
  in :attr:`input_error`); setting a parameter from code is checked by param alone.
* The RQA size N is the control; the simulation keeps N + (m − 1)τ samples, so no combination
  of τ, m and N can be too short for the embedding.
* Changing the RIC recomputes only the current point; changing anything else also restarts the
  clearance sweep (:mod:`.background`: the running one is cancelled at once, the new one starts
  when the inputs have been still for :attr:`SWEEP_DEBOUNCE_S`). Until it ends the curves shown
  are marked :attr:`sweep_stale`, and :meth:`pending_changes` says which settings they lack.
* Results are published through :attr:`dispatch` (the app sets it to the session's event loop:
  Bokeh models may only change there), a point only if no newer one was asked for; before
  that, :attr:`prepare` may render views from them in the computing thread.
* Every failure ends up as a message in :attr:`error` (point) or :attr:`sweep_error`, never as
  an exception in a callback.
"""

from __future__ import annotations

import contextlib
import threading
import traceback
from typing import Callable

import param

from ..study.point import cached_simulate
from ..dynamics.damping import ConstantDamping, LinearDamping, SteppedDamping, parse_table
from ..dynamics.params import LAW_NAMES, Bearing, ModelParams, SimConfig, field_specs
from ..recurrence.conventions import CONVENTIONS, METRICS
from ..recurrence.thresholds import FixedRecurrenceRate
from ..recurrence.measures import MEASURES, RQASettings, rqa
from ..study.palette import PAPER_NINE  # the nine measures the paper plots (Figs. 5–8)
from ..study.presets import DEFAULT, DEFAULT_GRID_UM, PAPER, WINDOWS_SPEC, Preset
from .._priority import interactive
from .background import SweepRunner
from ..dynamics.units import OperatingPoint, to_model

__all__ = ["AppState", "PAPER_NINE", "PRESETS", "parse_table", "point_results"]


_OP = field_specs(OperatingPoint)
_MODEL = field_specs(ModelParams)
_SIM = field_specs(SimConfig)
_RQA = field_specs(RQASettings)
_N = field_specs(Preset)["n_rp"]
_DEFAULT_OP = DEFAULT.operating


def _num(spec, default, soft, step, label, **kw):
    return param.Number(default=default, bounds=spec.ui_range, softbounds=soft, step=step,
                        inclusive_bounds=(not spec.lo_open, not spec.hi_open), label=label, **kw)


def _int(spec, default, soft, label, hi=None):
    lo, spec_hi = spec.ui_range
    return param.Integer(default=default, bounds=(int(lo), int(spec_hi if hi is None else hi)),
                         softbounds=soft, label=label)


class AppState(param.Parameterized):
    """Controls and results of the bearing app."""

    # --- the operating point ------------------------------------------------------------
    ric_um = _num(_OP["ric_um"], 15.0, (1.0, 50.0), 0.5, "RIC [µm]")
    damping = param.Selector(default="variable", objects=["variable", "constant"],
                             label="Damping of this point")
    variable_law = param.Selector(default="stepped",
                                  objects=[n for n in LAW_NAMES if n != "constant"],
                                  label="Variable law")
    c_constant = _num(_MODEL["c"], 0.01, None, 0.001, "Constant c̃")
    table = param.String(default="1:0.10, 25:0.05, 50:0.01", label="Table law (RIC µm : c̃, …)")

    # --- recurrence analysis ----------------------------------------------------------------
    tau = _int(_RQA["tau"], DEFAULT.rqa.tau, (1, 30), "Delay τ [samples]")
    m = _int(_RQA["m"], DEFAULT.rqa.m, (1, 12), "Dimension m")
    rr = _num(field_specs(FixedRecurrenceRate)["rate"], DEFAULT.rqa.threshold.rate, (0.01, 0.2),
              0.005, "Target recurrence rate")
    n_rp = _int(_N, DEFAULT.n_rp, None, "RQA length N [vectors]")
    metric = param.Selector(default="euclidean", objects=list(METRICS), label="Norm")
    # w ≤ N − 1 (recurrence.settings.check_theiler): here for the largest N, and for the
    # current N where a user enters it (.inputs)
    theiler = _int(_RQA["theiler"], 1, None, "Theiler window", hi=_N.ui_hi - 1)
    convention = param.Selector(default="crp", objects=list(CONVENTIONS),
                                label="RQA convention")

    # --- advanced: operating conditions and sampling ------------------------------------
    speed_rpm = _num(_OP["speed_rpm"], _DEFAULT_OP.speed_rpm, (500.0, 15000.0), 50.0,
                     "Shaft speed [rpm]")
    load_n = _num(_OP["load_x_n"], _DEFAULT_OP.load_x_n, (0.0, 1000.0), 1.0,
                  "Vertical load W_x [N]")
    load_y_n = _num(_OP["load_y_n"], _DEFAULT_OP.load_y_n, None, 1.0, "Horizontal load W_y [N]")
    ecc_um = _num(_OP["ecc_um"], _DEFAULT_OP.ecc_um, (0.0, 20.0), 0.1, "Eccentricity [µm]")
    a_in_um = _num(_OP["a_in_um"], _DEFAULT_OP.a_in_um, None, 0.05,
                   "Inner waviness amplitude [µm]")
    n_in = _int(_OP["n_in"], _DEFAULT_OP.n_in, None, "Inner waviness order")
    a_out_um = _num(_OP["a_out_um"], _DEFAULT_OP.a_out_um, None, 0.05,
                    "Outer waviness amplitude [µm]")
    n_out = _int(_OP["n_out"], _DEFAULT_OP.n_out, None, "Outer waviness order")
    dt = _num(_SIM["dt"], DEFAULT.sim.dt, None, 0.005, "Sampling step Δτ")
    t_transient = _num(_SIM["t_transient"], DEFAULT.sim.t_transient, None, 50.0,
                       "Discarded transient τ")

    # --- view options -------------------------------------------------------------------------
    # the trace is the one view with a dimensionless form (the others are in µm, mm/s, kHz)
    units = param.Selector(default="SI", objects=["SI", "dimensionless"],
                           label="Units of the acceleration trace")
    show_y = param.Boolean(default=False, label="Show horizontal acceleration")
    measures = param.ListSelector(default=list(PAPER_NINE), objects=list(MEASURES),
                                  label="Quantifiers vs clearance")
    overlay = param.Selector(default="overlaid", objects=["overlaid", "side by side"],
                             label="Constant vs variable")
    focus = param.Selector(default="DET", objects=list(MEASURES),
                           label="Quantifier beside the trace")

    # --- the sweep's spread: windows and surrogates (docs/rqa.md §5) -----------------------
    windows = _int(WINDOWS_SPEC, 1, (1, 32), "Windows per point K")
    # 19 and 39 surrogates: the 5–95 % band of a two-sided test at 10 % and 5 %
    surrogates = param.Selector(default="off", objects=["off", "19", "39"],
                                label="Surrogates per window")

    # --- results (read-only for the user) -------------------------------------------------
    trajectory = param.Parameter(default=None, precedence=-1)
    rp = param.Parameter(default=None, precedence=-1)
    point = param.Parameter(default=None, precedence=-1)       # RQAResult of the current point
    error = param.String(default="", precedence=-1)
    #: What the last input refused, one line per value (:func:`.inputs.apply`); "" when none.
    input_error = param.String(default="", precedence=-1)
    marker_ric = param.Number(default=None, allow_None=True, precedence=-1)  # RIC of the results
    sweep_result = param.Parameter(default=None, precedence=-1)
    sweep_progress = param.Number(default=0.0, bounds=(0, 1), precedence=-1)
    sweep_running = param.Boolean(default=False, precedence=-1)
    sweep_error = param.String(default="", precedence=-1)
    #: The curves shown are of other settings than the controls' (a new sweep is on its way).
    sweep_stale = param.Boolean(default=False, precedence=-1)
    #: The controls' values when the sweep shown was started (:meth:`pending_changes`).
    sweep_settings = param.Dict(default={}, precedence=-1)
    #: The result shown is the one-window sweep; the windows' (and surrogates') bands follow.
    sweep_bands_pending = param.Boolean(default=False, precedence=-1)

    #: Controls that change the point but not the sweep.
    POINT_ONLY = ("ric_um", "damping")
    #: Controls that change both the point and the sweep.
    SWEEP_INPUTS = ("variable_law", "c_constant", "table", "tau", "m", "rr", "n_rp", "metric",
                    "theiler", "convention", "speed_rpm", "load_n", "load_y_n", "ecc_um",
                    "a_in_um", "n_in", "a_out_um", "n_out", "dt", "t_transient", "windows",
                    "surrogates")
    #: Sweep inputs that leave the current point as it is (only the sweep's bands change).
    BAND_INPUTS = ("windows", "surrogates")

    #: The background sweep's threads run this much nicer than the server (Linux), so they take
    #: only what the browser and the slider's own point leave of the CPU: on 2 cores, a sweep
    #: at normal priority delayed the first page's paint by ~0.3 s.
    SWEEP_NICE = 10
    #: Shortest time between two progress updates of the background sweep (the final one,
    #: 100 %, is always sent): ~4 per second instead of one per point (20–30 per second).
    PROGRESS_INTERVAL_S = 0.25
    #: A sweep starts when the sweep inputs have been still this long (a slider drag or a
    #: preset changing ten controls starts one sweep, not one per value).
    SWEEP_DEBOUNCE_S = 0.4

    def __init__(self, *, auto_sweep: bool = True, grid_um=DEFAULT_GRID_UM,
                 dispatch: Callable[[Callable[[], None]], None] | None = None,
                 sweep_workers: int | None = None, **params):
        super().__init__(**params)
        self.bearing = Bearing()
        self.grid_um = tuple(grid_um)
        self.auto_sweep = auto_sweep
        self.sweep_workers = sweep_workers
        self.dispatch = dispatch or (lambda fn: fn())
        #: Context managers around every batch of result updates: one message; a sweep's may
        #: add models (the app then recomputes the document's model graph once, not per view)
        self.batch = self.sweep_batch = contextlib.nullcontext
        #: Called with a new point's results in the thread that computed them, before they are
        #: published: the app renders its heaviest views there, off the page's event loop.
        self.prepare: Callable[[dict], None] | None = None
        self._point_lock = threading.Lock()
        self._compute_lock = threading.Lock()
        self._point_generation = 0
        self._runner = SweepRunner(self, debounce_s=self.SWEEP_DEBOUNCE_S, nice=self.SWEEP_NICE,
                                   progress_interval_s=self.PROGRESS_INTERVAL_S)
        self.param.watch(self._on_point_change,
                         [n for n in self.POINT_ONLY + self.SWEEP_INPUTS
                          if n not in self.BAND_INPUTS])
        self.param.watch(self._on_sweep_change, list(self.SWEEP_INPUTS))
        self.update_point()
        if auto_sweep:
            self.start_sweep()

    # --- derived inputs -------------------------------------------------------------------
    def laws(self):
        """(constant law, variable law) as compared in the sweep."""
        const = ConstantDamping(self.c_constant)
        if self.variable_law == "stepped":
            var = SteppedDamping()
        elif self.variable_law == "linear":
            var = LinearDamping()
        else:
            var = parse_table(self.table)
        return const, var

    def point_law(self):
        const, var = self.laws()
        return const if self.damping == "constant" else var

    def operating_point(self) -> OperatingPoint:
        return OperatingPoint(speed_rpm=self.speed_rpm, load_x_n=self.load_n,
                              load_y_n=self.load_y_n, ecc_um=self.ecc_um, ric_um=self.ric_um,
                              a_in_um=self.a_in_um, n_in=self.n_in, a_out_um=self.a_out_um,
                              n_out=self.n_out)

    def model_params(self) -> ModelParams:
        return to_model(self.operating_point(), self.bearing, damping=self.point_law())

    def sim_config(self) -> SimConfig:
        return DEFAULT.sim.replace(dt=self.dt, t_transient=self.t_transient,
                                   n_samples=self.n_rp + (self.m - 1) * self.tau)

    def rqa_settings(self) -> RQASettings:
        return RQASettings(m=self.m, tau=self.tau, threshold=FixedRecurrenceRate(self.rr),
                           metric=self.metric, theiler=self._theiler(),
                           convention=self.convention)

    def _theiler(self) -> int:
        # said, not clamped: a window this wide would leave no pair of vectors to compare
        if self.theiler > self.n_rp - 1:
            raise ValueError(f"{self.param.theiler.label} = {self.theiler} leaves no pair of "
                             f"vectors to compare: with {self.param.n_rp.label} = {self.n_rp} it "
                             f"must be at most {self.n_rp - 1}")
        return self.theiler

    # --- the current point ----------------------------------------------------------------
    def _on_point_change(self, *events):
        self.update_point()

    def update_point(self) -> None:
        """Simulate the current point and compute its RP and RQA (synchronously, ~20–35 ms here).

        Safe when events arrive on several threads (``panel serve --num-threads``): points are
        computed one at a time from a snapshot of the controls, and a result is published (on
        the page's event loop, through :attr:`dispatch`) only if no newer request came in, so
        the last value of a burst of slider moves is the one shown, with its own RIC.
        """
        with self._point_lock:
            self._point_generation += 1
            gen = self._point_generation
        with interactive(), self._compute_lock:    # background work waits meanwhile
            if gen != self._point_generation:
                return  # a newer request is queued behind us; skip this stale one
            ric = self.ric_um
            results = point_results(lambda: (self.model_params(), self.sim_config(),
                                             self.rqa_settings()))
            if self.prepare is not None and gen == self._point_generation:
                try:
                    self.prepare(results)
                except Exception:  # noqa: BLE001 - the views render it themselves then
                    traceback.print_exc()
        self.dispatch(lambda: self._publish(gen, marker_ric=ric, **results))

    def _publish(self, gen: int, **results) -> None:
        """Set result parameters together, inside :attr:`batch`, unless a newer point was
        asked for since (its own publication follows)."""
        if gen != self._point_generation:
            return
        with self.batch():
            self.param.update(**results)

    # --- the sweep ------------------------------------------------------------------------
    def _on_sweep_change(self, *events):
        if self.auto_sweep:
            self._runner.request()

    def sweep_inputs(self):
        base = self.model_params()
        return dict(ric_um=self.grid_um, laws=self.laws(), base=base, sim=self.sim_config(),
                    rqa=self.rqa_settings(), bearing=self.bearing, windows=self.windows,
                    surrogates=0 if self.surrogates == "off" else int(self.surrogates))

    def start_sweep(self) -> None:
        """Cancel any running sweep and start one for the current settings in a thread (every
        change of a sweep input does this by itself while :attr:`auto_sweep` is on)."""
        self._runner.start()

    def close(self) -> None:
        """Stop a running sweep and drop its result (the app calls this when its browser
        session ends, so a closed tab does not keep the cores busy)."""
        self._runner.close()
        self.dispatch = lambda fn: None

    def wait_for_sweep(self, timeout: float = 60.0) -> bool:
        """Block until the latest requested sweep has finished (for tests and notebooks)."""
        return self._runner.wait(timeout)

    def pending_changes(self) -> dict:
        """The sweep inputs whose values differ from those of the curves shown:
        ``{name: (shown, now)}`` (empty while no curves are shown)."""
        shown = self.sweep_settings
        if not shown:
            return {}
        return {n: (shown.get(n), getattr(self, n)) for n in self.SWEEP_INPUTS
                if shown.get(n) != getattr(self, n)}

    # the runner's reports (on the page's event loop when served; gen: which sweep)
    def sweep_pending_changed(self, gen: int) -> None:
        if self._runner.current(gen):
            self._publish_sweep(sweep_running=True, sweep_progress=0.0, sweep_error="",
                                sweep_stale=self.sweep_result is not None)

    def sweep_started(self, gen: int) -> None:
        self.sweep_pending_changed(gen)

    def sweep_progressed(self, gen: int, fraction: float) -> None:
        if self._runner.current(gen):
            self.param.update(sweep_progress=fraction)

    def sweep_finished(self, gen: int, result, settings: dict) -> None:
        if self._runner.current(gen):
            self._publish_sweep(sweep_result=result, sweep_settings=settings,
                                sweep_running=False, sweep_progress=1.0, sweep_stale=False,
                                sweep_bands_pending=False)

    def sweep_curves_ready(self, gen: int, result, settings: dict) -> None:
        """The one-window curves of a sweep whose windows' bands are still computing."""
        if self._runner.current(gen):
            self._publish_sweep(sweep_result=result, sweep_settings=settings,
                                sweep_stale=False, sweep_bands_pending=True)

    def sweep_failed(self, gen: int, message: str) -> None:
        if self._runner.current(gen):
            self._publish_sweep(sweep_error=message, sweep_running=False,
                                sweep_bands_pending=False)

    def _publish_sweep(self, **results) -> None:
        with self.sweep_batch():
            self.param.update(**results)

    # --- presets ----------------------------------------------------------------------------
    def apply_preset(self, name: str) -> None:
        if name not in PRESETS:
            raise ValueError(f"preset = {name!r} is not one of {', '.join(PRESETS)}")
        self.param.update(**PRESETS[name])

    # --- exports --------------------------------------------------------------------------------
    def settings_dict(self) -> dict:
        """Every control's value (what the URL and the exported files carry)."""
        return {n: getattr(self, n) for n in self.control_names()}

    @classmethod
    def control_names(cls) -> list[str]:
        """The user-facing parameters (results have negative precedence)."""
        return [n for n, p in cls.param.objects("existing").items()
                if n != "name" and (p.precedence is None or p.precedence >= 0)]


def _paper_preset() -> dict:
    r = PAPER.rqa
    return {"dt": PAPER.sim.dt, "t_transient": PAPER.sim.t_transient, "tau": r.tau, "m": r.m,
            "rr": r.threshold.rate, "n_rp": PAPER.n_rp, "metric": r.metric, "theiler": r.theiler,
            "convention": r.convention}


#: One-click settings of the app: "default" (every control back to its default) and "paper"
#: (the paper's sampling and RQA settings, bearing_app.study.presets.PAPER).
PRESETS = {
    "default": {n: AppState.param[n].default for n in AppState.SWEEP_INPUTS + AppState.POINT_ONLY},
    "paper": _paper_preset(),
}


def point_results(inputs: Callable[[], tuple]) -> dict:
    """Trajectory, recurrence matrix and RQA (the state's result parameters) of the point whose
    (ModelParams, SimConfig, RQASettings) ``inputs()`` gives; a failure, the inputs' own
    included, is a message in ``error``, never an exception."""
    try:
        params, sim, settings = inputs()
        tr = cached_simulate(params, sim)
        if not tr.success:
            return dict(trajectory=tr, rp=None, point=None,
                        error=f"Simulation failed: {tr.message}")
        # one pass: the measures straight from the bit-set, which is also the plot's matrix
        res = rqa(tr.ax, settings=settings)
        return dict(trajectory=tr, rp=res.recurrence, point=res, error="")
    except ValueError as exc:
        return dict(trajectory=None, rp=None, point=None, error=str(exc))
    except Exception as exc:  # noqa: BLE001 - never let a callback raise into the server
        traceback.print_exc()
        return dict(trajectory=None, rp=None, point=None,
                    error=f"Unexpected error ({type(exc).__name__}): {exc}")
