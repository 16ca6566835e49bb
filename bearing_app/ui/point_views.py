"""The views of the current point: the acceleration trace, the recurrence plot beside the
phase/orbit/spectrum/damping tabs, and the RQA table.

Each view's figures are built once and updated in place (:mod:`.figures`). An update comes in
two halves (:class:`~bearing_app.ui.app.BearingApp` sends them as two messages): :meth:`show`
paints the trace and the recurrence plot; :meth:`show_details` fills the rest (captions, tab
figures, the table).
"""

from __future__ import annotations

import panel as pn
import param
from bokeh.models import Div

from . import captions as cap
from ._page import NOTE, Page, heading
from .figures import DampingFigure, OrbitFigure, PhaseFigure, SpectrumFigure, TraceFigure
from .rp_figure import RecurrenceFigure
from .state import AppState

__all__ = ["TraceView", "RecurrenceView", "PointTabs", "RQATable"]


class _View(pn.viewable.Viewer):
    state = param.ClassSelector(class_=AppState, doc="The state whose results are shown")

    def __init__(self, state: AppState, page: Page, **params):
        super().__init__(state=state, **params)
        self._page = page

    def show(self) -> None:
        """The first half of an update (the two main views)."""

    def show_details(self) -> None:
        """The second half of an update."""

    def __panel__(self):
        return self._layout


class TraceView(_View):
    """The caption (RIC, class, damping, RMS, contact loss, sampling) above the trace."""

    def __init__(self, state, page, **params):
        super().__init__(state, page, **params)
        self.figure = TraceFigure(height=296)   # as tall as the focus figure and its select
        # Texts that change on every update are Bokeh Divs with fixed heights (see _page);
        # two lines: one on a wide screen, the whole caption wraps to two below ~1400 px
        self.caption = Div(text="", styles=NOTE, sizing_mode="stretch_width", height=36)
        # two items for the page (:attr:`parts`): a changed caption re-lays out only the item
        # it sits in, and the figures beside the trace would be measured again with it
        self.parts = (page.pane(self.caption, margin=(0, 10)), page.pane(self.figure.fig))
        self._layout = pn.Column(*self.parts)
        state.param.watch(self._on_view, ["units", "show_y"])

    def show(self):
        s = self.state
        self.figure.update(s.trajectory, s.units, s.show_y)

    def show_details(self):
        self.caption.text = cap.trace_text(cap.trace_facts(self.state.trajectory,
                                                           self.state.bearing))

    def _on_view(self, *events):
        self._page.run(self.show)


class PointTabs(_View):
    """Phase portrait, shaft orbit, spectrum and damping law; a tab's figure is built (and
    filled) when the tab is first shown: a hidden tab's figure would cost every new session
    ~30 ms to build and every update its redraw."""

    FIGURES = {"orbit": ("Shaft orbit", OrbitFigure), "spectrum": ("Spectrum", SpectrumFigure),
               "damping": ("Damping law", DampingFigure)}

    def __init__(self, state, page, **params):
        super().__init__(state, page, **params)
        self.phase = PhaseFigure()
        self.built: dict = {}          # name → figure, for the tabs shown so far
        # why the orbit leaves the dashed circle (captions.orbit_caption)
        self.orbit_caption = Div(text="", styles=NOTE, sizing_mode="stretch_width", height=48)
        names = list(self.FIGURES)
        holders = [pn.Column(sizing_mode="stretch_width") for _ in names]
        self._layout = pn.Tabs(("Phase portrait", page.pane(self.phase.fig)),
                               *[(self.FIGURES[n][0], h) for n, h in zip(names, holders)],
                               dynamic=True, sizing_mode="stretch_width",
                               # CSS, not min_width: Panel would add a min_width to every
                               # enclosing layout (the row could not wrap, the page would
                               # scroll sideways)
                               styles={"min-width": "360px"})

        def show_tab(event):
            if 1 <= event.new <= len(holders) and not holders[event.new - 1].objects:
                name = names[event.new - 1]
                holders[event.new - 1].objects = (
                    [page.pane(self.orbit_caption, margin=(0, 10))] if name == "orbit" else []
                ) + [page.pane(self.figure(name).fig)]

        self._layout.param.watch(show_tab, "active")

    def figure(self, name):
        """The figure of a tab ("orbit", "spectrum", "damping"), built on first use."""
        fig = self.built.get(name)
        if fig is None:
            fig = self.built[name] = self.FIGURES[name][1]()
            self._update(name)
        return fig

    def show_details(self):
        self.phase.update(self.state.trajectory)
        for name in self.built:
            self._update(name)

    def _update(self, name):
        s = self.state
        fig, tr = self.built[name], s.trajectory
        ric = None if tr is None else tr.params.ric * s.bearing.x0_um
        if name == "orbit":
            fig.update(tr, ric if ric is not None else s.ric_um)
            self.orbit_caption.text = cap.orbit_text(tr, s.bearing)
        elif name == "spectrum":
            fig.update(tr)
        else:
            try:
                laws = s.laws()
            except ValueError:
                laws = ()
            fig.update(laws, ric, None if tr is None else tr.params.c)


class RecurrenceView(_View):
    """The recurrence plot with its caption (N, ε, RR, DET, LAM), and the tabs beside it.

    A zoom or pan redraws the visible window at full resolution once the ranges have been
    still for :attr:`ZOOM_DEBOUNCE_MS` (a pan sends a range change per mouse move)."""

    ZOOM_DEBOUNCE_MS = 150

    def __init__(self, state, page, **params):
        super().__init__(state, page, **params)
        self.figure = RecurrenceFigure()
        self.figure.on_zoom = self._zoom_later
        self._zoom_timer = None
        self.caption = Div(text="", styles=NOTE, width=470, height=36)
        self.tabs = PointTabs(state, page)
        # wraps: below ~870 px of main area (windows under ~1270 px: a projector, a laptop)
        # the tabs go under the recurrence plot instead of being squeezed beside it
        # the caption an item of its own (:attr:`parts`, as the trace's)
        self.parts = (page.pane(self.caption, margin=(0, 10)), pn.Row(
            page.pane(self.figure.fig, sizing_mode="fixed", width=500, height=484),
            self.tabs.__panel__(), styles={"flex-wrap": "wrap"}, sizing_mode="stretch_width"))
        self._layout = pn.Column(*self.parts, sizing_mode="stretch_width")

    def show(self):
        self.figure.update(self.state.rp)

    def show_details(self):
        self.tabs.show_details()
        self.caption.text = cap.rp_text(self.state.rp, self.state.point, self.figure.max_px)

    def _zoom_later(self):
        """Called with each range change from the browser (on the session's event loop)."""
        page = self._page
        if not page.served:
            self._zoom_now()
            return
        if self._zoom_timer is not None:
            try:
                page.doc.remove_timeout_callback(self._zoom_timer)
            except ValueError:      # it has just run
                pass
        self._zoom_timer = page.doc.add_timeout_callback(self._zoom_now, self.ZOOM_DEBOUNCE_MS)

    def _zoom_now(self):
        self._zoom_timer = None
        with self._page.update():
            self.figure.show_window()


class RQATable(_View):
    """The 13 measures of the point in one row (hover a name for its meaning)."""

    def __init__(self, state, page, **params):
        super().__init__(state, page, **params)
        # the table is ~720 px wide: on a narrow window it scrolls inside its Div, not the page
        self.table = Div(text=cap.rqa_table_html(None), sizing_mode="stretch_width", height=58,
                         styles={"overflow-x": "auto"})
        self._layout = pn.Column(heading("RQA of this point (hover a name for its meaning)", 4),
                                 page.pane(self.table, margin=(0, 10)))

    def show_details(self):
        self.table.text = cap.rqa_table_html(self.state.point)
