"""Projector mode: the page's figures with larger fonts (titles and ticks ≥ 16 px) and thicker
lines, and plain words instead of the model's symbols, readable at 1024×768 from the back of a
room. Bokeh only (no panel): :class:`Projector` restyles the plots it is given and puts them
back as they were.

Plain labels: a parameter's comes from its FieldSpec (``plain``, in ``bearing_app/_fields.py``,
e.g. c̃ → "damping coefficient (model units)"); the axes that show a trajectory's columns,
which have no FieldSpec, are named in :data:`PLAIN_AXES`.
"""

from __future__ import annotations

from bokeh.models import Axis, GlyphRenderer, Legend, Plot

from ..dynamics.params import ModelParams, field_specs

__all__ = ["Projector", "PLAIN_AXES", "SIZES", "plain_label"]

_C = field_specs(ModelParams)["c"]

#: Font sizes in projector mode (px).
SIZES = {"title": "20px", "ticks": "16px", "axis": "17px", "legend": "16px"}
#: How much thicker every line is.
LINE_FACTOR = 2.0

#: The figures' axis labels in plain words (symbols a class may not know).
PLAIN_AXES = {
    "c̃ (dimensionless)": _C.plain,
    "τ (dimensionless)": "time (time units)",
    "X″ (dimensionless)": "vertical acceleration (model units)",
    "t (ms)": "time (ms)",
    "ẍ (m/s²)": "vertical acceleration (m/s²)",
    "x (µm)": "vertical displacement (µm)",
    "ẋ (mm/s)": "vertical velocity (mm/s)",
    "i": "time step i",
    "j": "time step j",
}


def plain_label(label) -> str:
    """An axis label in plain words (itself when it has none)."""
    return PLAIN_AXES.get(label, label) if isinstance(label, str) else label


class Projector:
    """Restyles plots for a projector and back; remembers what it changed, per plot."""

    def __init__(self):
        self.on = False
        self._saved: dict[str, list] = {}      # plot id → [(model, attribute, original)]

    def apply(self, plots, on: bool) -> int:
        """Style ``plots`` for the projector (``on``) or back; returns how many changed."""
        self.on = on
        n = 0
        for plot in plots:
            if not isinstance(plot, Plot):
                continue
            if on and plot.id not in self._saved:
                self._saved[plot.id] = self._style(plot)
                n += 1
            elif not on and plot.id in self._saved:
                for model, attr, value in reversed(self._saved.pop(plot.id)):
                    setattr(model, attr, value)
                n += 1
        return n

    @staticmethod
    def _style(plot) -> list:
        saved = []

        def put(model, attr, value):
            old = getattr(model, attr)
            if old != value:
                saved.append((model, attr, old))
                setattr(model, attr, value)

        if plot.title is not None:
            put(plot.title, "text_font_size", SIZES["title"])
        for axis in plot.select({"type": Axis}):
            put(axis, "major_label_text_font_size", SIZES["ticks"])
            put(axis, "axis_label_text_font_size", SIZES["axis"])
            put(axis, "axis_label", plain_label(axis.axis_label))
        for legend in plot.select({"type": Legend}):
            put(legend, "label_text_font_size", SIZES["legend"])
        for r in plot.renderers:
            glyph = getattr(r, "glyph", None) if isinstance(r, GlyphRenderer) else None
            width = getattr(glyph, "line_width", None)
            if isinstance(width, (int, float)) and not isinstance(width, bool):
                put(glyph, "line_width", width * LINE_FACTOR)
        return saved
