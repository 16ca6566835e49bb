"""The focus figure: one chosen quantifier against clearance, in the first screen beside the
trace, so the RIC slider, the trace, the recurrence plot and where the point sits on a sweep
curve (the dashed marker) are in view together; the full grid stays further down.

It is one :class:`~.sweep_view.SweepGrid` figure, updated in place like the grid's: new sweep
data into its source, the marker moved in the second message of an update, the curves dimmed
while they are stale. A new variable law renames its lines in place; choosing another quantifier
builds a new figure of ~40 models.
"""

from __future__ import annotations

import panel as pn
import param
from bokeh.models import Div

from . import captions as cap
from ._page import NOTE, Page, text
from .state import AppState
from .sweep_view import SweepGrid, curves_stale, follow_law, shown_laws

__all__ = ["FocusView"]


class FocusView(pn.viewable.Viewer):
    """The chosen quantifier (:attr:`AppState.focus`) against clearance, both laws overlaid.

    Until the first sweep result a note of the figure's size stands in its place, as in the
    grid below: the empty figure's ~40 models would be built, sent and laid out with every
    first page for nothing."""

    state = param.ClassSelector(class_=AppState, doc="The state whose sweep is shown")

    #: Width of the view and height of its figure: with the select above it, as tall as the
    #: trace and its caption beside it.
    WIDTH, HEIGHT = 430, 258

    def __init__(self, state: AppState, page: Page, **params):
        super().__init__(state=state, **params)
        self._page = page
        self.grid: SweepGrid | None = None
        self.pane = page.pane(Div(text="The curve appears when the sweep has finished.",
                                  styles=NOTE, width=self.WIDTH - 20, height=self.HEIGHT),
                              sizing_mode="stretch_width")
        if state.sweep_result is not None:
            self._rebuild()
        select = pn.widgets.Select.from_param(state.param.focus, name="", width=90,
                                              margin=(0, 5, 0, 10))
        note = text("vs clearance · every quantifier further down", height=24, width=300,
                    sizing_mode="fixed", styles={**NOTE, "padding-top": "7px"}, margin=(0, 5))
        self._layout = pn.Column(pn.Row(select, note, height=34), self.pane, width=self.WIDTH,
                                 height=self.HEIGHT + 40, sizing_mode="fixed")
        state.param.watch(self._rebuild, ["focus"])
        state.param.watch(self._on_law, ["variable_law"])
        state.param.watch(self._on_result, ["sweep_result"])
        state.param.watch(self._on_stale, ["sweep_stale"])
        state.param.watch(lambda e: page.later(self._move_marker), ["marker_ric"])

    def __panel__(self):
        return self._layout

    @property
    def figure(self):
        """The figure shown (None until the first sweep result)."""
        return None if self.grid is None else self.grid.figures[0]

    def _rebuild(self, *events):
        s = self.state
        if s.sweep_result is None:
            return
        self._page.run(self._build_figure)

    def _build_figure(self):
        s = self.state
        self.grid = SweepGrid([s.focus], shown_laws(s), mode="overlaid", ric=s.marker_ric,
                              result=s.sweep_result, descriptions=cap.MEASURE_INFO,
                              height=self.HEIGHT)
        self.figure.name = "focus"
        self.grid.set_stale(curves_stale(s))
        self.pane.object = self.figure

    # on the session's loop (Page.run): a control's change comes from Panel's thread pool
    def _on_law(self, event):
        self._page.run(self._follow_law)

    def _follow_law(self):
        if self.grid is not None:
            follow_law(self.grid, self.state)

    def _on_result(self, event):
        if self.grid is None:
            self._rebuild()
            return
        self._page.run(lambda: self.grid.update(self.state.sweep_result))

    def _on_stale(self, event):
        self._page.run(self._show_stale)

    def _show_stale(self):
        if self.grid is not None:
            self.grid.set_stale(self.state.sweep_stale)

    def _move_marker(self):
        if self.grid is not None:
            self.grid.set_marker(self.state.marker_ric)
