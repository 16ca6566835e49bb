"""What every live figure of the app shares: the tools, the figure defaults, and dropping the
glyph copies Bokeh makes and these figures never show. Private."""

from __future__ import annotations

from bokeh.core.properties import value
from bokeh.models import CustomJSTickFormatter, GlyphRenderer, Legend, LegendItem
from bokeh.plotting import figure

__all__ = ["TOOLS", "new_figure", "lean", "add_lean", "steady_axis"]

TOOLS = "pan,wheel_zoom,box_zoom,reset,save"


def new_figure(**kw):
    """A Bokeh figure with the app's tools, stretching to its container's width."""
    kw.setdefault("tools", TOOLS)
    kw.setdefault("sizing_mode", "stretch_width")
    kw.setdefault("toolbar_location", "right")
    return figure(**kw)


def lean(fig):
    """Drop the glyph copies Bokeh makes for every renderer and these figures never show: the
    non-selection and muted looks (no selection tools, no muting legend). Two models fewer per
    renderer to build, send and draw (on the first page 8 of ~195; in the sweep grid ~50)."""
    for r in fig.renderers:
        if isinstance(r, GlyphRenderer):
            r.nonselection_glyph = None
            r.muted_glyph = None
    return fig


def add_lean(fig, glyph, source, legend_label: str | None = None, **renderer_kw):
    """``fig.<glyph>(…)`` as :func:`lean` leaves it, without building the glyph copies first:
    the same models, about a fifth less of a sweep figure's building time on the server
    (each session builds its own ~600 sweep models when the first sweep result arrives)."""
    r = GlyphRenderer(glyph=glyph, data_source=source, nonselection_glyph=None,
                      muted_glyph=None, **renderer_kw)
    fig.renderers.append(r)
    if legend_label is not None:
        if not fig.legend:
            fig.add_layout(Legend())
        fig.legend[0].items.append(LegendItem(label=value(legend_label), renderers=[r]))
    return r


# Ticks as JavaScript prints them (6 significant digits at most), right-aligned in `chars`
# characters: in a monospace font every label is then as wide as the others.
_STEADY_TICKS = """
const s = String(Number(tick.toPrecision(6))).replace("-", "\u2212");
return s.padStart(%d, " ");
"""


def steady_axis(axis, chars: int = 6):
    """Tick labels of one constant width, so new data does not re-lay out the page.

    A figure whose tick labels change width (new data, a new auto range) makes BokehJS lay out
    again the whole root it belongs to, with every figure and text in it: ~35 ms of a slider
    move for the trace and the focus figure beside it. Labels in a monospace font, padded to
    ``chars`` characters, keep the axis as wide as before, and only the figure repaints."""
    axis.formatter = CustomJSTickFormatter(code=_STEADY_TICKS % chars)
    axis.major_label_text_font = "monospace"
    return axis
