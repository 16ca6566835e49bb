"""The quantifier-vs-clearance small multiples, drawn with plain Bokeh figures.

Why not HoloViews here, as everywhere else in the app: the grid holds nine (or eighteen)
figures, and with HoloViews each of them costs ~0.3 s to create and re-runs its whole plotting
pipeline plus a full document recomputation on every update. These figures only ever change in
two ways — new sweep data, and the current-RIC marker moving — so they are built once and then
updated in place: ``source.data`` for a new sweep, ``Span.location`` for the marker. That keeps
a slider move from touching them at all and makes zoom/pan survive every update
(``DataRange1d`` follows new data until the user zooms, then stays).

Each figure: the C2/CN/C3/C4 bands as one translucent ``VStrip`` glyph, one line per damping
law (the hover shows each point's value), a dashed ``Span`` at the current RIC, hover with exact values, PNG save tool.
"""

from __future__ import annotations

import math

import numpy as np
import panel as pn
from bokeh.models import ColumnDataSource, DataRange1d, Div, HoverTool, Range1d, Span
from bokeh.plotting import figure

from .figures import LAW_COLORS, bands_source, lean

__all__ = ["SweepGrid"]

_TOOLS = "pan,wheel_zoom,box_zoom,reset,save"


class SweepGrid:
    """A grid of figures, one per (measure, law group), updated in place."""

    def __init__(self, measures, laws, mode: str = "overlaid", ric: float | None = None,
                 result=None, descriptions: dict | None = None):
        self.measures = tuple(measures)
        self.laws = tuple(laws)              # (constant law name, variable law name)
        self.mode = mode
        self.descriptions = descriptions or {}
        self._bands = bands_source()
        self._sources: list[tuple[str, ColumnDataSource]] = []
        self._spans: list[Span] = []
        self.figures = []
        groups = [self.laws] if mode == "overlaid" else [(law,) for law in self.laws]
        for k, meas in enumerate(self.measures):
            for g in groups:
                self.figures.append(self._figure(meas, g, legend=(k == 0)))
        self.update(result)
        self.set_marker(ric)

    def _figure(self, measure: str, laws, legend: bool):
        title = measure if len(laws) > 1 else f"{measure} — {laws[0]}"
        desc = self.descriptions.get(measure)
        if desc:
            title = f"{title}: {desc}"
        fig = figure(height=210, sizing_mode="stretch_width", tools=_TOOLS, title=title,
                     x_range=Range1d(0, 52, bounds=(0, 100)), y_range=DataRange1d(),
                     x_axis_label="RIC (µm)", y_axis_label=measure, toolbar_location="right")
        fig.title.text_font_size = "11px"
        fig.vstrip(x0="x0", x1="x1", source=self._bands, fill_color="color", fill_alpha=0.12,
                   line_alpha=0)
        src = ColumnDataSource({"ric": [], **{law: [] for law in laws}})
        for law in laws:
            color = LAW_COLORS.get(law.split("#")[0], "black")
            kw = {"legend_label": law} if legend else {}
            fig.line("ric", law, source=src, color=color, line_width=1.8, **kw)
        fig.add_tools(HoverTool(tooltips=[("RIC", "@ric{0.0} µm")] +
                                [(law, f"@{{{law}}}{{0.0000}}") for law in laws],
                                mode="vline"))
        span = Span(location=math.nan, dimension="height", line_color="black",
                    line_dash="dashed", line_width=1, level="overlay")
        fig.add_layout(span)
        if legend:
            fig.legend.location = "bottom_right"
            fig.legend.label_text_font_size = "10px"
            fig.legend.background_fill_alpha = 0.6
        self._sources.append((measure, src))
        self._spans.append(span)
        return lean(fig)

    def update(self, result) -> None:
        """Show a :class:`~bearing_app.study.sweep.SweepResult` (None: empty curves). A law the
        result does not hold is drawn as a gap; the clearances are those of the laws it holds."""
        for measure, src in self._sources:
            laws = [k for k in src.data if k != "ric"]
            present = [] if result is None else [law for law in laws if law in result.laws]
            if not present:
                src.data = {"ric": [], **{law: [] for law in laws}}
                continue
            curves = {law: result.curve(law, measure) for law in present}
            ric = np.unique(np.concatenate([np.asarray(r, dtype=float)
                                            for r, _ in curves.values()]))
            data = {}
            for law in laws:
                y = np.full(len(ric), np.nan)
                if law in curves:
                    r, v = curves[law]
                    y[np.searchsorted(ric, np.asarray(r, dtype=float))] = np.asarray(v, dtype=float)
                data[law] = y
            src.data = {"ric": ric, **data}

    def set_marker(self, ric: float | None) -> None:
        loc = math.nan if ric is None else float(ric)
        for span in self._spans:
            span.location = loc

    def panel(self, ncols: int | None = None):
        if not self.figures:
            return pn.pane.Bokeh(Div(text="Choose at least one quantifier.", height=24),
                                 margin=(0, 10))
        ncols = ncols or (3 if self.mode == "overlaid" else 2)
        return pn.GridBox(*[pn.pane.Bokeh(f, sizing_mode="stretch_width") for f in self.figures],
                          ncols=ncols, sizing_mode="stretch_width")
