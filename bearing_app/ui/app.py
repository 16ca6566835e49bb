"""The Panel app: a ``pn.viewable.Viewer`` over :class:`~bearing_app.ui.state.AppState`.

* Widgets are built ``from_param`` from the state, so their ranges are the core's bounds.
* The figures (:mod:`.figures`, :mod:`.sweep_view`) are built once and updated in place when the
  state publishes new results; all changes of one update go to the browser in one message
  (``pn.io.hold``), and zoom/pan survive updates.
* ``__panel__`` returns a BootstrapTemplate; the same object displays in Jupyter.
* The whole state lives in the URL (``pn.state.location``), so a link reproduces a view.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import threading

import numpy as np
import panel as pn
import param
from bokeh.models import Div

from .._version import __version__
from ..study.classes import CLEARANCE_CLASSES, classes_containing
from ..recurrence.measures import MEASURES
from ..dynamics.units import rpm_to_omega, sampling_rate_hz, scales
from .figures import (CLASS_COLORS, DampingFigure, OrbitFigure, PhaseFigure, RecurrenceFigure,
                      SpectrumFigure, TraceFigure)
from .state import AppState
from .sweep_view import SweepGrid

__all__ = ["BearingApp", "MEASURE_INFO"]

pn.extension(throttled=True, sizing_mode="stretch_width")

MEASURE_INFO = {
    "RR": "recurrence rate", "DET": "determinism", "L": "mean diagonal line length",
    "Lmax": "longest diagonal line", "ENTR": "entropy of diagonal lengths",
    "LAM": "laminarity", "TT": "trapping time", "Vmax": "longest vertical line",
    "T1": "recurrence time, 1st type", "T2": "recurrence time, 2nd type",
    "RTE": "recurrence time entropy", "Clust": "clustering coefficient", "Trans": "transitivity",
}

_ACCENT = "#1f4e9c"
_NOTE = {"color": "#555", "font-size": "12px"}
_ALERT = {"warning": {"color": "#664d03", "background-color": "#fff3cd", "border-color": "#ffecb5"},
          "danger": {"color": "#842029", "background-color": "#f8d7da", "border-color": "#f5c2c7"}}


def _text(html: str, height: int | None = None, styles: dict | None = None, **pane_kw):
    """Static or changing text as a Bokeh Div in a Bokeh pane.

    A Panel HTML or Markdown pane re-sends its stylesheets on every change and re-lays out the
    whole main-area item it sits in; a Div of fixed height re-lays out only itself. And no
    Panel HTML model in the page means no MathJax bundle (:func:`_without_mathjax`)."""
    div = Div(text=html, sizing_mode="stretch_width", height=height, styles=styles or {})
    pane_kw.setdefault("margin", (0, 10))
    return pn.pane.Bokeh(div, **pane_kw)


def _heading(text: str, level: int = 3, **pane_kw):
    size = {3: "1.3rem", 4: "1.1rem"}[level]
    return _text(f"<div style='font-size:{size};font-weight:500;margin:4px 0'>{text}</div>",
                 **pane_kw)


def _band_key() -> str:
    """The colour key of the clearance bands drawn in the sweep figures (same colours, the
    swatch a little stronger than the bands' 12 % so it reads on white)."""
    # joined by spaces: the line may break between two swatches, never inside one
    items = " ".join(
        f"<span style='background:{CLASS_COLORS[c.name]}38;border-left:3px solid "
        f"{CLASS_COLORS[c.name]};padding:0 5px;margin-left:2px;white-space:nowrap'>"
        f"{c.label}</span>" for c in CLEARANCE_CLASSES)
    return (f"<div style='font-size:0.8rem;font-weight:400;margin-top:4px'><span "
            f"style='white-space:nowrap'>Clearance classes (the bands; they overlap):</span> "
            f"{items}</div>")


def _without_mathjax(template):
    """The template with its ``js_area`` root (an empty Panel HTML pane that Panel never
    writes to) replaced by a Spacer.

    Panel ships BokehJS's MathJax bundle (1.8 MB, ~0.15 s of the browser's main thread on the
    first page) whenever the page holds a Panel HTML model, whatever its text; with this and
    Div texts everywhere else, the page holds none. ``js_area`` is a private detail of Panel's
    templates: if a Panel release renames it, this does nothing, and the browser test that
    checks the page loads no MathJax bundle fails."""
    items = getattr(template, "_render_items", {})
    if "js_area" in items:
        template._js_area = pn.Spacer(width=0, height=0, margin=0)
        items["js_area"] = (template._js_area, [])
    return template


def _alert(kind: str):
    """A Bootstrap-coloured message box whose text is set later (``pane.object.text``)."""
    style = {**_ALERT[kind], "border": "1px solid", "border-radius": "6px", "padding": "8px 12px",
             "font-size": "14px"}
    return pn.pane.Bokeh(Div(text="", styles=style, sizing_mode="stretch_width", visible=False),
                         margin=(5, 10))


def _fmt(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    if float(v).is_integer() and abs(v) >= 10:
        return f"{int(v)}"
    return f"{v:.4g}"


def _json_float(v: float):
    return v if math.isfinite(v) else None


class BearingApp(pn.viewable.Viewer):
    """Radial clearance, vibration and recurrence analysis of a 6309 ball bearing."""

    state = param.ClassSelector(class_=AppState, doc="The app's controls and results")

    #: Delay of the second message of an update (details after the trace and the RP), in ms.
    #: Measured (benchmarks/app_latency.py, medians of 10 moves): 150 → trace + RP repainted
    #: at 220–250 ms and the details at 390–400 ms; 100 → 220–235 and 325–340; 50 → 240–250
    #: (maxima over 300) and 285–305.
    DETAIL_DELAY_MS = 100

    def __init__(self, state: AppState | None = None, *, sync_url: bool = True, **params):
        start_sweep = state is None
        if state is None:
            state = AppState(auto_sweep=False)
        super().__init__(state=state, **params)
        self._doc = pn.state.curdoc
        state.dispatch = self._dispatch
        state.batch = self._hold
        self.trace, self.rp = TraceFigure(), RecurrenceFigure()
        self.phase = PhaseFigure()
        self._tab_figs: dict = {}      # the other tabs' figures, built when first shown
        self._sync_url = sync_url
        self._grid: SweepGrid | None = None
        self._grid_panes: list = []
        self._deferred: list = []
        self._deferred_lock = threading.Lock()
        self._bokeh_panes: list = []
        # Texts that change on every update are Bokeh Divs: a Div re-lays out only itself,
        # while an HTML pane update re-sends its stylesheets and re-lays out the whole page.
        # Fixed heights spare the browser a measurement of their content on every change.
        # two lines: one on a wide screen, the whole caption wraps to two below ~1400 px
        self.trace_caption = Div(text="", styles=_NOTE, sizing_mode="stretch_width", height=36)
        self.rp_caption = Div(text="", styles=_NOTE, width=470, height=36)
        # the table is ~720 px wide: on a narrow window it scrolls inside its Div, not the page
        self.rqa_table = Div(text=self._rqa_html(None), sizing_mode="stretch_width", height=58,
                             styles={"overflow-x": "auto"})
        state.param.watch(self._on_results, ["trajectory", "rp", "point", "marker_ric"])
        state.param.watch(self._on_view, ["units", "show_y"])
        state.param.watch(self._on_sweep_result, ["sweep_result"])
        self._grid_holder = pn.Column(sizing_mode="stretch_width")
        state.param.watch(self._rebuild_grid, ["measures", "overlay", "variable_law"])
        self._template = self._build()
        self._rebuild_grid()
        self._show_results(details_now=True)
        if start_sweep:
            if self._doc is not None and self._doc.session_context is not None:
                # served: start the sweep once the page is up, so its threads don't compete
                # with the first render for the two cores; stop it when the page is closed
                pn.state.onload(state.start_sweep)
                self._doc.on_session_destroyed(lambda session_context: state.close())
            else:
                state.start_sweep()

    # --- plumbing ---------------------------------------------------------------------------
    def _dispatch(self, fn):
        """Run ``fn`` on the session's event loop (results of the sweep thread come here)."""
        doc = self._doc
        if doc is not None and doc.session_context is not None:
            doc.add_next_tick_callback(fn)
        else:
            fn()

    def _hold(self):
        """Collect the changes of one update into one message to the browser."""
        if self._doc is None:
            return contextlib.nullcontext()
        return pn.io.hold(self._doc)

    @contextlib.contextmanager
    def _update(self):
        """One update of the page: its changes go out in one message (:meth:`_hold`) and, in
        Jupyter, are pushed when it ends (:meth:`_push`)."""
        with self._hold():
            yield
        self._push()

    def _pane(self, fig, **kw):
        pane = pn.pane.Bokeh(fig, **kw)
        self._bokeh_panes.append(pane)
        return pane

    def _push(self):
        """In Jupyter, in-place changes to Bokeh models must be pushed explicitly."""
        doc = self._doc
        if doc is None or doc.session_context is None:
            for pane in self._bokeh_panes:
                if pane._models:
                    pn.io.push_notebook(pane)

    # --- results → figures ------------------------------------------------------------------
    def _on_results(self, *events):
        self._show_results()

    def _on_view(self, *events):
        s = self.state
        with self._update():
            self.trace.update(s.trajectory, s.units, s.show_y)

    def _show_results(self, details_now: bool = False):
        """Publish a new point in two messages. The first carries the acceleration trace and the
        recurrence plot alone, so the browser repaints the two main views at once; everything
        else (the tab figures, captions, RQA table, notes, sweep markers) follows 0.1 s later
        in a second message (:meth:`_later`, :attr:`DETAIL_DELAY_MS`). In one message they
        would delay the first repaint by ~0.1 s: each text is laid out and the phase portrait
        is drawn before the browser paints."""
        s = self.state
        with self._update():
            self.trace.update(s.trajectory, s.units, s.show_y)
            self.rp.update(s.rp)
            if details_now:      # the first page: everything in the initial document
                self._show_details()
        if not details_now:
            self._later(self._show_details)

    def _show_details(self):
        s = self.state
        tr, rp, point = s.trajectory, s.rp, s.point
        self.phase.update(tr)
        for name in self._tab_figs:
            self._update_tab(name)
        self.trace_caption.text = self._trace_text(tr)
        self.rp_caption.text = self._rp_text(rp, point)
        self.rqa_table.text = self._rqa_html(point)
        if self._grid is not None:
            self._grid.set_marker(s.marker_ric)

    # --- the tabs beside the RP -------------------------------------------------------------
    _TAB_FIGURES = {"orbit": ("Shaft orbit", OrbitFigure), "spectrum": ("Spectrum", SpectrumFigure),
                    "damping": ("Damping law", DampingFigure)}

    def _tab_figure(self, name):
        """The figure of a tab, built (and filled) on first use: a hidden tab's figure would
        cost every new session ~30 ms to build and every update its redraw."""
        fig = self._tab_figs.get(name)
        if fig is None:
            fig = self._tab_figs[name] = self._TAB_FIGURES[name][1]()
            self._update_tab(name)
        return fig

    orbit = property(lambda self: self._tab_figure("orbit"), doc="The shaft-orbit figure")
    spectrum = property(lambda self: self._tab_figure("spectrum"), doc="The spectrum figure")
    damping = property(lambda self: self._tab_figure("damping"), doc="The damping-law figure")

    def _update_tab(self, name):
        s = self.state
        fig, tr = self._tab_figs[name], s.trajectory
        ric = None if tr is None else tr.params.ric * s.bearing.x0_um
        if name == "orbit":
            fig.update(tr, ric if ric is not None else s.ric_um)
        elif name == "spectrum":
            fig.update(tr)
        else:
            try:
                laws = s.laws()
            except ValueError:
                laws = ()
            fig.update(laws, ric, None if tr is None else tr.params.c)

    def _tabs(self):
        names = list(self._TAB_FIGURES)
        holders = [pn.Column(sizing_mode="stretch_width") for _ in names]
        tabs = pn.Tabs(("Phase portrait", self._pane(self.phase.fig)),
                       *[(self._TAB_FIGURES[n][0], h) for n, h in zip(names, holders)],
                       dynamic=True, sizing_mode="stretch_width",
                       # CSS, not min_width: Panel would add a min_width to every enclosing
                       # layout (the row could not wrap, the page would scroll sideways)
                       styles={"min-width": "360px"})

        def show(event):
            if event.new >= 1 and not holders[event.new - 1].objects:
                holders[event.new - 1].objects = [
                    self._pane(self._tab_figure(names[event.new - 1]).fig)]

        tabs.param.watch(show, "active")
        self._tab_holders = holders
        return tabs

    def _later(self, fn):
        """Run ``fn`` in the next deferred update: served, all such calls are collected for
        0.1 s and sent in one message; in Jupyter or without a page, at once."""
        doc = self._doc
        if doc is None or doc.session_context is None:
            self._apply([fn])
            return
        with self._deferred_lock:
            first = not self._deferred
            if fn not in self._deferred:
                self._deferred.append(fn)
        if first:
            # watchers may run in Panel's thread pool (--num-threads): only add_next_tick_callback
            # is safe from any thread, so the timer is set from the event loop
            doc.add_next_tick_callback(
                lambda: doc.add_timeout_callback(self._flush_deferred, self.DETAIL_DELAY_MS))

    def _flush_deferred(self):
        with self._deferred_lock:
            fns, self._deferred = self._deferred, []
        self._apply(fns)

    def _apply(self, fns):
        """Run ``fns`` as one update of the page (one message; pushed in Jupyter)."""
        with self._update():
            for fn in fns:
                fn()

    def _on_sweep_result(self, event):
        if self._grid is None or event.new is None:
            self._rebuild_grid()
            return
        with self._update():
            self._grid.update(event.new)

    def _trace_text(self, tr) -> str:
        if tr is None or tr.n_valid == 0:
            return "no trajectory"
        s = self.state
        sc = scales(s.bearing)
        ric = tr.params.ric * s.bearing.x0_um
        ax = np.asarray(tr.ax)[: tr.n_valid]
        classes = ", ".join(classes_containing(ric)) or "outside C2–C4"
        return (f"RIC <b>{ric:g} µm</b> ({classes}) · c̃ = {tr.params.c:.3g} "
                f"({tr.params.c * sc.c0:.0f} N·s/m) · RMS <b>{np.sqrt(np.mean(ax ** 2)) * sc.a0:.3g}"
                f" m/s²</b> · peak {np.max(np.abs(ax)) * sc.a0:.3g} m/s² · no ball in contact "
                f"{tr.contact_loss_fraction:.0%} of the time · {tr.n_valid} samples at "
                f"{sampling_rate_hz(tr.config.dt, s.bearing) / 1e3:.1f} kHz ({tr.n_valid * tr.config.dt / sc.omega0 * 1e3:.1f} ms)")

    @staticmethod
    def _rp_text(rp, point) -> str:
        if rp is None or point is None:
            return "no recurrence plot"
        return (f"N = {rp.n}, ε = {rp.eps:.4g} (z-scored units), RR = {float(point['RR']):.3%}, "
                f"DET = {float(point['DET']):.4f}, LAM = {float(point['LAM']):.4f}"
                + ("" if rp.n <= 600 else f" · shown as {math.ceil(rp.n / 600)}×"
                   f"{math.ceil(rp.n / 600)}-pair blocks (shade = recurrent fraction)"))

    @staticmethod
    def _rqa_rows(point) -> list[tuple[str, str, str]]:
        return [(k, "—" if point is None else _fmt(float(point[k])), MEASURE_INFO[k])
                for k in MEASURES]

    @classmethod
    def _rqa_html(cls, point) -> str:
        """The 13 measures in one row (hover a name for its meaning)."""
        rows = cls._rqa_rows(point)
        head = "".join(f"<th title='{d}' style='padding:0 8px'>{k}</th>" for k, _, d in rows)
        vals = "".join(f"<td style='padding:0 8px;text-align:center'>{v}</td>" for _, v, _ in rows)
        return ("<table style='font-size:13px;border-collapse:collapse'>"
                f"<tr>{head}</tr><tr>{vals}</tr></table>")

    # --- controls ---------------------------------------------------------------------------
    def _note(self, fn, *deps):
        """A small text under a control, recomputed when its parameters change (a Bokeh Div,
        so an update does not re-lay out the page)."""
        def text():
            return fn(*(getattr(d.owner, d.name) for d in deps))

        div = Div(text=text(), styles=_NOTE, width=330, height=32)

        def update(*events):
            div.text = text()

        for d in deps:
            d.owner.param.watch(lambda *e: self._later(update), d.name)
        return self._pane(div, margin=(-8, 10, 4, 10))

    def _law_note(self, *_):
        try:
            law = self.state.point_law()
            c = law.c(self.state.ric_um)
            return (f"this point: {law.describe()} → c̃ = {c:.4g} "
                    f"({c * scales(self.state.bearing).c0:.0f} N·s/m)")
        except ValueError as exc:
            return f"<span style='color:#b00'>{exc}</span>"

    def _watch_text(self, pane, fn, *deps):
        """Keep a text pane (a Div; hidden while the text is empty) equal to ``fn(*values)``."""
        def update(*events):
            text = fn(*(getattr(d.owner, d.name) for d in deps))
            with self._update():
                pane.object.text = text or ""
                # the Div itself: a Bokeh pane's ``visible`` does not reach the browser, and
                # setting it copies the served model's stylesheet objects into the pane's
                # string list (Panel 1.9: a TypeError in the server log, later watchers skipped)
                pane.object.visible = bool(text)

        for d in deps:
            d.owner.param.watch(update, d.name)
        update()
        return pane

    def _controls(self):
        s = self.state
        x0 = s.bearing.x0_um
        sc = scales(s.bearing)
        W = pn.widgets
        ric = W.FloatSlider.from_param(s.param.ric_um)
        ric_note = self._note(lambda r: f"ric = RIC/x0 = {r / x0:.3f} · class "
                              f"{', '.join(classes_containing(r)) or '—'}", s.param.ric_um)
        damping = W.RadioButtonGroup.from_param(s.param.damping, color="primary",
                                                variant="outline")
        var_law = W.Select.from_param(s.param.variable_law)
        table = W.TextInput.from_param(s.param.table,
                                       visible=pn.bind(lambda v: v == "table", s.param.variable_law))
        c_const = W.FloatInput.from_param(s.param.c_constant, step=0.001)
        c_note = self._note(lambda c: f"constant law: c = c̃·m·ω0 = {c * sc.c0:.1f} N·s/m",
                            s.param.c_constant)
        law_note = self._note(self._law_note, s.param.damping, s.param.variable_law,
                              s.param.ric_um, s.param.c_constant, s.param.table)

        tau = W.IntSlider.from_param(s.param.tau)
        tau_note = self._note(lambda t, dt: f"delay = τ·Δτ = {t * dt:.3g} time units = "
                              f"{t * dt / sc.omega0 * 1e3:.3g} ms", s.param.tau, s.param.dt)
        m = W.IntSlider.from_param(s.param.m)
        rr = W.FloatSlider.from_param(s.param.rr, format="0.000")
        presets = pn.Row(
            W.Button(label="Default point", on_click=lambda e: s.apply_preset("default")),
            W.Button(label="Paper settings", on_click=lambda e: s.apply_preset("paper"),
                     description="Δτ = 0.01, τ = 5, m = 5, RR = 5 %, N = 1500"))
        # A warning that must show even while its section is closed: outside the cards.
        speed_warn = self.speed_warning = self._watch_text(
            _alert("warning"),
            lambda v: (f"{v:.0f} rpm exceeds the 6309's limiting speed of "
                       f"{s.bearing.limiting_speed_rpm:.0f} rpm (SKF catalogue)."
                       if v > s.bearing.limiting_speed_rpm else ""), s.param.speed_rpm)
        return pn.Column(
            _heading("Clearance and damping"),
            ric, ric_note, damping, var_law, table, c_const, c_note, law_note,
            _heading("Recurrence analysis", margin=(10, 10, 0, 10)),
            tau, tau_note, m, rr, presets,
            _heading("Advanced", margin=(10, 10, 0, 10)), speed_warn, self._advanced(),
            sizing_mode="stretch_width")

    def _advanced(self):
        """The advanced controls in three collapsed cards, each section built when it is first
        opened: closed, they would still be ~30 of the page's ~200 Bokeh models, built on the
        server and laid out in the browser for every new session. Cards with Div headers
        rather than an Accordion: its titles are Panel HTML models, and any of those makes
        Panel ship the 1.8 MB MathJax bundle (see :func:`_without_mathjax`)."""
        sections = [("Operating conditions", self._operating_controls),
                    ("Sampling and RQA details", self._sampling_controls),
                    ("Display", self._display_controls)]
        holders = [pn.Column(sizing_mode="stretch_width") for _ in sections]
        self._advanced_sections = holders
        cards = []
        for (title, build), holder in zip(sections, holders):
            label = Div(text=f"▸ {title}", styles={"font-size": "1rem"})
            card = pn.Card(holder, header=pn.pane.Bokeh(label, margin=(2, 5)), collapsed=True,
                           sizing_mode="stretch_width", margin=(3, 10))

            def fill(event, holder=holder, build=build, label=label, title=title):
                with self._update():   # may run on Panel's thread pool: held, it is safe
                    label.text = f"{'▸' if event.new else '▾'} {title}"
                if not event.new and not holder.objects:
                    holder.objects = build()

            card.param.watch(fill, "collapsed")
            cards.append(card)
        self._advanced_cards = cards
        return pn.Column(*cards, sizing_mode="stretch_width")

    def _operating_controls(self) -> list:
        s = self.state
        x0 = s.bearing.x0_um
        sc = scales(s.bearing)
        W = pn.widgets
        return [
            W.FloatSlider.from_param(s.param.speed_rpm, format="0"),
            self._note(lambda v: f"ω̃ = Ω/ω0 = {rpm_to_omega(v, s.bearing):.4f}"
                       f" · shaft {v / 60:.1f} Hz", s.param.speed_rpm),
            W.FloatSlider.from_param(s.param.load_n, format="0.0"),
            self._note(lambda v: f"fx = W_x/F0 = {v / sc.f0:.4f} "
                       f"(rotor weight ≈ {s.bearing.mass_kg * 9.81:.0f} N)", s.param.load_n),
            W.FloatInput.from_param(s.param.load_y_n),
            W.FloatSlider.from_param(s.param.ecc_um),
            self._note(lambda v: f"ecc = e/x0 = {v / x0:.3f}", s.param.ecc_um),
            _text("<b>Waviness</b> (amplitude µm, order)", height=20),
            pn.Row(W.FloatInput.from_param(s.param.a_in_um, step=0.05),
                   W.IntInput.from_param(s.param.n_in)),
            pn.Row(W.FloatInput.from_param(s.param.a_out_um, step=0.05),
                   W.IntInput.from_param(s.param.n_out)),
        ]

    def _sampling_controls(self) -> list:
        s = self.state
        sc = scales(s.bearing)
        W = pn.widgets
        return [
            W.FloatInput.from_param(s.param.dt, step=0.005),
            self._note(lambda d, n: f"sampling {sampling_rate_hz(d, s.bearing) / 1e3:.1f} kHz · "
                       f"RQA window {n * d / sc.omega0 * 1e3:.1f} ms", s.param.dt, s.param.n_rp),
            W.IntInput.from_param(s.param.n_rp, step=100),
            W.FloatInput.from_param(s.param.t_transient, step=100),
            self._note(lambda t: f"= {t / sc.omega0 * 1e3:.0f} ms integrated and discarded",
                       s.param.t_transient),
            W.Select.from_param(s.param.metric),
            W.IntInput.from_param(s.param.theiler),
            W.Select.from_param(s.param.convention),
        ]

    def _display_controls(self) -> list:
        s = self.state
        return [pn.widgets.RadioButtonGroup.from_param(s.param.units, variant="outline"),
                pn.widgets.Checkbox.from_param(s.param.show_y)]

    # --- the sweep grid ----------------------------------------------------------------------
    def _rebuild_grid(self, *events):
        """(Re)create the sweep figures: on a new choice of measures, layout or variable law,
        and when the first sweep result arrives (until then a note stands in their place)."""
        s = self.state
        self._bokeh_panes = [p for p in self._bokeh_panes if p not in self._grid_panes]
        self._grid_panes = []
        if s.sweep_result is None:
            self._grid = None
            self._grid_holder.objects = [_text("The curves appear when the sweep has finished.",
                                               height=20, styles=_NOTE)]
            return
        try:
            const, var = s.laws()
            laws = (const.name, var.name)
        except ValueError:
            laws = tuple(s.sweep_result.laws)
        self._grid = SweepGrid(s.measures, laws, mode=s.overlay, ric=s.marker_ric,
                               result=s.sweep_result, descriptions=MEASURE_INFO)
        grid = self._grid.panel()
        self._grid_panes = [o for o in getattr(grid, "objects", []) if isinstance(o, pn.pane.Bokeh)]
        self._bokeh_panes.extend(self._grid_panes)
        self._grid_holder.objects = [grid]

    def _sweep_status(self, running, progress, result, error):
        if error:
            return f"<span style='color:#b00'>Sweep failed: {error}</span>"
        if running:
            return f"computing the sweep… {progress:.0%}"
        if result is None:
            return "no sweep yet"
        ok = int(np.sum(result.columns["success"]))
        return (f"{len(result)} points ({ok} succeeded), laws: {', '.join(result.laws)}; "
                f"the dashed line marks the current RIC")

    # --- downloads --------------------------------------------------------------------------
    def _trace_csv(self):
        import pandas as pd  # only here: importing it costs the server's start 0.2 s

        tr = self.state.trajectory
        buf = io.StringIO()
        buf.write(f"# bearing_app {__version__} trace; settings: "
                  f"{json.dumps(self.state.settings_dict())}\n")
        if tr is not None:
            pd.DataFrame(tr.table()).to_csv(buf, index=False, float_format="%.10g")
        buf.seek(0)
        return buf

    def _rqa_json(self):
        p, rp = self.state.point, self.state.rp
        data = {"version": __version__, "settings": self.state.settings_dict(),
                "rqa": None if p is None else {k: _json_float(float(p[k])) for k in MEASURES},
                "eps": None if rp is None else _json_float(float(rp.eps)),
                "error": self.state.error or None}
        return io.StringIO(json.dumps(data, indent=1))

    def _sweep_csv(self):
        res = self.state.sweep_result
        return io.StringIO(res.to_csv() if res is not None else "# no sweep yet\n")

    def _sweep_json(self):
        res = self.state.sweep_result
        return io.StringIO(res.to_json() if res is not None else "{}")

    # --- layout ------------------------------------------------------------------------------
    def _build(self):
        s = self.state
        error = self.error_box = self._watch_text(_alert("danger"), lambda e: e, s.param.error)
        progress = pn.indicators.Progress(
            value=pn.bind(lambda p: int(round(100 * p)), s.param.sweep_progress),
            active=s.param.sweep_running, max=100, height=14, bar_color="primary",
            visible=s.param.sweep_running)
        sweep_status = self._watch_text(
            _text("", height=20, styles=_NOTE), self._sweep_status, s.param.sweep_running,
            s.param.sweep_progress, s.param.sweep_result, s.param.sweep_error)
        downloads = pn.Row(
            pn.widgets.FileDownload(callback=self._trace_csv, filename="bearing_trace.csv",
                                    label="Trace (CSV)", color="light"),
            pn.widgets.FileDownload(callback=self._rqa_json, filename="bearing_rqa.json",
                                    label="RQA (JSON)", color="light"),
            pn.widgets.FileDownload(callback=self._sweep_csv, filename="bearing_sweep.csv",
                                    label="Sweep (CSV)", color="light"),
            pn.widgets.FileDownload(callback=self._sweep_json, filename="bearing_sweep.json",
                                    label="Sweep (JSON)", color="light"),
            _text("Plots: PNG via each plot's save tool. The page URL holds every setting: "
                  "copy it to share this view.", height=40, styles=_NOTE, min_width=260))
        tabs = self._tabs()
        main = [
            error,
            pn.Column(self._pane(self.trace_caption, margin=(0, 10)), self._pane(self.trace.fig)),
            # wraps: below ~870 px of main area (windows under ~1270 px: a projector, a laptop)
            # the tabs go under the recurrence plot instead of being squeezed beside it
            pn.Row(pn.Column(self._pane(self.rp_caption, margin=(0, 10)),
                             self._pane(self.rp.fig, sizing_mode="fixed"),
                             width=500, height=520, sizing_mode="fixed"),
                   tabs, styles={"flex-wrap": "wrap"}, sizing_mode="stretch_width"),
            # Each item of the main area is laid out on its own, and a text that changes
            # re-lays out its item: the RQA values therefore live apart from the nine sweep
            # figures, which would otherwise be laid out and repainted on every slider move.
            pn.Column(_heading("RQA of this point (hover a name for its meaning)", 4),
                      self._pane(self.rqa_table, margin=(0, 10))),
            pn.Column(
                _heading("Quantifiers vs clearance — sweep 1–50 µm, constant vs variable "
                         f"damping{_band_key()}", 4),
                # toggle buttons: every measure visible at once, and ~0.07 s less to draw
                # than a MultiChoice (Choices.js) on the first page
                # on a narrow window the 13 buttons wrap to more lines (each keeps its width)
                pn.Row(pn.widgets.CheckButtonGroup.from_param(
                           s.param.measures, color="primary", variant="outline",
                           stylesheets=[".bk-btn-group { flex-wrap: wrap; } "
                                        ".bk-btn-group > .bk-btn { flex-grow: 0; }"]),
                       pn.widgets.RadioButtonGroup.from_param(s.param.overlay,
                                                              variant="outline", width=260,
                                                              height=36, sizing_mode="fixed"),
                       styles={"flex-wrap": "wrap"}),
                progress, sweep_status, self._grid_holder),
            downloads,
        ]
        # Bootstrap: the one built-in template that loads nothing from the internet (Fast and
        # Vanilla fetch Google fonts), so the app works in a classroom without a connection.
        template = _without_mathjax(pn.template.BootstrapTemplate(
            title="Bearing clearance → vibration → recurrence", sidebar=[self._controls()],
            main=main, header_background=_ACCENT, sidebar_width=370,
            busy_indicator=None))  # its toggling re-laid out the page on every update
        if self._sync_url and pn.state.location is not None:
            pn.state.location.sync(s, {n: n for n in s.control_names()})
        return template

    def __panel__(self):
        return self._template
