"""The sweep section: quantifier-vs-clearance small multiples, drawn with plain Bokeh figures.

:class:`SweepView` is the section of the page (heading with the bands' colour key, the choice
of quantifiers and layout, progress bar, status line); :class:`SweepGrid` its figures.

Why not HoloViews here: the grid holds nine (or eighteen)
figures, and with HoloViews each of them costs ~0.3 s to create and re-runs its whole plotting
pipeline plus a full document recomputation on every update. These figures only ever change in
two ways — new sweep data, and the current-RIC marker moving — so they are built once and then
updated in place: ``source.data`` for a new sweep, ``Span.location`` for the marker. That keeps
a slider move from touching them at all and makes zoom/pan survive every update
(``DataRange1d`` follows new data until the user zooms, then stays).

Each figure: the C2/CN/C3/C4 bands as one translucent ``VStrip`` glyph named at their tops, one
line per damping law (the hover shows each point's value), a dashed ``Span`` at the current RIC,
PNG save tool. With K > 1 windows per point the line is the median over the windows and a band
in the law's colour spans their 10–90 % quantiles; with surrogates a grey band spans the
surrogates' 5–95 % quantiles (docs/rqa.md §5). The bands are ``VArea`` glyphs on the figure's one
source (columns ``{law}{suffix}``), added with the first result that has them and from then on
updated and renamed in place; their legend entries show only while they hold data.
"""

from __future__ import annotations

import math

import numpy as np
import panel as pn
import param
from bokeh.core.properties import value
from bokeh.models import (ColumnDataSource, DataRange1d, Div, GlyphRenderer, HoverTool, Line,
                          Range1d, Span, VArea, VStrip)
from bokeh.plotting import figure

from ..recurrence.measures import MEASURES
from ..study.palette import LAW_COLORS
from . import captions as cap
from ._page import NOTE, Page, heading, text
from .input_widgets import slider_with_input
from .sweep_bands import (BANDS as _BANDS, SUR_COLOR as _SUR_COLOR, band_columns as _band_columns,
                          band_data as _band_data, on_grid as _on_grid, renamed as _renamed,
                          renamed_label as _renamed_label)
from ._bokeh import add_lean
from .figures import band_labels, bands_source, legend_above
from .state import AppState

__all__ = ["SweepGrid", "SweepView", "curves_stale", "follow_law", "shown_laws"]

_TOOLS = "pan,wheel_zoom,box_zoom,reset,save"
class SweepGrid:
    """A grid of figures, one per (measure, law group), updated in place.

    The figures come in :data:`MEASURES` order (the order of the toggle buttons), whatever the
    order the measures were chosen in. Side by side, the two figures of a measure share their
    ranges, so the two laws' values compare by height; overlaid, each figure has its legend
    above the plot. Only the first law's line answers the hover (its tooltip lists every law's
    value): one tooltip per figure, none from the bands."""

    def __init__(self, measures, laws, mode: str = "overlaid", ric: float | None = None,
                 result=None, descriptions: dict | None = None, height: int = 220):
        self.measures = tuple(m for m in MEASURES if m in measures) + tuple(
            m for m in measures if m not in MEASURES)
        self.height = height
        self.laws = tuple(laws)              # (constant law name, variable law name)
        self.mode = mode
        self.descriptions = descriptions or {}
        self._bands = bands_source()
        self._sources: list[tuple[str, ColumnDataSource]] = []
        self._spans: list[Span] = []
        self._lines: list = []          # the law lines' renderers (dimmed while stale)
        self._hovers: list[HoverTool] = []
        self._band_items: list = []          # (LegendItem, "win" | "sur")
        self._parts: list = []               # (figure, source, law lines, with legend)
        self._bands_built = False
        self.figures = []
        groups = [self.laws] if mode == "overlaid" else [(law,) for law in self.laws]
        for meas in self.measures:
            ranges = {"x_range": Range1d(0, 52, bounds=(0, 100)), "y_range": DataRange1d()}
            for g in groups:
                self.figures.append(self._figure(meas, g, legend=(mode == "overlaid"),
                                                 **ranges))
        self.update(result)
        self.set_marker(ric)

    def _figure(self, measure: str, laws, legend: bool, x_range, y_range):
        fig = figure(height=self.height, sizing_mode="stretch_width", tools=_TOOLS,
                     title=self._title(measure, laws),
                     x_range=x_range, y_range=y_range, x_axis_label="RIC (µm)",
                     y_axis_label=measure, toolbar_location="right", min_border_right=5,
                     name=f"sweep:{measure}")
        fig.title.text_font_size = "11px"
        add_lean(fig, VStrip(x0="x0", x1="x1", fill_color="color", fill_alpha=0.12,
                             line_color="#1f77b4", line_alpha=0), self._bands)
        band_labels(fig, self._bands)
        src = ColumnDataSource(self._empty(laws))
        lines = [add_lean(fig, Line(x="ric", y=law, line_color=_law_color(law), line_width=1.8),
                          src, legend_label=law if legend else None) for law in laws]
        self._parts.append((fig, src, lines, legend))
        self._lines.extend(lines)
        hover = HoverTool(renderers=lines[:1], mode="vline", tooltips=_tooltips(laws))
        fig.add_tools(hover)
        self._hovers.append(hover)
        span = Span(location=math.nan, dimension="height", line_color="black",
                    line_dash="dashed", line_width=1, level="overlay")
        fig.add_layout(span)
        if legend:
            legend_above(fig, "9px")
        self._sources.append((measure, src))
        self._spans.append(span)
        return fig

    @staticmethod
    def _empty(laws) -> dict:
        return {"ric": [], **{law: [] for law in laws},
                **{c: [] for law in laws for c in _band_columns(law)}}

    def _add_bands(self) -> None:
        """The band glyphs and their legend entries, in every figure, the first time a result
        has bands: until then a figure holds ~30 % fewer models for each session to build
        and send and for its page to draw (one window, no surrogates: the defaults). Each
        law's bands are drawn just below its line, as if built with it."""
        self._bands_built = True

        def band(src, law, lo, hi, color, alpha, name):
            return GlyphRenderer(glyph=VArea(x="ric", y1=law + lo, y2=law + hi, fill_color=color,
                                             hatch_color=color, fill_alpha=alpha),
                                 data_source=src, nonselection_glyph=None, muted_glyph=None,
                                 name=name)

        for fig, src, lines, legend in self._parts:
            renderers, items = list(fig.renderers), []
            for k, line in enumerate(lines):
                law = line.glyph.y
                sur = band(src, law, "::slo", "::shi", _SUR_COLOR, 0.18, "band:sur")
                win = band(src, law, "::lo", "::hi", _law_color(law), 0.22, "band:win")
                at = renderers.index(line)
                renderers[at:at] = [sur, win]
                if legend:
                    items += [fig.legend[0].items[k],
                              self._band_item(win, f"{law} 10–90 % of windows", "win")]
            fig.renderers = renderers
            if legend:
                fig.legend[0].items = items + [self._band_item(sur, "surrogates 5–95 %", "sur")]

    def _band_item(self, renderer, label: str, kind: str):
        from bokeh.models import LegendItem

        item = LegendItem(label=label, renderers=[renderer], visible=False)
        self._band_items.append((item, kind))
        return item

    def _title(self, measure: str, laws) -> str:
        title = measure if len(laws) > 1 else f"{measure} — {laws[0]}"
        desc = self.descriptions.get(measure)
        return f"{title}: {desc}" if desc else title

    def update(self, result) -> None:
        """Show a :class:`~bearing_app.study.sweep.SweepResult` (None: empty curves). A law the
        result does not hold is drawn as a gap; the clearances are those of the laws it holds."""
        shown = {"win": result is not None and result.n_windows > 1,
                 "sur": result is not None and result.n_surrogates > 0}
        if (shown["win"] or shown["sur"]) and not self._bands_built:
            self._add_bands()
        summary = _band_data(result, self.measures)
        for measure, src in self._sources:
            laws = [k for k in src.data if k != "ric" and "::" not in k]
            present = [] if result is None else [law for law in laws if law in result.laws]
            if not present:
                src.data = self._empty(laws)
                continue
            curves = {law: result.curve(law, measure) for law in present}
            ric = np.unique(np.concatenate([np.asarray(r, dtype=float)
                                            for r, _ in curves.values()]))
            data = {}
            for law in laws:
                data[law] = _on_grid(ric, curves.get(law))
                for kind, (lo, hi, slo, shi) in _BANDS.items():
                    band = summary.get(law, {}).get(kind)
                    data[law + slo] = _on_grid(ric, None if band is None else band[measure][0])
                    data[law + shi] = _on_grid(ric, None if band is None else band[measure][1])
            src.data = {"ric": ric, **data}
        for item, kind in self._band_items:
            item.visible = shown[kind]

    def set_laws(self, laws, result=None) -> None:
        """Rename the laws in place (a new variable law): columns, lines, colours, legends,
        tooltips and titles follow, and ``result`` is shown again (a law it does not hold is a
        gap). Rebuilding the grid instead would cost the browser seconds for ~500 models."""
        laws = tuple(laws)
        rename = dict(zip(self.laws, laws))
        self.laws = laws
        for (measure, src), fig, hover in zip(self._sources, self.figures, self._hovers):
            names = [rename[k] for k in src.data if k in rename]
            # the new names' columns first, beside the old ones and as long: each field a
            # renamed glyph names exists when it names it (BokehJS ranges and draws between
            # the changes of a message, and a missing column was one of another length)
            src.data = {**src.data, **{rename[k] if k in rename else _renamed(k, rename): v
                                       for k, v in src.data.items() if k != "ric"}}
            for r in fig.renderers:
                if r in self._lines:
                    r.glyph.y = rename[r.glyph.y]
                    r.glyph.line_color = LAW_COLORS.get(r.glyph.y.split("#")[0], "black")
                elif getattr(r, "name", "") == "band:win":
                    r.glyph.y1, r.glyph.y2 = (_renamed(r.glyph.y1, rename),
                                              _renamed(r.glyph.y2, rename))
                    r.glyph.fill_color = LAW_COLORS.get(r.glyph.y1.split("::")[0].split("#")[0],
                                                        "black")
                elif getattr(r, "name", "") == "band:sur":
                    r.glyph.y1, r.glyph.y2 = (_renamed(r.glyph.y1, rename),
                                              _renamed(r.glyph.y2, rename))
            for item in (fig.legend[0].items if fig.legend else []):
                item.label = value(_renamed_label(item.label.value, rename))
            hover.tooltips = _tooltips(names)
            fig.title.text = self._title(measure, names)
            src.data = self._empty(names)
        self.update(result)

    def set_stale(self, stale: bool) -> None:
        """Dim the curves while they are of other settings than the controls'."""
        alpha = 0.25 if stale else 1.0
        for r in self._lines:
            r.glyph.line_alpha = alpha

    def set_marker(self, ric: float | None) -> None:
        loc = math.nan if ric is None else float(ric)
        for span in self._spans:
            span.location = loc

    #: Windows narrower than this get at most two columns: at 1024 px (a projector) three
    #: would leave ~200 px per figure and cut the titles.
    NARROW_PX = 1280

    def panel(self, ncols: int | None = None):
        if not self.figures:
            return pn.pane.Bokeh(Div(text="Choose at least one quantifier.", height=24),
                                 margin=(0, 10))
        ncols = ncols or (3 if self.mode == "overlaid" else 2)
        # a CSS grid whose column count follows the window (a GridBox places each figure in a
        # fixed cell); side by side, two columns keep each measure's pair in one row
        css = (f":host {{ display: grid !important; grid-template-columns: repeat({ncols}, "
               f"minmax(0, 1fr)); }} @media (max-width: {self.NARROW_PX - 1}px) {{ :host {{ "
               f"grid-template-columns: repeat({min(ncols, 2)}, minmax(0, 1fr)); }} }}")
        return pn.Column(*[pn.pane.Bokeh(f, sizing_mode="stretch_width") for f in self.figures],
                         sizing_mode="stretch_width", stylesheets=[css])


def _law_color(law: str) -> str:
    return LAW_COLORS.get(law.split("#")[0], "black")


def _tooltips(laws) -> list:
    return [("RIC", "@ric{0.0} µm")] + [(law, f"@{{{law}}}{{0.0000}}") for law in laws]


class SweepView(pn.viewable.Viewer):
    """The sweep section of the page; its grid is rebuilt on a new choice of measures, layout
    or variable law, and when the first sweep result arrives (until then a note stands in its
    place)."""

    state = param.ClassSelector(class_=AppState, doc="The state whose sweep is shown")

    def __init__(self, state: AppState, page: Page, **params):
        super().__init__(state=state, **params)
        self._page = page
        self.grid: SweepGrid | None = None
        self._grid_panes: list = []
        state.param.watch(self._on_result, ["sweep_result"])
        state.param.watch(self._on_stale, ["sweep_stale"])
        self._holder = pn.Column(sizing_mode="stretch_width")
        state.param.watch(self._rebuild, ["measures", "overlay"])
        state.param.watch(self._on_law, ["variable_law"])
        self._rebuild()
        self._layout = self._build()

    def __panel__(self):
        return self._layout

    def _build(self):
        s = self.state
        progress = pn.indicators.Progress(
            value=pn.bind(lambda p: int(round(100 * p)), s.param.sweep_progress),
            active=s.param.sweep_running, max=100, height=14, bar_color="primary",
            visible=s.param.sweep_running)
        status = self._page.watch_text(
            text("", height=20, styles=NOTE), self._status, s.param.sweep_running,
            s.param.sweep_progress, s.param.sweep_result, s.param.sweep_error,
            s.param.sweep_stale)
        return pn.Column(
            heading("Quantifiers vs clearance — sweep 1–50 µm, constant vs variable "
                    f"damping{cap.band_key()}", 4),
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
            progress, status, self._holder, self._spread_controls())

    def _spread_controls(self):
        """Under the grid: the windows per point and the surrogates, beside them the η² table."""
        s = self.state
        surrogates = pn.Column(
            text(s.param.surrogates.label, height=20),
            pn.widgets.RadioButtonGroup.from_param(s.param.surrogates, name="", variant="outline",
                                                   width=200, height=34, sizing_mode="fixed"))
        note = text("K consecutive windows of one run per clearance: the line is their median, "
                    "the band their 10–90 % range; the surrogates' band (grey) is what the "
                    "value distribution and the spectrum alone give (docs/rqa.md §5).",
                    styles=NOTE)
        table = self._page.watch_text(text(""), cap.eta2_table,
                                      s.param.sweep_result, s.param.sweep_bands_pending,
                                      s.param.sweep_running)
        return pn.Row(pn.Column(slider_with_input(s, "windows"), surrogates, note, width=340),
                      table, sizing_mode="stretch_width")

    def _status(self, running, progress, result, error, stale):
        if result is None:
            return cap.sweep_status(running, progress, error)
        s = self.state
        pending = ""
        if stale:
            labels = {n: s.param[n].label for n in s.SWEEP_INPUTS}
            pending = cap.pending_changes(s.pending_changes(), labels) or "new settings"
        return cap.sweep_status(running, progress, error, len(result),
                                int(np.sum(result.columns["success"])), result.laws, pending)

    # on the session's loop (Page.run): a control's change comes from Panel's thread pool
    def _on_stale(self, event):
        self._page.run(self._show_stale)

    def _show_stale(self):
        if self.grid is not None:
            self.grid.set_stale(self.state.sweep_stale)

    def set_marker(self, ric: float | None) -> None:
        if self.grid is not None:
            self.grid.set_marker(ric)

    def _on_law(self, event):
        self._page.run(self._follow_law)

    def _follow_law(self):
        if self.grid is not None:
            follow_law(self.grid, self.state)

    def _on_result(self, event):
        if self.grid is None or event.new is None:
            self._rebuild()
            return
        self._page.run(lambda: self.grid.update(self.state.sweep_result))

    def _rebuild(self, *events):
        s = self.state
        self._page.forget(self._grid_panes)
        self._grid_panes = []
        if s.sweep_result is None:
            self.grid = None
            self._holder.objects = [text("The curves appear when the sweep has finished.",
                                         height=20, styles=NOTE)]
            return
        self.grid = SweepGrid(s.measures, shown_laws(s), mode=s.overlay, ric=s.marker_ric,
                              result=s.sweep_result, descriptions=cap.MEASURE_INFO)
        self.grid.set_stale(curves_stale(s))
        grid = self.grid.panel()
        self._grid_panes = [o for o in getattr(grid, "objects", [])
                            if isinstance(o, pn.pane.Bokeh)]
        self._page.track(self._grid_panes)
        self._holder.objects = [grid]


def curves_stale(state: AppState) -> bool:
    """Whether the curves shown lack the controls' settings: marked stale by the sweep runner,
    or a sweep input changed whose new sweep has not reported yet."""
    return state.sweep_stale or bool(state.pending_changes())


def follow_law(grid: SweepGrid, state: AppState) -> None:
    """A new variable law: rename ``grid``'s lines in place and dim them, before the sweep the
    change starts reports back."""
    grid.set_laws(shown_laws(state), state.sweep_result)
    grid.set_stale(curves_stale(state))


def shown_laws(state: AppState) -> tuple[str, str]:
    """The (constant, variable) law names of the controls (those of the result shown while the
    controls hold an invalid law)."""
    try:
        const, var = state.laws()
        return const.name, var.name
    except ValueError:
        return tuple(state.sweep_result.laws)
