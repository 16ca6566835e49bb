"""What does this measure count? and the linked selection between the recurrence plot and the
trace (the state and the computations: :mod:`.explain_state`; the texts: :mod:`.explain_text`).

:class:`ExplainView` is a tab beside the recurrence plot with the measure buttons, the
explanation and the selection's status. It draws into the two figures of the point: the
structures of the chosen measure as segments over the recurrence plot (two ``Segment``
renderers: the structures, and the emphasised longest line or closed triangles), and the
selection as two bands in the plot and two spans in the trace (``BoxAnnotation``).

On the slider's path: with no measure chosen and no selection nothing here runs. With a measure
chosen, a new point's structures follow in the second, deferred message of the update (the
trace and the plot are repainted first); a selection is kept across points (it is a range of
vectors) and re-mapped only when the trace's time axis changed. A zoom or pan of the plot
redraws the structures of the window shown (all of them, once few enough).
"""

from __future__ import annotations

import html

import panel as pn
import param
from bokeh.events import Reset, SelectionGeometry
from bokeh.models import (BoxAnnotation, BoxSelectTool, ColumnDataSource, DataRange1d, Div,
                          GlyphRenderer)

from ..recurrence.settings import RQASettings
from . import explain_text as txt
from ._page import NOTE, Page, alert
from .explain_state import (CHOICES, COLUMN_KINDS, ExplainState, MeasureStructures,
                            box_selection, interval_selection, selection_spans)
from .state import AppState

__all__ = ["ExplainView"]

_COLS, _ROWS = txt.COLS_COLOR, txt.ROWS_COLOR
_EMPTY = {"xa": [], "ya": [], "xb": [], "yb": []}


class ExplainView(pn.viewable.Viewer):
    """The tab "What a measure counts" and what it draws into the trace and the plot."""

    state = param.ClassSelector(class_=AppState, doc="The state whose point is explained")
    TITLE = "What a measure counts"

    def __init__(self, state: AppState, page: Page, recurrence_view, trace_view, **params):
        super().__init__(state=state, **params)
        self._page = page
        self.explain = ExplainState()
        self.rp_figure, self.trace_figure = recurrence_view.figure, trace_view.figure
        self.structures: MeasureStructures | None = None
        self._build_overlay()
        self._build_selection()
        # not from_param: the page's widgets from_param are the AppState's controls
        self.buttons = pn.widgets.RadioButtonGroup(
            value=self.explain.measure, options=list(CHOICES), color="primary",
            variant="outline", sizing_mode="stretch_width", margin=(5, 10),
            css_classes=["explain-measures"],
            stylesheets=[".bk-btn-group { flex-wrap: wrap; } "
                         ".bk-btn-group > .bk-btn { flex-grow: 0; }"])
        self.text = Div(text=txt.explain_html("none", None, None), styles={"font-size": "13px"},
                        sizing_mode="stretch_width", height=150)
        self.note = Div(text="", styles=NOTE, sizing_mode="stretch_width", height=20)
        self.selection_note = Div(text=txt.selection_text(None, None, "", 0), styles=NOTE,
                                  sizing_mode="stretch_width", height=36)
        clear = pn.widgets.Button(label="Clear the selection", width=160, margin=(0, 10))
        clear.on_click(lambda e: self.explain.param.update(selection=None))
        self._layout = pn.Column(
            page.pane(Div(text="Show in the recurrence plot what a measure counts:",
                          styles={"font-weight": "500"}, sizing_mode="stretch_width"),
                      margin=(5, 10)),
            self.buttons, page.pane(self.text, margin=(0, 10)),
            page.pane(self.note, margin=(0, 10)),
            page.pane(Div(text=txt.HOW_TO_SELECT, styles=NOTE, sizing_mode="stretch_width",
                          height=70), margin=(10, 10, 0, 10)),
            page.pane(self.selection_note, margin=(0, 10)), clear, sizing_mode="stretch_width")
        self.tabs = recurrence_view.tabs.__panel__()
        self.tabs.append((self.TITLE, self._layout))
        #: a link's refused measure, said above the main area (the tab may be closed)
        self.input_box = page.watch_text(alert("danger"), _lines, self.explain.param.input_error)
        self.buttons.param.watch(lambda e: setattr(self.explain, "measure", e.new), "value")
        self.explain.param.watch(self._on_measure, "measure")
        self.explain.param.watch(self._on_selection, "selection")
        state.param.watch(self._on_rp, "rp")
        state.param.watch(self._on_trajectory, ["trajectory", "units"])
        self.rp_figure.on_window.append(self._redraw)

    def __panel__(self):
        return self._layout

    # --- the structures of a measure ---------------------------------------------------------
    def _build_overlay(self):
        fig = self.rp_figure.fig
        self.lines_source = ColumnDataSource(dict(_EMPTY), name="explain_lines")
        self.marked_source = ColumnDataSource(dict(_EMPTY), name="explain_marked")
        self.lines = fig.segment("xa", "ya", "xb", "yb", source=self.lines_source,
                                 line_color=txt.LINE_COLOR, line_width=1.6, line_alpha=0.9)
        self.marked = fig.segment("xa", "ya", "xb", "yb", source=self.marked_source,
                                  line_color=txt.MARK_COLOR, line_width=3.0)
        for r in (self.lines, self.marked):
            r.nonselection_glyph = r.muted_glyph = None

    def _on_measure(self, event):
        with self._page.update():
            self.buttons.value = event.new
            if event.new != "none":      # a link's measure: its explanation is in view
                self.tabs.active = len(self.tabs) - 1
            self._redraw()

    def _on_rp(self, event):
        rp = event.new
        sel = self.explain.selection
        if sel is not None and (rp is None or max(sel) > rp.n):
            self.explain.selection = None
        if self.explain.measure != "none":
            self._page.later(self._redraw)

    def _settings(self) -> RQASettings:
        point = self.state.point
        return getattr(point, "settings", None) or RQASettings()

    def _redraw(self):
        """Draw the chosen measure's structures for the plot's window (called on a choice, a
        new point and a zoom)."""
        measure, rp = self.explain.measure, self.state.rp
        if measure == "none" or rp is None:
            self.structures = None
            if len(self.lines_source.data["xa"]) or len(self.marked_source.data["xa"]):
                self.lines_source.data, self.marked_source.data = dict(_EMPTY), dict(_EMPTY)
            self.text.text = txt.explain_html("none", None, None)
            self.note.text = ""
            return
        st = self.structures
        if st is None or st.rp is not rp or st.measure != measure:
            s = self._settings()
            st = self.structures = MeasureStructures(rp, measure, s.lmin, s.vmin)
        window = self.rp_figure.window
        drawn = st.draw(window)
        self._style(st.kind)
        self.lines_source.data, self.marked_source.data = drawn.lines, drawn.marked
        point = self.state.point
        value = point.get(measure) if point is not None else None
        self.text.text = txt.explain_html(measure, st.facts, value,
                                          "pyunicorn" if self._settings().convention == "pyunicorn"
                                          else "crp")
        self.note.text = txt.drawn_note(drawn.shown, drawn.available, window, drawn.how)

    def _style(self, kind: str) -> None:
        """The two renderers' looks for a kind of structure (see :mod:`.explain_text`)."""
        lines, marked = self.lines.glyph, self.marked.glyph
        if kind == "triangles":
            lines.update(line_color=txt.OPEN_COLOR, line_width=1.2)
            marked.update(line_color=txt.MARK_COLOR, line_width=1.6)
        elif kind in COLUMN_KINDS:
            lines.update(line_color=txt.LINE_COLOR, line_width=1.6)
            marked.update(line_color=txt.ALT_COLOR, line_width=1.6)
        else:
            lines.update(line_color=txt.LINE_COLOR, line_width=1.6)
            marked.update(line_color=txt.MARK_COLOR, line_width=3.0)

    # --- the linked selection ----------------------------------------------------------------
    def _build_selection(self):
        rp_fig, trace_fig = self.rp_figure.fig, self.trace_figure.fig
        style = dict(fill_alpha=0.18, line_alpha=0.6, visible=False)
        self.bands = (BoxAnnotation(left=0, right=1, fill_color=_COLS, line_color=_COLS,
                                    name="rp_cols", **style),
                      BoxAnnotation(bottom=0, top=1, fill_color=_ROWS, line_color=_ROWS,
                                    name="rp_rows", **style))
        self.spans = (BoxAnnotation(left=0, right=1, fill_color=_COLS, line_color=_COLS,
                                    name="trace_cols", **style),
                      BoxAnnotation(left=0, right=1, fill_color=_ROWS, line_color=_ROWS,
                                    name="trace_rows", **style))
        for b in self.bands:
            rp_fig.add_layout(b)
        # a BoxAnnotation has bounds: the trace's auto-ranging follows its lines only
        lines = [r for r in trace_fig.renderers if isinstance(r, GlyphRenderer)]
        for rng in (trace_fig.x_range, trace_fig.y_range):
            if isinstance(rng, DataRange1d) and not rng.renderers:
                rng.renderers = lines
        for s in self.spans:
            trace_fig.add_layout(s)
        rp_fig.add_tools(BoxSelectTool(renderers=[], dimensions="both",
                                       description="Select a box: its times in the trace"))
        trace_fig.add_tools(BoxSelectTool(renderers=[], dimensions="width",
                                          description="Select an interval: its vectors in the "
                                                      "recurrence plot"))
        rp_fig.on_event(SelectionGeometry, self._on_rp_box)
        trace_fig.on_event(SelectionGeometry, self._on_trace_interval)
        for fig in (rp_fig, trace_fig):
            fig.on_event(Reset, lambda e: self.explain.param.update(selection=None))

    def _on_rp_box(self, event):
        g = event.geometry
        rp = self.state.rp
        if not event.final or g.get("type") != "rect" or rp is None:
            return
        self.explain.selection = box_selection(g["x0"], g["x1"], g["y0"], g["y1"], rp.n)

    def _on_trace_interval(self, event):
        g = event.geometry
        rp = self.state.rp
        if not event.final or g.get("type") != "rect" or rp is None:
            return
        t = self.trace_figure.source.data["t"]
        self.explain.selection = interval_selection(t, rp.n, g["x0"], g["x1"])

    def _on_selection(self, event):
        with self._page.update():
            self._show_selection()

    def _on_trajectory(self, *events):
        if self.explain.selection is not None:
            self._page.later(self._show_selection)

    def _show_selection(self):
        sel = self.explain.selection
        t = self.trace_figure.source.data["t"]
        if sel is None or len(t) < max(sel[1], sel[3]):
            for box in (*self.bands, *self.spans):
                box.visible = False
            self.selection_note.text = txt.selection_text(None, None, "", 0)
            return
        i0, i1, j0, j1 = sel
        (a0, a1), (b0, b1) = spans = selection_spans(t, sel)
        self.bands[0].update(left=i0, right=i1, visible=True)
        self.bands[1].update(bottom=j0, top=j1, visible=True)
        self.spans[0].update(left=a0, right=a1, visible=True)
        self.spans[1].update(left=b0, right=b1, visible=True)
        rp = self.state.rp
        dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
        tail = ((rp.m or 1) - 1) * (rp.tau or 0) * dt if rp is not None else 0.0
        unit = "ms" if self.trace_figure.units == "SI" else "τ"
        self.selection_note.text = txt.selection_text(sel, spans, unit, tail)


def _lines(message: str) -> str:
    """The refusal as HTML: escaped (it quotes what a link carried)."""
    return "<br>".join(html.escape(line) for line in message.splitlines())
