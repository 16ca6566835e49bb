"""The "Diagnose a signal" section: a collapsed Card over :class:`.diagnose_state.DiagnoseState`
(docs/diagnose.md).

Closed, the Card holds nothing but its title: its widgets and figures are built the first
time it is opened, and nothing in it follows the RIC slider, so the slider path sends nothing
for it. Open, it shows the record and its recurrence plot, the posterior over RIC with the
class bands, the class probabilities, the chosen measure's reference curve with the record's
windows as points, and the trend of a long record; the fields of the bearing and the model
grid; a "Mystery bearing" button whose answer stays hidden until "Reveal"; and the report zip.
"""

from __future__ import annotations

import html
import io

import numpy as np
import panel as pn
import param
from bokeh.models import BoxAnnotation, ColumnDataSource, Span, Whisker

from ..study.palette import CLASS_COLORS
from ._bokeh import lean, new_figure
from ._page import NOTE, Page, alert, text
from .diagnose_state import MAX_UPLOAD_BYTES, DiagnoseState
from .diagnose_upload import SizedFileInput
from .input_widgets import number
from .rp_figure import RecurrenceFigure

__all__ = ["DiagnoseView"]

_BLUE, _RED = "#1f4e9c", "#c0392b"
#: Points of the record's plot (min/max per bin beyond that).
_MAX_POINTS = 4000


def _envelope(x: np.ndarray, fs: float) -> dict:
    """The record as ≤ _MAX_POINTS points: min and max of each bin, in time order."""
    n = x.size
    if n <= _MAX_POINTS:
        return {"t": np.arange(n) / fs, "y": x}
    bins = _MAX_POINTS // 2
    edges = np.linspace(0, n, bins + 1).astype(int)
    lo = np.minimum.reduceat(x, edges[:-1])
    hi = np.maximum.reduceat(x, edges[:-1])
    t = np.repeat(edges[:-1] / fs, 2)
    return {"t": t, "y": np.column_stack([lo, hi]).ravel()}


class DiagnoseView(pn.viewable.Viewer):
    """The section; :attr:`card` is what the page holds."""

    state = param.ClassSelector(class_=DiagnoseState)

    def __init__(self, page: Page, state: DiagnoseState | None = None, **params):
        state = state or DiagnoseState()
        super().__init__(state=state, **params)
        self._page = page
        state.dispatch = page.dispatch
        self.built = self._requested = False
        self.card = pn.Card(title="Diagnose a signal — which clearance made this vibration?",
                            collapsed=True, sizing_mode="stretch_width", margin=(10, 10),
                            styles={"min-width": "0"})
        self.card.param.watch(self._on_open, ["collapsed"])

    def __panel__(self):
        return self.card

    def _on_open(self, event):
        if not event.new and not self._requested:
            self._requested = True
            self._page.run(self.build)          # new models: on the session's loop

    # --- building ----------------------------------------------------------------------------
    def build(self):
        """The widgets and figures (once, when the Card first opens)."""
        self.built = True
        s = self.state
        # its size checked in the page: FileInput would send any (diagnose_upload.py)
        self.upload = SizedFileInput(max_bytes=MAX_UPLOAD_BYTES, sizing_mode="stretch_width")
        self.upload.param.watch(self._on_upload, ["pick"])
        # typed numbers through the app's checks: one out of range is said, not clamped
        fields = [number(s, "fs_khz", step=0.1), number(s, "speed_rpm", step=10),
                  number(s, "load_n", step=1),
                  pn.widgets.Select.from_param(s.param.units),
                  pn.widgets.Select.from_param(s.param.law)]
        setup = [pn.widgets.Select.from_param(s.param.bearing),
                 number(s, "z"),
                 *(number(s, n)
                   for n in ("ball_diameter_mm", "pitch_diameter_mm", "k_b", "mass_kg",
                             "rate_khz", "window_ms"))]
        self.sampling_note = self._page.note(lambda *v: s.sampling_text(), *(
            getattr(s.param, n) for n in ("rate_khz", "window_ms", "bearing", "k_b", "mass_kg")))
        self.diagnose_btn = pn.widgets.Button(label="Diagnose", color="primary")
        self.diagnose_btn.on_click(lambda e: s.run())
        self.mystery_btn = pn.widgets.Button(label="Mystery bearing", color="default")
        self.mystery_btn.on_click(self._on_mystery)
        self.reveal_btn = pn.widgets.Button(label="Reveal", color="warning", visible=False)
        self.reveal_btn.on_click(lambda e: s.reveal())
        self.download = pn.widgets.FileDownload(callback=self._report, filename="diagnosis.zip",
                                                label="Report (zip)", disabled=True)
        # stretching up to 300 px: a fixed width would add 300 px to the section's minimum
        # width, which Panel sums over the wrapping row (wider than the card at 1024 px)
        self.progress = pn.indicators.Progress(value=0, max=100, active=False, max_width=300,
                                               sizing_mode="stretch_width",
                                               visible=False)
        self.message_box = self._page.watch_text(alert("danger"), lambda m: m, s.param.message)
        self.input_box = self._page.watch_text(
            alert("danger"), lambda m: "<br>".join(html.escape(x) for x in m.splitlines()),
            s.param.input_error)
        self.status = self._page.watch_text(text("", styles=NOTE), lambda t: t, s.param.status)
        self.answer = self._page.watch_text(alert("warning"), lambda a: a, s.param.answer)
        self.summary = text("", styles={"font-size": "13px"})
        self.classes = text("", styles={"font-size": "13px"})
        self._figures()
        pane = self._page.pane
        sig, rpf, post, curve, trend = (pane(f) for f in (
            self.signal_fig, self.rp.fig, self.post_fig, self.curve_fig, self.trend_fig))
        self.trend_pane = trend
        side = pn.Column(
            text(f"A vertical acceleration record: .csv (one column, or named columns; a time "
                 f"column gives fs), .npy or .wav, at most {MAX_UPLOAD_BYTES / 1e6:.0f} MB.",
                 styles=NOTE), self.upload, *fields, self.input_box,
            pn.Card(*setup, self.sampling_note, title="Bearing and model grid", collapsed=True,
                    sizing_mode="stretch_width"),
            pn.Row(self.diagnose_btn, self.mystery_btn,
                   number(s, "seed", width=90)),
            self.reveal_btn, self.answer, self.download, width=360)
        flex = {"min-width": "400px", "flex": "1 1 480px"}
        for p in (sig, post, curve, trend):
            p.styles = flex
        wrap = {"flex-wrap": "wrap"}
        main = pn.Column(self.message_box, self.status, self.progress, self.summary,
                         pn.Row(sig, rpf, styles=wrap, sizing_mode="stretch_width"),
                         pn.Row(post, styles=wrap, sizing_mode="stretch_width"), self.classes,
                         pn.widgets.Select.from_param(s.param.measure, width=160),
                         pn.Row(curve, trend, styles=wrap, sizing_mode="stretch_width"),
                         sizing_mode="stretch_width",
                         styles={"flex": "1 1 480px", "min-width": "0"})
        # min-width 0 on the wrapping row and its card: Panel gives a row the sum of its
        # children's minimum widths (650 px here), wider than the card at 1024 px
        self.card.objects = [pn.Row(side, main, styles={**wrap, "min-width": "0"},
                                    sizing_mode="stretch_width")]
        # a widget's watchers may run in Panel's thread pool: Bokeh models change on the
        # session's loop only (Page.run)
        run = self._page.run
        s.param.watch(lambda *e: run(self._show_signal), ["signal"])
        s.param.watch(lambda *e: run(self._show_diagnosis), ["diagnosis"])
        s.param.watch(lambda *e: run(self._show_curve), ["measure"])
        s.param.watch(lambda *e: run(self._show_rp), ["rp"])
        s.param.watch(lambda *e: run(self._show_progress), ["busy", "progress"])
        s.param.watch(lambda *e: run(self._show_mystery), ["mystery", "answer"])
        self._show_signal()
        self._show_diagnosis()

    def _figures(self):
        kw = {"height": 260}
        self.signal_src = ColumnDataSource({"t": [], "y": []})
        self.signal_fig = new_figure(title="The record", x_axis_label="time [s]",
                                     y_axis_label="acceleration", **kw)
        self.signal_fig.line("t", "y", source=self.signal_src, color=_BLUE, line_width=1)
        self.rp = RecurrenceFigure(size=260, max_px=300)
        self.rp.fig.title.text = "Recurrence plot of its first window"
        self.post_src = ColumnDataSource({"r": [], "p": []})
        self.post_fig = new_figure(title="Posterior over RIC", x_axis_label="RIC [µm]",
                                   y_axis_label="probability per grid clearance", **kw)
        self.class_boxes = [BoxAnnotation(left=0, right=0, fill_alpha=0.10, fill_color=c,
                                          level="underlay") for c in CLASS_COLORS.values()]
        self.interval_box = BoxAnnotation(left=0, right=0, fill_alpha=0.18, fill_color=_BLUE)
        self.map_span = Span(location=0, dimension="height", line_color=_RED, line_width=2,
                             visible=False)
        for f in (self.post_fig,):
            for b in (*self.class_boxes, self.interval_box):
                f.add_layout(b)
            f.add_layout(self.map_span)
        self.post_fig.vbar(x="r", top="p", width=0.4, source=self.post_src, color=_BLUE)
        self.curve_src = ColumnDataSource({"r": [], "m": [], "lo": [], "hi": []})
        self.win_src = ColumnDataSource({"r": [], "y": []})
        self.curve_fig = new_figure(title="Reference curve and the record's windows",
                                    x_axis_label="RIC [µm]", **kw)
        self.curve_fig.varea(x="r", y1="lo", y2="hi", source=self.curve_src, fill_alpha=0.2,
                             color=_BLUE)
        self.curve_fig.line("r", "m", source=self.curve_src, color=_BLUE, line_width=2)
        self.curve_fig.scatter("r", "y", source=self.win_src, color=_RED, size=7)
        self.trend_src = ColumnDataSource({"t": [], "m": [], "lo": [], "hi": []})
        self.trend_fig = new_figure(title="Trend: each block of windows", x_axis_label="time [s]",
                                    y_axis_label="RIC [µm]", visible=False, **kw)
        self.trend_fig.add_layout(Whisker(base="t", lower="lo", upper="hi",
                                          source=self.trend_src))
        self.trend_fig.scatter("t", "m", source=self.trend_src, color=_BLUE, size=8)
        for f in (self.signal_fig, self.post_fig, self.curve_fig, self.trend_fig):
            lean(f)

    # --- events ------------------------------------------------------------------------------
    def _on_upload(self, event):
        if not event.new:
            return
        taken = self.state.load_pick(event.new)
        # the page's copy of a file read can be 130 MB of base64, per session: let it go
        self._page.dispatch(lambda: setattr(self.upload, "pick", {}))
        if taken:
            self.state.run()

    def _on_mystery(self, event):
        if self.state.load_mystery():
            self.state.run()

    def _report(self):
        try:
            return io.BytesIO(self.state.report_bytes())
        except ValueError as exc:
            self.state.message = f"no report: {exc}"
            return io.BytesIO(b"")

    # --- views -------------------------------------------------------------------------------
    def _show_progress(self):
        s = self.state
        with self._page.update():
            self.progress.visible = s.busy
            self.progress.active = s.busy and s.progress < 0
            self.progress.value = max(s.progress, 0) if s.progress >= 0 else 0
            self.diagnose_btn.disabled = self.mystery_btn.disabled = s.busy

    def _show_mystery(self):
        s = self.state
        self.reveal_btn.visible = s.mystery and not s.answer

    def _show_signal(self):
        s = self.state
        with self._page.update():
            if s.signal is None:
                self.signal_src.data = {"t": [], "y": []}
                return
            self.signal_src.data = _envelope(np.asarray(s.signal, dtype=float), s.signal_fs_hz)
            self.signal_fig.title.text = (f"The record: {s.source}, {s.signal.size} samples at "
                                          f"{s.signal_fs_hz / 1e3:g} kHz")
            self.signal_fig.yaxis.axis_label = f"acceleration [{s.units}]"

    def _show_rp(self):
        with self._page.update():
            self.rp.update(self.state.rp)

    def _show_diagnosis(self):
        d = self.state.diagnosis
        with self._page.update():
            self.download.disabled = d is None
            if d is None:
                self.post_src.data = {"r": [], "p": []}
                self.summary.object.text = self.classes.object.text = ""
                self.map_span.visible = False
                self.trend_fig.visible = False
                self._show_curve()
                return
            self.download.filename = self.state.report_name()
            self.summary.object.text = d.summary()
            self.post_src.data = {"r": d.grid_um, "p": d.posterior}
            for box, c in zip(self.class_boxes, d.classes):
                box.left, box.right = c.lo_um, c.hi_um
            self.map_span.visible = d.in_range
            self.map_span.location = d.map_um
            lo, hi = d.interval_um if d.in_range else (0, 0)
            self.interval_box.left, self.interval_box.right = lo, hi
            self.classes.object.text = _class_table(d)
            self._show_curve()
            tr = d.trend
            self.trend_fig.visible = bool(tr)
            self.trend_src.data = {
                "t": [0.5 * (b["t_start_s"] + b["t_end_s"]) for b in tr],
                "m": [b["map_um"] for b in tr], "lo": [b["interval_um"][0] for b in tr],
                "hi": [b["interval_um"][1] for b in tr]}

    def _show_curve(self):
        d, name = self.state.diagnosis, self.state.measure
        with self._page.update():
            if d is None or name not in d.reference:
                self.curve_src.data = {"r": [], "m": [], "lo": [], "hi": []}
                self.win_src.data = {"r": [], "y": []}
                return
            mean, sd = d.reference[name]
            self.curve_src.data = {"r": d.grid_um, "m": mean, "lo": mean - sd, "hi": mean + sd}
            y = np.asarray(d.windows[name], dtype=float)
            self.win_src.data = {"r": np.full(y.size, d.map_um), "y": y}
            self.curve_fig.yaxis.axis_label = name
            self.curve_fig.title.text = (f"{name}: the reference (mean ± sd of its windows) and "
                                         "the record's windows at the MAP")


def _class_table(d) -> str:
    if not d.in_range:
        return ("<b>No class:</b> the record resembles no simulated clearance "
                f"(closest {d.map_um:g} µm, fit p = {d.fit_p:.2g}).")
    rows = []
    for c in d.classes:
        p = d.class_probability[c.name]
        bar = (f"<div style='display:inline-block;width:{int(60 * p)}px;height:10px;"
               f"background:{CLASS_COLORS.get(c.name, '#888')}'></div>")
        rows.append(f"<tr style='white-space:nowrap'><td><b>{c.name}</b></td>"
                    f"<td>{c.lo_um:g}–{c.hi_um:g} µm</td>"
                    f"<td style='text-align:right'>{100 * p:.0f} %</td><td>{bar}</td></tr>")
    return ("<div class='diagnose-classes'><b>Class probabilities</b> (posterior mass of each "
            "range; the classes overlap)<table>" + "".join(rows) + "</table></div>")
