"""The Panel app: a ``pn.viewable.Viewer`` over :class:`~bearing_app.ui.state.AppState`.

:class:`BearingApp` composes one view per concern into a BootstrapTemplate (the same object
displays in Jupyter):

* :class:`~.controls.Controls` — the sidebar (widgets built ``from_param`` from the state, so
  their ranges are the core's bounds);
* :class:`~.point_views.TraceView`, :class:`~.point_views.RecurrenceView` (with the tabs) and
  :class:`~.point_views.RQATable` — the current point;
* :class:`~.sweep_view.SweepView` — the quantifiers against clearance;
* :class:`~.maps_view.MapsView` — regime map and bifurcation diagram, computed when opened;
* :class:`~.downloads.Downloads` — the files.

The figures are built once and updated in place; the changes of one update go to the browser
in one message, and a new point in two (:meth:`BearingApp._show_results`; :mod:`._page`).
The whole state lives in the URL (``pn.state.location``, :class:`~.input_widgets.UrlSync`), so
a link reproduces a view; a link's values the controls refuse are said, not dropped.
"""

from __future__ import annotations

import panel as pn
import param

from ._page import (Page, alert, local_stylesheets, quiet_closed_pages, quiet_refused_values,
                    without_mathjax)
from .captions import MEASURE_INFO
from .controls import Controls
from .diagnose_view import DiagnoseView
from .downloads import Downloads
from .explain_view import ExplainView
from .focus_view import FocusView
from . import notebook
from .input_widgets import UrlSync
from .maps_state import MapState
from .maps_view import MapsView
from .point_views import RecurrenceView, RQATable, TraceView
from .state import AppState
from .sweep_view import SweepView
from .teach_view import TeachView

__all__ = ["BearingApp", "MEASURE_INFO"]

# inline: in Jupyter, BokehJS and Panel's bundle from this installation, not a CDN (served
# pages load them from the server whatever this says)
pn.extension(throttled=True, sizing_mode="stretch_width", inline=True)

_ACCENT = "#1f4e9c"


class BearingApp(pn.viewable.Viewer):
    """Radial clearance, vibration and recurrence analysis of a 6309 ball bearing."""

    state = param.ClassSelector(class_=AppState, doc="The app's controls and results")

    #: Delay of the second message of an update, in ms (see :attr:`._page.Page.DETAIL_DELAY_MS`).
    DETAIL_DELAY_MS = Page.DETAIL_DELAY_MS

    def __init__(self, state: AppState | None = None, *, sync_url: bool = True, **params):
        start_sweep = state is None
        if state is None:
            state = AppState(auto_sweep=False)
        super().__init__(state=state, **params)
        self.page = page = Page(pn.state.curdoc)
        if page.served:
            local_stylesheets(page.doc)
        page.DETAIL_DELAY_MS = self.DETAIL_DELAY_MS
        state.dispatch = page.dispatch
        state.batch, state.sweep_batch = page.hold, self._sweep_batch
        state.prepare = self._prepare
        self.trace = TraceView(state, page)
        self.recurrence = RecurrenceView(state, page)
        self.rqa = RQATable(state, page)
        self.explain = ExplainView(state, page, self.recurrence, self.trace)
        state.param.watch(self._on_results, ["trajectory", "rp", "point", "marker_ric"])
        self.sweep = SweepView(state, page)
        self.maps = MapsView(MapState(state), page)
        self.error_box = page.watch_text(alert("danger"), lambda e: e, state.param.error)
        self.teach = TeachView(self)
        self.controls = Controls(state, page, after_ric=[self.teach.player_row],
                                 plain=self.teach.teach.param.projector)
        self.downloads = Downloads(state)
        self._template = self._build(sync_url)
        self._show_results(details_now=True)
        if page.served:
            # a closed tab: no more sends to its socket, and its sweep stops
            quiet_closed_pages()
            quiet_refused_values()
            page.on_close.append(state.close)
            page.on_close.append(self.maps.maps.close)
            page.doc.on_session_destroyed(lambda session_context: self.close())
        if start_sweep:
            if page.served:
                # served: start the sweep (with the URL's settings) once this page and the
                # server's other new pages are up, so that neither its threads nor its curves
                # compete with first renders for the cores
                pn.state.onload(self._on_first_view)
            else:
                self._follow_settings()

    def __panel__(self):
        return self._template

    def _repr_mimebundle_(self, include=None, exclude=None):
        # Jupyter: the views without the template, all resources inline (.notebook), so a
        # classroom without internet sees the app
        return notebook.view(self._template)._repr_mimebundle_(include, exclude)

    def _on_first_view(self):
        self.page.loaded()
        self.page.after_first_views(self._follow_settings)

    def _follow_settings(self):
        """Sweep now, and again after every change of a sweep input (debounced)."""
        self.state.start_sweep()
        self.state.auto_sweep = True

    def close(self):
        """The page is gone: stop its sweep and send it nothing more."""
        self.page.close()
        self.teach.close()
        self.state.close()
        self.maps.maps.close()

    # --- results → views --------------------------------------------------------------------
    def _on_results(self, *events):
        self._show_results()

    def _show_results(self, details_now: bool = False):
        """Publish a new point in two messages. The first carries the acceleration trace and the
        recurrence plot alone, so the browser repaints the two main views at once; everything
        else (the tab figures, captions, RQA table, notes, sweep markers) follows 0.1 s later
        in a second message (:meth:`Page.later`, :attr:`DETAIL_DELAY_MS`). In one message they
        would delay the first repaint by ~0.1 s: each text is laid out and the phase portrait
        is drawn before the browser paints."""
        with self.page.update():
            self.trace.show()
            self.recurrence.show()
            if details_now:      # the first page: everything in the initial document
                self._show_details()
        if not details_now:
            self.page.later(self._show_details)

    def _sweep_batch(self):
        # the first curves build the sweep grid and the focus figure (~600 models)
        return self.page.rebuild() if self.sweep.grid is None else self.page.hold()

    def _prepare(self, results: dict) -> None:
        # in the thread that computed the point: the first message's payloads, ready to assign
        s = self.state
        self.trace.figure.prerender(results.get("trajectory"), s.units, s.show_y)
        self.recurrence.figure.prerender(results.get("rp"))

    def _show_details(self):
        for view in (self.trace, self.recurrence, self.rqa):
            view.show_details()
        self.sweep.set_marker(self.state.marker_ric)

    # --- layout ------------------------------------------------------------------------------
    def _build(self, sync_url: bool):
        # Each item of the main area is laid out on its own, and a text that changes re-lays
        # out its item: the RQA values therefore live apart from the nine sweep figures, which
        # would otherwise be laid out and repainted on every slider move.
        # The first screen (1600×1000) holds the RIC slider, the trace, the recurrence plot and
        # one sweep figure with the point's marker (the focus): moving the slider shows all
        # of them change. Below ~1180 px of window the focus wraps under the trace.
        self.focus = FocusView(self.state, self.page)
        trace_caption, trace = self.trace.parts
        top = pn.Row(pn.Column(trace, sizing_mode="stretch_width",
                               styles={"min-width": "520px", "flex": "1 1 520px"}),
                     self.focus, styles={"flex-wrap": "wrap"}, sizing_mode="stretch_width")
        self.diagnose = DiagnoseView(self.page)
        main = [self.error_box, self.explain.input_box, self.teach.main, trace_caption, top, *self.recurrence.parts,
                self.rqa, self.sweep, self.downloads, self.maps, self.diagnose]
        # Bootstrap: the one built-in template that loads nothing from the internet (Fast and
        # Vanilla fetch Google fonts), so the app works in a classroom without a connection.
        template = without_mathjax(pn.template.BootstrapTemplate(
            title="Bearing clearance → vibration → recurrence", sidebar=[self.teach.sidebar, *self.controls.items],
            main=main, header_background=_ACCENT, sidebar_width=370,
            busy_indicator=None))  # its toggling re-laid out the page on every update
        if sync_url and pn.state.location is not None:
            # not Location.sync: it drops a link's refused values without a word
            self.url = UrlSync(self.state, pn.state.location, self.maps.maps, self.teach.teach,
                               self.explain.explain)
        return template
