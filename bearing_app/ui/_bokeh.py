"""What every live figure of the app shares: the tools, the figure defaults, and dropping the
glyph copies Bokeh makes and these figures never show. Private."""

from __future__ import annotations

from bokeh.models import GlyphRenderer
from bokeh.plotting import figure

__all__ = ["TOOLS", "new_figure", "lean"]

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
