"""Compare mode: two operating points side by side (A and B, by default the paper's 15 and
42 µm), each with its own RIC and damping law and every other setting the app's.

Both sides draw on the same axes and colour scale: their trace figures share one pair of
ranges, so do their phase portraits and their recurrence plots (a zoom in one zooms the other);
the recurrence plots' shades are the same map of recurrent fraction to colour, shown once in a
colour bar whose mapper both sides reference. The RQA table has A, B and B − A.

Served, the section is built hidden once the server has been still for a moment (no new
point, no sweep running; :attr:`CompareView.IDLE_S`), with both sides computed and their data
in one message, so the switch only shows it: building it (~100 models, six figures for the
browser to lay out) would be most of the switch's time. Hidden by its style (no height, not
visible), it is laid out and drawn once, ahead; switched on before that, it is built then, the
same way. Its sides follow the inputs only while it is on: off, it costs the slider nothing
(nothing of it is sent on a move, and it is an item of the page of its own, which a move does
not lay out again). A side whose inputs did not change keeps its results (nothing is sent for
it); when both changed they are computed at once in two threads (the kernels release the GIL),
and published, with the switch's showing, in one message.
"""

from __future__ import annotations

import math
import threading
import time
import traceback
from concurrent.futures import ThreadPoolExecutor

import panel as pn
from bokeh.models import ColorBar, Div, LinearColorMapper

from . import captions as cap
from ._page import NOTE, Page, heading
from .figures import PhaseFigure, TraceFigure
from .input_widgets import slider_with_input
from .rp_figure import _RP_PALETTE, RecurrenceFigure
from .teach_state import TeachState, compute_side, differences, settings_of, side_inputs

__all__ = ["CompareView", "compare_table_html"]

W = pn.widgets

# "" removes a property the browser has from before (BokehJS sets styles, never clears them)
_SHOWN = {"min-width": "0", "height": "", "overflow": "", "visibility": ""}
_HIDDEN = {**_SHOWN, "height": "0px", "overflow": "hidden", "visibility": "hidden"}


def compare_table_html(a, b) -> str:
    """The 13 measures of A and B and their difference B − A, one row each."""
    rows_a, rows_b = cap.rqa_rows(a), cap.rqa_rows(b)

    def diff(k):
        if a is None or b is None:
            return "—"
        d = float(b[k]) - float(a[k])
        return "—" if not math.isfinite(d) else ("0" if d == 0 else f"{d:+.3g}")

    head = "".join(f"<th style='padding:0 6px' title='{d}'>{k}</th>" for k, _, d in rows_a)
    cell = "<td style='padding:0 6px;text-align:center'>{}</td>"
    row = "<tr><th style='padding:0 6px;text-align:left'>{}</th>{}</tr>"
    return ("<table class='compare-rqa' style='font-size:13px;border-collapse:collapse'>"
            f"<tr><th></th>{head}</tr>"
            + row.format("A", "".join(cell.format(v) for _, v, _ in rows_a))
            + row.format("B", "".join(cell.format(v) for _, v, _ in rows_b))
            + row.format("B − A", "".join(cell.format(diff(k)) for k, _, _ in rows_a))
            + "</table>")


class _Side:
    """One side's figures and caption."""

    def __init__(self, name: str, rp_size: int):
        self.name = name
        self.trace = TraceFigure(height=220)
        self.rp = RecurrenceFigure(size=rp_size)
        self.phase = PhaseFigure(height=320)
        self.caption = Div(text="", styles=NOTE, sizing_mode="stretch_width", height=52)
        for fig, what in ((self.trace.fig, "trace"), (self.rp.fig, "rp"),
                          (self.phase.fig, "phase")):
            fig.name = f"compare-{name.lower()}-{what}"
        self.trace.fig.title.text = f"{name}: vertical acceleration"
        self.phase.fig.title.text = f"{name}: phase portrait (vertical)"

    def prerender(self, results: dict) -> None:
        self.trace.prerender(results["trajectory"])
        self.rp.prerender(results["rp"])

    def show(self, results: dict, bearing) -> None:
        tr = results["trajectory"]
        self.trace.update(tr)
        self.rp.update(results["rp"])
        self.rp.fig.title.text = f"{self.name}: recurrence plot"
        self.phase.update(tr)
        self.caption.text = (f"<b>{self.name}</b> · " + cap.trace_text(cap.trace_facts(tr, bearing))
                             if not results["error"] else cap.error_text(results["error"]))


class CompareView(pn.viewable.Viewer):
    """The A/B section of the main area, shown while ``teach.compare`` is on."""

    RP_SIZE = 380

    #: Served, the section is built hidden, with both sides' data, once the server has been
    #: still this long (no new point, no input moved, no sweep running); the switch then
    #: shows it instead of building it. Its arrival costs the browser ~0.6 s of work, which a
    #: slider move arriving meanwhile waits for: 5 s is more than a loaded machine's browser
    #: takes to draw the sweep's result after the server is done with it, so the section does
    #: not land on the first move after the sweep.
    IDLE_S = 5.0
    #: ... and only while the server has at most this many pages open: building it ahead costs
    #: the server ~0.4 s of its event loop per page, which a class of 20 that opened the app
    #: at once would pay 20 times, each a stall of everyone's slider; there a switch builds it.
    AHEAD_MAX_PAGES = 4

    def __init__(self, app, teach: TeachState, page: Page, **params):
        super().__init__(**params)
        self.app, self.teach, self._page = app, teach, page
        self.sides: dict[str, _Side] = {}
        self.table: Div | None = None
        self.published = 0                 # comparisons shown (tests, benchmarks)
        self._shown: dict = {}             # side → (inputs, results) shown
        self._gen = 0
        self._building = False
        self._idle: tuple | None = None    # (periodic callback, last activity, since)
        self._lock = threading.Lock()
        self._pool = ThreadPoolExecutor(3, thread_name_prefix="compare")
        # min-width 0 here and on the sides' row: Panel gives a row the sum of its children's
        # minimum widths (two fixed recurrence plots, 820 px), wider than the main area at
        # 1024 px, so the sides could not wrap and the section scrolled sideways
        self._layout = pn.Column(sizing_mode="stretch_width", visible=False, styles=_SHOWN)
        shared = [n for n in app.SWEEP_INPUTS if n not in app.BAND_INPUTS]
        app.param.watch(self._on_inputs, shared)
        teach.param.watch(self._on_inputs, ["ric_a", "damping_a", "ric_b", "damping_b"])
        teach.param.watch(self._on_toggle, ["compare"])
        # Served, nothing is built before the session's document is ready: a build finished
        # while Bokeh was still setting the session up (a link with compare=true, a warm cache)
        # dispatched its result into that set-up, and in about one page of three it never ran.
        self._ready = not page.served
        if page.served:
            # onload callbacks may run in Panel's thread pool: the rest runs on the loop
            pn.state.onload(lambda: page.dispatch(self._on_ready))
        elif teach.compare:
            self._on_toggle()

    def __panel__(self):
        return self._layout

    # --- building ahead, while the page is still --------------------------------------------------
    def _watch_idle(self) -> None:
        cb = self._page.doc.add_periodic_callback(self._idle_tick, 500)
        self._idle = (cb, None, time.monotonic())

    def _activity(self) -> tuple:
        a = self.app
        return (a.ric_um, a.trajectory, a.rp, a.sweep_result, a.sweep_running,
                a.sweep_bands_pending)

    def _idle_tick(self) -> None:
        """Every 0.5 s until built: build once nothing has changed for :attr:`IDLE_S`. Read
        on the session's loop, so no watcher is added to the slider's path."""
        if self._idle is None:             # stopped: a tick already queued runs once more
            return
        cb, last, since = self._idle
        now, seen = time.monotonic(), self._activity()
        if self.sides or self._building or self.teach.compare or self._page.closed:
            self._stop_idle()
        elif (seen != last or self.app.sweep_running or self.app.sweep_bands_pending
              or Page.open_pages() > self.AHEAD_MAX_PAGES):
            self._idle = (cb, seen, now)
        elif now - since >= self.IDLE_S:
            self._stop_idle()
            self._start_build()

    def _stop_idle(self) -> None:
        if self._idle is None:
            return
        cb, self._idle = self._idle[0], None
        # also once the page is gone: its session lives on for a while, and so would the timer
        if cb is not None and self._page.served:
            try:
                self._page.doc.remove_periodic_callback(cb)
            except (ValueError, KeyError, RuntimeError):   # the session dropped it already
                pass

    # --- building -------------------------------------------------------------------------------
    def _start_build(self) -> None:
        """Build the section and compute both sides in the pool (the figures are made while
        the points compute), and put them in the page in one message: shown if compare mode
        is on by then, hidden otherwise."""
        self._building = True
        with self._lock:
            self._gen += 1
            gen = self._gen

        def work():
            try:
                results = self._pool.submit(self._compute, gen)
                sides, objects = self._build()
                results = results.result()
                for k, side in sides.items():      # the images, off the page's event loop
                    side.prerender(results[k][1])
            except Exception:  # noqa: BLE001 - said in the log; the next switch tries again
                traceback.print_exc()
                self._building = False
                return
            self._page.dispatch(lambda: self._attach(sides, objects, results))
        self._pool.submit(work)

    def _attach(self, sides: dict, objects: list, results: dict) -> None:
        with self._page.update():
            self.sides = sides
            self._layout.objects = objects
            self._show(results)
            self._display(self.teach.compare)
        self._building = False
        if self.teach.compare:
            self.refresh()               # an input may have moved while it was built

    def _build(self) -> tuple[dict, list]:
        t = self.teach
        a, b = (_Side(n, self.RP_SIZE) for n in ("A", "B"))
        # one set of ranges per kind of figure: equal axes, and a zoom in one is a zoom in both
        for attr in ("trace", "phase", "rp"):
            fa, fb = getattr(a, attr).fig, getattr(b, attr).fig
            fb.x_range, fb.y_range = fa.x_range, fa.y_range
        zoom_a, zoom_b = a.rp.show_window, b.rp.show_window
        a.rp.on_zoom = b.rp.on_zoom = lambda: (zoom_a(), zoom_b())
        mapper = LinearColorMapper(palette=_RP_PALETTE, low=0.0, high=1.0, name="compare-rp-map")
        for side in (a, b):
            side.rp.fig.add_layout(ColorBar(color_mapper=mapper, width=10, title="recurrent fraction",
                                            title_text_font_size="11px",
                                            major_label_text_font_size="11px"), "right")
        self.table = Div(text=compare_table_html(None, None), sizing_mode="stretch_width",
                         height=80, styles={"overflow-x": "auto"})
        self.links = Div(text=self._links_text(), styles=NOTE, sizing_mode="stretch_width")
        self.unlink = W.Checkbox(label="Unlink B: B keeps the other settings it has now",
                                 value=t.b_settings is not None, margin=(0, 10))
        self.unlink.param.watch(self._on_unlink, "value")
        page = self._page

        def column(side: _Side, which: str):
            # the law under the slider: side by side they overflowed a 1024 px window
            controls = pn.Column(slider_with_input(t, f"ric_{which}"),
                                 W.RadioButtonGroup.from_param(t.param[f"damping_{which}"],
                                                               variant="outline", width=200,
                                                               margin=(0, 10, 5, 10)),
                                 sizing_mode="stretch_width")
            return pn.Column(controls, page.pane(side.caption, margin=(0, 10)),
                             page.pane(side.trace.fig),
                             page.pane(side.rp.fig, sizing_mode="fixed"),
                             page.pane(side.phase.fig), sizing_mode="stretch_width",
                             styles={"min-width": "480px", "flex": "1 1 480px"})

        return {"A": a, "B": b}, [
            heading("Compare A and B"), page.pane(self.links, margin=(0, 10)), self.unlink,
            pn.Row(column(a, "a"), column(b, "b"), sizing_mode="stretch_width",
                   styles={"flex-wrap": "wrap", "min-width": "0"}),
            heading("RQA of A and B", 4), page.pane(self.table, margin=(0, 10))]

    # --- B's own settings -------------------------------------------------------------------
    def _on_unlink(self, event) -> None:
        """Unlinked, B keeps a copy of the app's settings of this moment (A follows the
        controls); linked again, B shares them. Settings that cannot make a point (a refused
        input) cannot be kept: the box stays unticked."""
        if event.new:
            try:
                self.teach.b_settings = settings_of(self.app)
            except ValueError:
                self.unlink.value = False
                return
        else:
            self.teach.b_settings = None
        self.refresh()

    def _links_text(self) -> str:
        if self.teach.b_settings is None:
            return "Same axes and colour scale; every setting but each side's RIC and damping " \
                   "is shared."
        try:
            diff = differences(settings_of(self.app), self.teach.b_settings)
        except ValueError:                 # a refused input: A has no settings to compare
            diff = []
        return ("Same axes and colour scale. B is unlinked: it keeps the settings it had then"
                + (", which differ from A's (A → B) in: " + "; ".join(diff) if diff
                   else "; none differs from A's yet") + ".")

    def _settings(self, side: str):
        return self.teach.b_settings if side == "B" else None

    # --- computing ------------------------------------------------------------------------------
    def _on_ready(self) -> None:
        self._ready = True
        if self.teach.compare:
            self._on_toggle()
        else:
            self._watch_idle()

    def _on_toggle(self, *events) -> None:
        if not self._ready:
            return                  # the page is not ready yet: _on_ready builds it then
        if not self.sides:
            if self.teach.compare and not self._building:
                self._start_build()
            return                  # being built: shown when it is in the page
        if self.teach.compare:
            self.refresh()          # shown with the changed sides' data, in one message
        else:
            self._page.run(lambda: self._display(False))

    def _on_inputs(self, *events) -> None:
        if self.teach.compare:
            self.refresh()

    def refresh(self) -> None:
        """Compute the sides whose inputs changed (both at once, B in a second thread) and
        publish them together, unless a newer request came in meanwhile. Not before it is
        built (its build computes both and calls this once it is in the page)."""
        if not self.sides:
            return
        with self._lock:
            self._gen += 1
            gen = self._gen
        self._pool.submit(self._both, gen)

    def _compute(self, gen: int) -> dict:
        """{side: (key, results)}: a side whose inputs are those of the results shown keeps
        them (one clearance moved: one point computed, one image sent)."""
        keys = {}
        for k in ("A", "B"):
            try:
                keys[k] = side_inputs(self.app, *self.teach.side(k.lower()), self._settings(k))
            except ValueError:
                keys[k] = None
        todo = [k for k in ("A", "B")
                if keys[k] is None or self._shown.get(k, (None,))[0] != keys[k]]
        other = (self._pool.submit(compute_side, self.app, *self.teach.side(todo[1].lower()),
                                   self._settings(todo[1])) if len(todo) == 2 else None)
        out = {k: self._shown[k] for k in ("A", "B") if k not in todo}
        if todo:
            out[todo[0]] = (keys[todo[0]], compute_side(self.app, *self.teach.side(
                todo[0].lower()), self._settings(todo[0])))
        if other is not None:
            out[todo[1]] = (keys[todo[1]], other.result())
        return out

    def _both(self, gen: int) -> None:
        if gen != self._gen:
            return
        results = self._compute(gen)
        if gen != self._gen:
            return
        for k, side in self.sides.items():      # the images, off the page's event loop
            if results[k] is not self._shown.get(k):
                side.prerender(results[k][1])
        self.app.dispatch(lambda: self._publish(gen, results))

    def _publish(self, gen: int, results: dict) -> None:
        if gen != self._gen or not self.sides:
            return
        with self._page.update():
            self._show(results)
            self._display(self.teach.compare)

    def _display(self, on: bool) -> None:
        # hidden by its style, not by ``visible`` (display: none): laid out and drawn while
        # hidden, showing it costs the browser a repaint instead of laying out six figures
        self._layout.param.update(visible=True, styles=_SHOWN if on else _HIDDEN)

    def _show(self, results: dict) -> None:
        for k, side in self.sides.items():
            if results[k] is not self._shown.get(k):
                side.show(results[k][1], self.app.bearing)
        self._shown = dict(results)
        self.links.text = self._links_text()
        self.table.text = compare_table_html(results["A"][1]["point"], results["B"][1]["point"])
        self.published += 1

    def close(self) -> None:
        self._stop_idle()
        with self._lock:
            self._gen += 1
        self._pool.shutdown(wait=False, cancel_futures=True)
