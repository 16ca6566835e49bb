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
    """Restyles plots for a projector and back; remembers what it changed, per plot.

    Applying it again is safe and cheap: an attribute that still has the projector's value is
    left alone, one the app changed since (an axis label after a change of units, a figure
    rebuilt in place) is styled again and its new value is what going back restores."""

    def __init__(self):
        self.on = False
        # plot id → {(model id, attribute): (model, original, projector's value)}
        self._saved: dict[str, dict] = {}

    def apply(self, plots, on: bool) -> int:
        """Style ``plots`` for the projector (``on``) or back; returns how many changed."""
        self.on = on
        n = 0
        for plot in plots:
            if not isinstance(plot, Plot):
                continue
            if on:
                saved = self._saved.setdefault(plot.id, {})
                n += self._style(plot, saved) > 0
            elif plot.id in self._saved:
                for model, attr, original, styled in self._saved.pop(plot.id).values():
                    if getattr(model, attr) == styled:      # not changed by the app since
                        setattr(model, attr, original)
                n += 1
        return n

    @staticmethod
    def _style(plot, saved: dict) -> int:
        changed = 0

        def put(model, attr, value_of):
            nonlocal changed
            key = (model.id, attr)
            now = getattr(model, attr)
            if key in saved and saved[key][3] == now:
                return                      # still as styled
            value = value_of(now)
            saved[key] = (model, attr, now, value)
            if value != now:
                setattr(model, attr, value)
                changed += 1

        def size(px):
            return lambda now: px

        if plot.title is not None:
            put(plot.title, "text_font_size", size(SIZES["title"]))
        for axis in plot.select({"type": Axis}):
            put(axis, "major_label_text_font_size", size(SIZES["ticks"]))
            put(axis, "axis_label_text_font_size", size(SIZES["axis"]))
            put(axis, "axis_label", plain_label)
        for legend in plot.select({"type": Legend}):
            put(legend, "label_text_font_size", size(SIZES["legend"]))
        for r in plot.renderers:
            glyph = getattr(r, "glyph", None) if isinstance(r, GlyphRenderer) else None
            width = getattr(glyph, "line_width", None)
            if isinstance(width, (int, float)) and not isinstance(width, bool):
                put(glyph, "line_width", lambda now: now * LINE_FACTOR)
        return changed
