"""The Maps section: the regime map of one quantity over RIC × speed or load for the current
law, and the bifurcation diagram over RIC, in a collapsed card built when first opened.

Plain Bokeh figures built once and updated in place, like every live view of the app
(benchmarks/maps_marker.py: moving the current point's marker costs 0.05 ms as one data
source's new data, against 16–90 ms through a HoloViews stream, server side). The map is an ``image``
glyph over the grid's cells with a colour bar; the current point a cross whose one-row source
follows the RIC slider and the speed or load, in the update's second message and only while the
section is open; the bifurcation diagram the section points (x, µm) against RIC with a dashed
line at the current RIC. A click on a cell moves the app to that cell's RIC and speed or load
(through :func:`.inputs.apply`, so the URL follows). The state and the background computation
are :mod:`.maps_state`'s.
"""

from __future__ import annotations

import html
import math

import numpy as np
import panel as pn
import param
from bokeh.events import Tap
from bokeh.models import (ColorBar, ColumnDataSource, Div, HoverTool, LinearColorMapper, Range1d,
                          Span)
from bokeh.palettes import Viridis256

from . import inputs
from ._bokeh import lean, new_figure
from ._page import NOTE, Page, alert, text
from .input_widgets import link, number
from .maps_state import QUANTITY_LABELS, MapState

__all__ = ["MapsView", "MapFigures"]

W = pn.widgets
_MARK = "#ff2d55"
_AXIS_LABEL = {"speed_rpm": "shaft speed [rpm]", "load_n": "vertical load W_x [N]"}


class MapFigures:
    """The two figures and their sources, updated in place."""

    def __init__(self, limiting_speed_rpm: float, height: int = 360):
        self.image = ColumnDataSource({"image": [np.zeros((1, 1))], "x": [0.0], "y": [0.0],
                                       "dw": [1.0], "dh": [1.0]})
        self.marker = ColumnDataSource({"x": [math.nan], "y": [math.nan]})
        self.points = ColumnDataSource({"section_ric": [], "section_x_um": []})
        self.colors = LinearColorMapper(palette=Viridis256, low=0.0, high=1.0,
                                        nan_color=(0, 0, 0, 0))
        fig = new_figure(height=height, x_range=Range1d(0, 1), y_range=Range1d(0, 1),
                         x_axis_label="RIC [µm]", y_axis_label=_AXIS_LABEL["speed_rpm"],
                         title="Regime map", name="regime-map")
        self.cells = fig.image(image="image", x="x", y="y", dw="dw", dh="dh",
                               color_mapper=self.colors, source=self.image)
        fig.scatter("x", "y", source=self.marker, marker="x", size=16, line_width=3,
                    color=_MARK)
        self.limit = Span(location=limiting_speed_rpm, dimension="width", line_color="red",
                          line_dash="dotted", line_width=1.5)
        fig.add_layout(self.limit)
        self.bar = ColorBar(color_mapper=self.colors, width=12, title="DET")
        fig.add_layout(self.bar, "right")
        self.hover = HoverTool(renderers=[self.cells], tooltips=[
            ("RIC", "$x{0.0} µm"), ("axis", "$y{0}"), ("value", "@image{0.000}")])
        fig.add_tools(self.hover)
        self.map = lean(fig)
        bif = new_figure(height=height, x_axis_label="RIC [µm]",
                         y_axis_label="x once per revolution [µm]",
                         title="Bifurcation diagram (Poincaré section at the shaft period)",
                         name="bifurcation")
        bif.scatter("section_ric", "section_x_um", source=self.points, size=2, color="black", alpha=0.6)
        self.ric_line = Span(location=None, dimension="height", line_color=_MARK,
                             line_dash="dashed", line_width=2)
        bif.add_layout(self.ric_line)
        self.bifurcation = lean(bif)

    def show_map(self, result, quantity: str, stale: bool) -> None:
        law = result.laws[0]
        z = np.asarray(result.get(law, quantity), dtype=float)
        r, a = result.ric_um, result.axis_values
        dx = (r[-1] - r[0]) / max(1, len(r) - 1)
        dy = (a[-1] - a[0]) / max(1, len(a) - 1)
        self.image.data = {"image": [z], "x": [r[0] - dx / 2], "y": [a[0] - dy / 2],
                           "dw": [r[-1] - r[0] + dx], "dh": [a[-1] - a[0] + dy]}
        finite = z[np.isfinite(z)]
        lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        self.colors.update(low=lo, high=hi if hi > lo else lo + 1e-12)
        self.map.x_range.update(start=r[0] - dx / 2, end=r[-1] + dx / 2)
        self.map.y_range.update(start=a[0] - dy / 2, end=a[-1] + dy / 2)
        self.map.yaxis.axis_label = _AXIS_LABEL[result.axis]
        self.map.title.text = f"{QUANTITY_LABELS[quantity]} · law {law}"
        self.bar.title = quantity
        self.limit.visible = result.axis == "speed_rpm"
        unit = "rpm" if result.axis == "speed_rpm" else "N"
        self.hover.tooltips = [("RIC", "$x{0.0} µm"), (result.axis.split("_")[0],
                                                        f"$y{{0}} {unit}"),
                               (quantity, "@image{0.000}")]
        self.set_stale(stale)

    def show_bifurcation(self, result) -> None:
        n = result.x_um.shape[1]
        self.points.data = {"section_ric": np.repeat(result.ric_um, n),
                            "section_x_um": result.x_um.ravel()}

    def set_stale(self, stale: bool) -> None:
        self.cells.glyph.global_alpha = 0.35 if stale else 1.0

    def set_marker(self, ric: float, value: float) -> None:
        self.marker.data = {"x": [ric], "y": [value]}
        self.ric_line.location = ric


class MapsView(pn.viewable.Viewer):
    """The Maps card (collapsed until opened; its contents built then) and its messages."""

    maps = param.ClassSelector(class_=MapState, doc="The section's state")

    def __init__(self, maps: MapState, page: Page, **params):
        super().__init__(maps=maps, **params)
        self._page = page
        self.app = maps.app
        self.figures: MapFigures | None = None
        self.holder = pn.Column(sizing_mode="stretch_width")
        self.label = Div(text="▸ Maps: regime map and bifurcation diagram",
                         styles={"font-size": "1.3rem", "font-weight": "500"})
        self.card = pn.Card(self.holder, header=pn.pane.Bokeh(self.label, margin=(2, 5)),
                            collapsed=True, sizing_mode="stretch_width", margin=(10, 10))
        self.card.param.watch(self._on_collapsed, "collapsed")
        maps.param.watch(self._on_open, ["map_open"])
        # what the section refused or could not compute, in view while the card is closed
        self.error_box = page.watch_text(alert("danger"), _lines, maps.param.input_error,
                                         maps.param.map_error)
        self._layout = pn.Column(self.error_box, self.card, sizing_mode="stretch_width")
        maps.param.watch(lambda *e: page.later(self._show_map),
                         ["map_result", "map_quantity", "map_stale"])
        maps.param.watch(lambda *e: page.later(self._show_bifurcation), ["bif_result"])
        self.app.param.watch(self._on_point, ["ric_um", "speed_rpm", "load_n"])
        if maps.map_open:
            self.card.collapsed = False
        if page.served:
            # a link that opens the section computes once the page is up, as the sweep starts
            maps.started = False
            pn.state.onload(maps.start)

    def __panel__(self):
        return self._layout

    # --- open / close -------------------------------------------------------------------------
    def _on_collapsed(self, event) -> None:
        text = f"{'▸' if event.new else '▾'} Maps: regime map and bifurcation diagram"
        self._page.run(lambda: setattr(self.label, "text", text))   # on the session's loop
        if not event.new and not self.holder.objects:
            self.holder.objects = self._build()
        if self.maps.map_open == event.new:       # the card's state → the control (and URL)
            self.maps.map_open = not event.new

    def _on_open(self, event) -> None:
        if self.card.collapsed == event.new:
            self.card.collapsed = not event.new

    # --- contents -------------------------------------------------------------------------------
    def _build(self) -> list:
        m, page = self.maps, self._page
        self.figures = f = MapFigures(self.app.bearing.limiting_speed_rpm)
        f.map.on_event(Tap, self._on_tap)
        quantity = link(W.Select(label="Quantity", value=m.map_quantity, width=200,
                                 options={v: k for k, v in QUANTITY_LABELS.items()}),
                        m, "map_quantity")
        axis = W.RadioButtonGroup.from_param(m.param.map_axis, color="primary",
                                             variant="outline", width=140,
                                             margin=(26, 10, 5, 10))
        fixed = {"sizing_mode": "fixed", "height": 64}
        speed = pn.Row(number(m, "map_speed_lo", width=130), number(m, "map_speed_hi", width=130),
                       visible=pn.bind(lambda a: a == "speed", m.param.map_axis), width=290,
                       **fixed)
        load = pn.Row(number(m, "map_load_lo", width=130), number(m, "map_load_hi", width=130),
                      visible=pn.bind(lambda a: a == "load", m.param.map_axis), width=290,
                      **fixed)
        size = pn.Row(number(m, "map_ric_n", width=120), number(m, "map_axis_n", width=170),
                      width=320, **fixed)
        compute = W.Button(label="Compute", color="primary", width=100,
                           margin=(26, 10, 5, 10), on_click=lambda e: m.compute())
        cancel = W.Button(label="Cancel", width=90, margin=(26, 10, 5, 10),
                          on_click=lambda e: m.cancel(),
                          disabled=pn.bind(lambda r: not r, m.param.map_running))
        self.progress = W.Progress(value=0, max=100, width=220, margin=(34, 10, 5, 10),
                                   visible=pn.bind(lambda r: r, m.param.map_running))
        m.param.watch(lambda *e: page.later(self._show_progress), ["map_progress"])
        self.status = page.pane(Div(text=self._status(), styles=NOTE, height=36),
                                sizing_mode="stretch_width")
        m.param.watch(lambda *e: page.later(self._show_status),
                      ["map_running", "map_result", "map_stale"])
        figures = pn.FlexBox(
            pn.Column(page.pane(f.map, sizing_mode="stretch_width"),
                      styles={"min-width": "440px", "flex": "1 1 440px"}),
            pn.Column(page.pane(f.bifurcation, sizing_mode="stretch_width"),
                      styles={"min-width": "440px", "flex": "1 1 440px"}),
            flex_wrap="wrap", sizing_mode="stretch_width")
        note = text("× the current point. Click a cell to move the app to its RIC and speed or "
                    "load. Opening this section computes the map once; after a change of "
                    "settings, press Compute.", height=22, styles=NOTE)
        self._show_map()
        self._show_bifurcation()
        self._move_marker()
        controls = pn.FlexBox(quantity, axis, speed, load, size, compute, cancel,
                              self.progress, flex_wrap="wrap", sizing_mode="stretch_width")
        return [controls, self.status, figures, note]

    def _status(self) -> str:
        m = self.maps
        if m.map_running:
            return "Computing the map…"
        if m.map_result is None:
            return "No map yet: press Compute."
        r = m.map_result
        shape = f"{len(r.ric_um)} RIC × {len(r.axis_values)} {r.axis.split('_')[0]}s"
        if m.map_stale:
            return f"{shape} — of other settings than the controls': press Compute."
        return f"{shape}, law {r.laws[0]}."

    def _show_status(self) -> None:
        self.status.object.text = self._status()

    def _show_progress(self) -> None:
        self.progress.value = int(round(100 * self.maps.map_progress))

    def _show_map(self) -> None:
        m = self.maps
        if self.figures is not None and m.map_result is not None:
            self.figures.show_map(m.map_result, m.map_quantity, m.map_stale)
            self._move_marker()

    def _show_bifurcation(self) -> None:
        if self.figures is not None and self.maps.bif_result is not None:
            self.figures.show_bifurcation(self.maps.bif_result)

    # --- the current point ------------------------------------------------------------------
    def _on_point(self, *events) -> None:
        # nothing is sent while the section is closed or not yet built
        if self.figures is not None and self.maps.map_open:
            self._page.later(self._move_marker)

    def _move_marker(self) -> None:
        if self.figures is not None:
            self.figures.set_marker(*self.maps.marker())

    def _on_tap(self, event) -> None:
        m = self.maps
        cell = m.cell_at(event.x, event.y)
        if cell is None:
            return
        inputs.apply(self.app, {"ric_um": cell[0], m.map_result.axis: cell[1]})


def _lines(*messages: str) -> str:
    return "<br>".join(html.escape(line) for msg in messages for line in msg.splitlines())
